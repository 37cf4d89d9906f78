"""A document (a list of :mod:`waiter_cli.report.table` blocks) as Markdown, LaTeX, HTML or Rich.

The LaTeX is a fragment to ``\\input`` into a paper (needs the ``booktabs`` and ``longtable``
packages, and ``graphicx`` for images; tables of more than ``LONG`` rows are longtables);
the HTML is a standalone page; the terminal form is a list of Rich renderables.
"""

from __future__ import annotations

import html
import re
from typing import Callable

from waiter_cli.report.table import Block, Bullets, Heading, Image, Paragraph, Table

LONG = 30  # tables with more rows become LaTeX longtables (they break across pages)
_ALIGN_NAMES = {"l": "left", "r": "right", "c": "center"}

_SPAN = re.compile(r"(`[^`]*`|\*\*[^*]+\*\*|\[[^\]]*\]\([^)\s]*\))")
_LINK = re.compile(r"\[([^\]]*)\]\(([^)\s]*)\)")


def spans(text: str) -> list[tuple[str, str, str]]:
    """``text`` split into (kind, text, href) with kind text | code | bold | link."""
    out = []
    for part in _SPAN.split(text):
        if not part:
            continue
        if len(part) >= 2 and part[0] == part[-1] == "`":
            out.append(("code", part[1:-1], ""))
        elif len(part) >= 4 and part.startswith("**") and part.endswith("**"):
            out.append(("bold", part[2:-2], ""))
        elif (m := _LINK.fullmatch(part)):
            out.append(("link", m.group(1), m.group(2)))
        else:
            out.append(("text", part, ""))
    return out


def _inline(text: str, plain: Callable[[str], str], wrap: dict[str, Callable[[str, str], str]]) -> str:
    """Inline spans: ``plain`` escapes text, ``wrap[kind](escaped text, escaped href)`` marks a span up."""
    return "".join(plain(t) if kind == "text" else wrap[kind](plain(t), plain(href)) for kind, t, href in spans(text))


def _caption(text: str) -> str:
    return text.strip().rstrip(":").rstrip()


# ---- Markdown -------------------------------------------------------------------------
def _md_cell(text: str) -> str:
    return text.replace("|", r"\|").replace("\n", " ")


def _md_table(t: Table) -> list[str]:
    rule = {"l": ":---", "r": "---:", "c": ":---:"}
    out = [t.caption, ""] if t.caption else []
    out += ["| " + " | ".join(_md_cell(c) for c in t.columns) + " |",
            "|" + "|".join(rule[a] for a in t.alignment()) + "|"]
    out += ["| " + " | ".join(_md_cell(c) for c in r) + " |" for r in t.text_rows()]
    for note in t.notes:
        out += ["", note]
    return out


def to_markdown(blocks: list[Block]) -> str:
    parts = []
    for b in blocks:
        if isinstance(b, Heading):
            parts.append(f"{'#' * max(1, b.level)} {b.text}")
        elif isinstance(b, Paragraph):
            parts.append(b.text)
        elif isinstance(b, Bullets):
            parts.append("\n".join(f"- {it}" for it in b.items))
        elif isinstance(b, Image):
            parts.append(f"![{b.alt}]({b.src})")
        elif isinstance(b, Table):
            parts.append("\n".join(_md_table(b)))
    return "\n\n".join(parts) + "\n"


# ---- LaTeX ----------------------------------------------------------------------------
_TEX_ESCAPE = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
               "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}",
               "<": r"\textless{}", ">": r"\textgreater{}", "|": r"\textbar{}"}
_TEX_UNICODE = {"≤": r"$\le$", "≥": r"$\ge$", "±": r"$\pm$", "×": r"$\times$", "°": r"$^\circ$",
                "—": "---", "–": "--", "→": r"$\rightarrow$", "≈": r"$\approx$", "µ": r"$\mu$", "θ": r"$\theta$"}
_TEX_WRAP = {"code": lambda t, h: rf"\texttt{{{t}}}", "bold": lambda t, h: rf"\textbf{{{t}}}",
             "link": lambda t, h: rf"{t} (\texttt{{{h}}})"}


def _tex_plain(text: str) -> str:
    out = "".join(_TEX_ESCAPE.get(ch, ch) for ch in text)
    return "".join(_TEX_UNICODE.get(ch, ch) for ch in out)


def _tex_inline(text: str) -> str:
    return _inline(text, _tex_plain, _TEX_WRAP)


def _tex_table(t: Table) -> list[str]:
    spec = "".join(t.alignment())
    head = " & ".join(f"\\textbf{{{_tex_inline(c)}}}" for c in t.columns) + r" \\"
    body = [" & ".join(_tex_inline(c) for c in r) + r" \\" for r in t.text_rows()]
    caption = [f"\\caption{{{_tex_inline(_caption(t.caption))}}}"] if t.caption else []
    notes = [_tex_inline(n) for n in t.notes]
    if len(body) > LONG:
        cap = [caption[0] + r" \\"] if caption else []
        out = [f"\\begin{{longtable}}{{{spec}}}", *cap, r"\toprule", head, r"\midrule", r"\endhead",
               *body, r"\bottomrule", r"\end{longtable}", ""]
        for n in notes:
            out += [n, ""]
        return out
    notes = [f"\\par\\smallskip{{\\raggedright\\footnotesize {n}\\par}}" for n in notes]
    return [r"\begin{table}[htbp]\centering\small", *caption, f"\\begin{{tabular}}{{{spec}}}", r"\toprule", head,
            r"\midrule", *body, r"\bottomrule", r"\end{tabular}", *notes, r"\end{table}", ""]


def to_latex(blocks: list[Block]) -> str:
    out = ["% written by waiter; needs \\usepackage{booktabs,longtable} (and graphicx for figures)", ""]
    for b in blocks:
        if isinstance(b, Heading):
            cmd = {1: "section*", 2: "subsection*", 3: "subsubsection*"}.get(b.level, "paragraph")
            out += [f"\\{cmd}{{{_tex_inline(b.text)}}}", ""]
        elif isinstance(b, Paragraph):
            out += [_tex_inline(b.text), ""]
        elif isinstance(b, Bullets):
            out += ["\\begin{itemize}"] + [f"  \\item {_tex_inline(it)}" for it in b.items] + ["\\end{itemize}", ""]
        elif isinstance(b, Image):
            out += ["\\begin{figure}[htbp]\\centering",
                    f"  \\includegraphics[width=\\linewidth]{{{b.src}}}",
                    f"  \\caption{{{_tex_inline(b.alt)}}}", "\\end{figure}", ""]
        elif isinstance(b, Table):
            out += _tex_table(b)
    return "\n".join(out)


# ---- HTML -----------------------------------------------------------------------------
_HTML_WRAP = {"code": lambda t, h: f"<code>{t}</code>", "bold": lambda t, h: f"<strong>{t}</strong>",
              "link": lambda t, h: f"<a href=\"{h}\">{t}</a>"}
_CSS = ("body{font-family:system-ui,sans-serif;max-width:70em;margin:2em auto;padding:0 1em;color:#222}"
        "table{border-collapse:collapse;margin:1em 0;font-size:90%}"
        "th,td{border:1px solid #ccc;padding:.25em .6em}th{background:#f2f2f2}"
        "img{max-width:100%}code{background:#f4f4f4;padding:0 .2em}")


def _html_inline(text: str) -> str:
    return _inline(text, html.escape, _HTML_WRAP)


def _html_table(t: Table) -> list[str]:
    align = [_ALIGN_NAMES[a] for a in t.alignment()]
    cap = f"<caption>{_html_inline(_caption(t.caption))}</caption>" if t.caption else ""
    head = "".join(f"<th style=\"text-align:{a}\">{_html_inline(c)}</th>" for c, a in zip(t.columns, align))
    body = "".join("<tr>" + "".join(f"<td style=\"text-align:{a}\">{_html_inline(c)}</td>" for c, a in zip(r, align))
                   + "</tr>" for r in t.text_rows())
    return [f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"] + \
        [f"<p>{_html_inline(n)}</p>" for n in t.notes]


def to_html(blocks: list[Block], title: str = "waiter report") -> str:
    out = ["<!doctype html>", "<html><head><meta charset=\"utf-8\">", f"<title>{html.escape(title)}</title>",
           f"<style>{_CSS}</style></head><body>"]
    for b in blocks:
        if isinstance(b, Heading):
            n = min(max(1, b.level), 6)
            out.append(f"<h{n}>{_html_inline(b.text)}</h{n}>")
        elif isinstance(b, Paragraph):
            out.append(f"<p>{_html_inline(b.text)}</p>")
        elif isinstance(b, Bullets):
            out.append("<ul>" + "".join(f"<li>{_html_inline(it)}</li>" for it in b.items) + "</ul>")
        elif isinstance(b, Image):
            out.append(f"<figure><img src=\"{html.escape(b.src)}\" alt=\"{html.escape(b.alt)}\">"
                       f"<figcaption>{_html_inline(b.alt)}</figcaption></figure>")
        elif isinstance(b, Table):
            out += _html_table(b)
    out.append("</body></html>")
    return "\n".join(out) + "\n"


# ---- terminal (Rich) ------------------------------------------------------------------
_RICH_STYLE = {"text": "", "code": "cyan", "bold": "bold"}


def _rich_text(text: str, style: str = ""):
    from rich.text import Text

    out = Text(style=style)
    for kind, t, href in spans(text):
        out.append(t, style=f"underline link {href}" if kind == "link" else _RICH_STYLE[kind])
    return out


def to_terminal(blocks: list[Block]) -> list:
    """One Rich renderable per block (text is never read as Rich markup)."""
    from rich.table import Table as RichTable
    from rich.text import Text

    out = []
    for b in blocks:
        if isinstance(b, Heading):
            out.append(_rich_text(b.text, "bold underline" if b.level <= 1 else "bold"))
        elif isinstance(b, Paragraph):
            out.append(_rich_text(b.text))
        elif isinstance(b, Bullets):
            out.append(Text("\n").join(Text("• ") + _rich_text(it) for it in b.items))
        elif isinstance(b, Image):
            out.append(_rich_text(f"[image {b.alt}: {b.src}]", "dim"))
        elif isinstance(b, Table):
            notes = Text("\n").join(_rich_text(n) for n in b.notes) if b.notes else None
            t = RichTable(title=_rich_text(b.caption) if b.caption else None, title_justify="left",
                          caption=notes, caption_justify="left")
            for c, a in zip(b.columns, b.alignment()):
                t.add_column(_rich_text(c), justify=_ALIGN_NAMES[a])
            for r in b.text_rows():
                t.add_row(*(_rich_text(c) for c in r))
            out.append(t)
    return out
