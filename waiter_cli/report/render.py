"""A document (a list of :mod:`waiter_cli.report.table` blocks) as Markdown, LaTeX, HTML or Rich.

The LaTeX is a fragment to ``\\input`` into a paper (needs the ``booktabs`` and ``longtable``
packages, and ``graphicx`` for images; tables of more than ``LONG`` rows are longtables);
the HTML is a standalone page (images embedded when a base folder is given, tables marked
``fold`` or longer than ``LONG`` rows folded in ``<details>``, level-1 headings with GitHub-style ids);
the terminal form is a list of Rich renderables whose long text cells become numbered notes.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path
from typing import Callable

from waiter_cli.report.table import Block, Bullets, Heading, Html, Image, Paragraph, Table, Video

LONG = 30  # tables with more rows become LaTeX longtables (they break across pages) and fold in HTML
LONG_CELL = 32  # text cells longer than this become numbered notes in the terminal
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


def slug(text: str) -> str:
    """A heading's anchor as GitHub makes it: the plain text lower-cased, punctuation dropped,
    spaces as hyphens ("Table 5: perception" -> "table-5-perception")."""
    plain = "".join(t for _, t, _ in spans(text)).lower()
    return re.sub(r"[^\w\- ]", "", plain).replace(" ", "-")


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
            parts.append(f"![{b.alt}]({b.src})" + (f"\n\n*{b.caption}*" if b.caption else ""))
        elif isinstance(b, Video):
            parts.append(f"[{b.caption or 'clip'}]({b.src}) (MP4)")
        elif isinstance(b, Table):
            parts.append("\n".join(_md_table(b)))
        elif isinstance(b, Html) and b.text:
            parts.append("```\n" + b.text.rstrip("\n") + "\n```")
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
                    f"  \\caption{{{_tex_inline(b.caption or b.alt)}}}", "\\end{figure}", ""]
        elif isinstance(b, Video):
            out += [f"{_tex_inline(b.caption or 'clip')} (\\texttt{{{_tex_plain(b.src)}}})", ""]
        elif isinstance(b, Table):
            out += _tex_table(b)
        elif isinstance(b, Html) and b.text:
            out += ["\\begin{verbatim}", b.text.rstrip("\n"), "\\end{verbatim}", ""]
    return "\n".join(out)


# ---- HTML -----------------------------------------------------------------------------
_HTML_WRAP = {"code": lambda t, h: f"<code>{t}</code>", "bold": lambda t, h: f"<strong>{t}</strong>",
              "link": lambda t, h: f"<a href=\"{h}\">{t}</a>"}
_CSS = ("body{font-family:system-ui,sans-serif;max-width:90em;margin:1.5em auto;padding:0 1em;color:#222;"
        "line-height:1.4}h1{border-bottom:2px solid #ddd;padding-bottom:.2em;margin-top:1.6em}"
        "h2{margin-top:1.4em}table{border-collapse:collapse;margin:.6em 0;font-size:88%}"
        "caption{text-align:left;font-weight:600;padding:.3em 0}"
        "th,td{border:1px solid #ccc;padding:.2em .5em;vertical-align:top}th{background:#f2f2f2}"
        "tbody tr:nth-child(even){background:#fafafa}td{font-variant-numeric:tabular-nums}"
        "td[style*=right]{white-space:nowrap}.wide{overflow-x:auto;max-width:100%}"
        "details{margin:.6em 0}summary{cursor:pointer;color:#245;font-weight:600}"
        "p.note{font-size:85%;color:#555;margin:.2em 0;max-width:70em}"
        "figure{margin:1em 0}img{max-width:100%;max-height:720px}figcaption{font-size:85%;color:#555}"
        "video{max-width:100%;width:480px}"
        "code{background:#f4f4f4;padding:0 .2em}")


def _html_inline(text: str) -> str:
    return _inline(text, html.escape, _HTML_WRAP)


def _html_table(t: Table) -> list[str]:
    align = [_ALIGN_NAMES[a] for a in t.alignment()]
    folded = t.fold or len(t.rows) > LONG
    cap = f"<caption>{_html_inline(_caption(t.caption))}</caption>" if t.caption and not folded else ""
    head = "".join(f"<th style=\"text-align:{a}\">{_html_inline(c)}</th>" for c, a in zip(t.columns, align))
    body = "".join("<tr>" + "".join(f"<td style=\"text-align:{a}\">{_html_inline(c)}</td>" for c, a in zip(r, align))
                   + "</tr>" for r in t.text_rows())
    table = f"<div class=\"wide\"><table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></div>"
    if folded:
        n = len(t.rows)
        summary = _html_inline(_caption(t.caption) or "table")
        table = f"<details><summary>{summary} ({n} row{'s' if n != 1 else ''})</summary>{table}</details>"
    return [table] + [f"<p class=\"note\">{_html_inline(n)}</p>" for n in t.notes]


_MIME = {".png": "image/png", ".jpg": "image/jpeg", ".jpeg": "image/jpeg", ".svg": "image/svg+xml",
         ".gif": "image/gif"}


def _img_src(src: str, base: Path | None) -> str:
    """``src`` as a data URI of the file under ``base`` (so the page can be mailed), else as is."""
    if base is None or re.match(r"^[a-z]+:", src):
        return src
    p = Path(base) / src
    mime = _MIME.get(p.suffix.lower())
    if mime is None or not p.is_file():
        return src
    return f"data:{mime};base64,{base64.b64encode(p.read_bytes()).decode('ascii')}"


def to_html(blocks: list[Block], title: str = "waiter report", base: Path | None = None) -> str:
    """A standalone page; with ``base``, images (paths relative to it) are embedded as data URIs.
    Videos stay linked files (relative paths): clips are large and already cached as files."""
    out = ["<!doctype html>", "<html><head><meta charset=\"utf-8\">", f"<title>{html.escape(title)}</title>",
           f"<style>{_CSS}</style></head><body>"]
    for b in blocks:
        if isinstance(b, Heading):
            n = min(max(1, b.level), 6)
            anchor = f" id=\"{html.escape(slug(b.text))}\"" if n == 1 else ""  # the sections the overview links to
            out.append(f"<h{n}{anchor}>{_html_inline(b.text)}</h{n}>")
        elif isinstance(b, Paragraph):
            out.append(f"<p>{_html_inline(b.text)}</p>")
        elif isinstance(b, Bullets):
            out.append("<ul>" + "".join(f"<li>{_html_inline(it)}</li>" for it in b.items) + "</ul>")
        elif isinstance(b, Image):
            out.append(f"<figure><img src=\"{html.escape(_img_src(b.src, base))}\" alt=\"{html.escape(b.alt)}\">"
                       f"<figcaption>{_html_inline(b.caption or b.alt)}</figcaption></figure>")
        elif isinstance(b, Video):  # a linked file (clips are large): preload only its metadata
            out.append(f"<figure><video controls muted preload=\"metadata\" src=\"{html.escape(b.src)}\"></video>"
                       f"<figcaption>{_html_inline(b.caption)}</figcaption></figure>")
        elif isinstance(b, Table):
            out += _html_table(b)
        elif isinstance(b, Html):
            out.append(b.html)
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


def terminal_cells(t: Table, limit: int = LONG_CELL) -> tuple[list[list[str]], list[str]]:
    """The cells for a narrow terminal: a text cell longer than ``limit`` characters is shown as
    ``[i]`` and its text becomes note ``[i] ...`` (one note per distinct text); returns the rows
    and the notes (the numbered ones first, then the table's own)."""
    numbered: dict[str, int] = {}
    rows = []
    for raw, shown in zip(t.rows, t.text_rows()):
        row = []
        for i, text in enumerate(shown):
            if i < len(raw) and isinstance(raw[i], str) and len(text) > limit:
                text = f"[{numbered.setdefault(text, len(numbered) + 1)}]"
            row.append(text)
        rows.append(row)
    return rows, [f"[{i}] {text}" for text, i in numbered.items()] + list(t.notes)


class TerminalTable:
    """A table for the terminal: boxed when it fits the console, else compact (no vertical
    rules), else compact with the columns whose cells have no spaces as narrow as their longest
    header word or cell, so the width goes to the text columns; then its notes (see
    :func:`terminal_cells`)."""

    def __init__(self, block: Table):
        self.block = block
        self.rows, self.notes = terminal_cells(block)

    def table(self, compact: bool = False, narrow: bool = False):
        from rich import box
        from rich.table import Table as RichTable

        b = self.block
        style = dict(box=box.SIMPLE_HEAD, padding=(0, 0)) if compact else {}
        t = RichTable(title=_rich_text(b.caption) if b.caption else None, title_justify="left", **style)
        for i, (c, a) in enumerate(zip(b.columns, b.alignment())):
            cells = [r[i] for r in self.rows]
            fixed = narrow and not any(" " in x for x in cells)
            width = max([len(w) for w in c.split()] + [len(x) for x in cells] + [1]) if fixed else None
            t.add_column(_rich_text(c), justify=_ALIGN_NAMES[a], max_width=width)
        for r in self.rows:
            t.add_row(*(_rich_text(c) for c in r))
        return t

    def __rich_console__(self, console, options):
        from rich.measure import Measurement
        from rich.text import Text

        for compact, narrow in ((False, False), (True, False), (True, True)):
            t = self.table(compact, narrow)
            if Measurement.get(console, options.update_width(10_000), t).maximum <= options.max_width:
                break  # its natural width fits
        yield t
        if self.notes:
            yield Text("\n").join(_rich_text(n) for n in self.notes)


def to_terminal(blocks: list[Block]) -> list:
    """One Rich renderable per block (text is never read as Rich markup); a table is a
    :class:`TerminalTable`, readable at 80 columns: long text cells become numbered notes."""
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
        elif isinstance(b, Video):
            out.append(_rich_text(f"[clip {b.caption}: {b.src}]", "dim"))
        elif isinstance(b, Table):
            out.append(TerminalTable(b))
        elif isinstance(b, Html) and b.text:
            out.append(Text(b.text.rstrip("\n")))
    return out
