"""The Markdown that waiter writes (``table.md``, ``report.md``) as LaTeX and HTML.

Only the subset waiter itself produces is understood: ``#`` headings, pipe tables with an
alignment row, ``![alt](path)`` images, ``- `` list items and paragraphs, with inline
```code``` and ``**bold**``. The LaTeX is a fragment to ``\\input`` into a paper (needs the
``booktabs`` and ``longtable`` packages; tables of more than ``LONG`` rows are longtables);
the HTML is a standalone page.
"""

from __future__ import annotations

import html
import re
from dataclasses import dataclass, field

LONG = 30  # tables with more rows become LaTeX longtables (they break across pages)


@dataclass
class Block:
    kind: str  # heading | table | image | list | paragraph
    text: str = ""
    level: int = 0
    rows: list[list[str]] = field(default_factory=list)  # table: header first
    align: list[str] = field(default_factory=list)  # table: l / r / c per column
    items: list[str] = field(default_factory=list)  # list items
    src: str = ""  # image path


def _cells(line: str) -> list[str]:
    line = line.strip()
    if line.startswith("|"):
        line = line[1:]
    if line.endswith("|"):
        line = line[:-1]
    return [c.strip() for c in line.split("|")]


def _align(cell: str) -> str:
    cell = cell.strip()
    if cell.startswith(":") and cell.endswith(":"):
        return "c"
    return "r" if cell.endswith(":") else "l"


def parse(markdown: str) -> list[Block]:
    blocks: list[Block] = []
    lines = markdown.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        s = line.strip()
        if not s:
            i += 1
        elif s.startswith("#"):
            level = len(s) - len(s.lstrip("#"))
            blocks.append(Block("heading", s[level:].strip(), level=level))
            i += 1
        elif s.startswith("|"):
            table = []
            while i < len(lines) and lines[i].strip().startswith("|"):
                table.append(_cells(lines[i]))
                i += 1
            has_rule = len(table) > 1 and all(re.fullmatch(r":?-+:?", c) for c in table[1] if c)
            align = [_align(c) for c in table[1]] if has_rule else ["l"] * len(table[0])
            rows = [table[0]] + table[2 if has_rule else 1:]
            width = max(len(r) for r in rows)
            rows = [r + [""] * (width - len(r)) for r in rows]
            blocks.append(Block("table", rows=rows, align=(align + ["l"] * width)[:width]))
        elif (m := re.fullmatch(r"!\[(.*?)\]\((.*?)\)", s)):
            blocks.append(Block("image", m.group(1), src=m.group(2)))
            i += 1
        elif s.startswith("- "):
            items = []
            while i < len(lines) and lines[i].strip().startswith("- "):
                items.append(lines[i].strip()[2:])
                i += 1
            blocks.append(Block("list", items=items))
        else:
            para = []
            while i < len(lines) and lines[i].strip() and not re.match(r"\s*(#|\||!\[|- )", lines[i]):
                para.append(lines[i].strip())
                i += 1
            blocks.append(Block("paragraph", " ".join(para)))
    return blocks


# ---- LaTeX ----------------------------------------------------------------------------
_TEX_ESCAPE = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
               "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}"}
_TEX_UNICODE = {"≤": r"$\le$", "≥": r"$\ge$", "±": r"$\pm$", "×": r"$\times$", "°": r"$^\circ$",
                "—": "---", "–": "--", "→": r"$\rightarrow$", "≈": r"$\approx$", "µ": r"$\mu$", "θ": r"$\theta$"}


def _tex_plain(text: str) -> str:
    out = "".join(_TEX_ESCAPE.get(ch, ch) for ch in text)
    return "".join(_TEX_UNICODE.get(ch, ch) for ch in out)


def _inline(text: str, plain, code: str, bold: str) -> str:
    """Inline ```code``` and ``**bold**`` spans: ``plain`` escapes the text, ``code`` and
    ``bold`` are format strings around the escaped span."""
    out = []
    for part in re.split(r"(`[^`]*`|\*\*[^*]+\*\*)", text):
        if part.startswith("`") and part.endswith("`") and len(part) >= 2:
            out.append(code.format(plain(part[1:-1])))
        elif part.startswith("**") and part.endswith("**") and len(part) >= 4:
            out.append(bold.format(plain(part[2:-2])))
        else:
            out.append(plain(part))
    return "".join(out)


def _tex_inline(text: str) -> str:
    return _inline(text, _tex_plain, r"\texttt{{{}}}", r"\textbf{{{}}}")


def to_latex(markdown: str) -> str:
    out = ["% written by waiter from the Markdown table(s); needs \\usepackage{booktabs,longtable}", ""]
    for b in parse(markdown):
        if b.kind == "heading":
            cmd = {1: "section*", 2: "subsection*", 3: "subsubsection*"}.get(b.level, "paragraph")
            out += [f"\\{cmd}{{{_tex_inline(b.text)}}}", ""]
        elif b.kind == "paragraph":
            out += [_tex_inline(b.text), ""]
        elif b.kind == "list":
            out += ["\\begin{itemize}"] + [f"  \\item {_tex_inline(it)}" for it in b.items] + ["\\end{itemize}", ""]
        elif b.kind == "image":
            out += ["\\begin{figure}[htbp]\\centering",
                    f"  \\includegraphics[width=\\linewidth]{{{b.src}}}",
                    f"  \\caption{{{_tex_inline(b.text)}}}", "\\end{figure}", ""]
        elif b.kind == "table":
            spec = "".join(b.align)
            head = " & ".join(f"\\textbf{{{_tex_inline(c)}}}" for c in b.rows[0]) + r" \\"
            body = [" & ".join(_tex_inline(c) for c in r) + r" \\" for r in b.rows[1:]]
            if len(body) > LONG:
                out += [f"\\begin{{longtable}}{{{spec}}}", r"\toprule", head, r"\midrule", r"\endhead",
                        *body, r"\bottomrule", r"\end{longtable}", ""]
            else:
                out += [r"\begin{table}[htbp]\centering\small", f"\\begin{{tabular}}{{{spec}}}", r"\toprule", head,
                        r"\midrule", *body, r"\bottomrule", r"\end{tabular}", r"\end{table}", ""]
    return "\n".join(out)


# ---- HTML -----------------------------------------------------------------------------
def _html_inline(text: str) -> str:
    return _inline(text, html.escape, "<code>{}</code>", "<strong>{}</strong>")


_CSS = ("body{font-family:system-ui,sans-serif;max-width:70em;margin:2em auto;padding:0 1em;color:#222}"
        "table{border-collapse:collapse;margin:1em 0;font-size:90%}"
        "th,td{border:1px solid #ccc;padding:.25em .6em}th{background:#f2f2f2}"
        "img{max-width:100%}code{background:#f4f4f4;padding:0 .2em}")


def to_html(markdown: str, title: str = "waiter report") -> str:
    out = ["<!doctype html>", "<html><head><meta charset=\"utf-8\">", f"<title>{html.escape(title)}</title>",
           f"<style>{_CSS}</style></head><body>"]
    align = {"l": "left", "r": "right", "c": "center"}
    for b in parse(markdown):
        if b.kind == "heading":
            n = min(b.level, 6)
            out.append(f"<h{n}>{_html_inline(b.text)}</h{n}>")
        elif b.kind == "paragraph":
            out.append(f"<p>{_html_inline(b.text)}</p>")
        elif b.kind == "list":
            out.append("<ul>" + "".join(f"<li>{_html_inline(it)}</li>" for it in b.items) + "</ul>")
        elif b.kind == "image":
            out.append(f"<figure><img src=\"{html.escape(b.src)}\" alt=\"{html.escape(b.text)}\">"
                       f"<figcaption>{_html_inline(b.text)}</figcaption></figure>")
        elif b.kind == "table":
            head = "".join(f"<th style=\"text-align:{align[a]}\">{_html_inline(c)}</th>"
                           for c, a in zip(b.rows[0], b.align))
            body = "".join("<tr>" + "".join(f"<td style=\"text-align:{align[a]}\">{_html_inline(c)}</td>"
                                            for c, a in zip(r, b.align)) + "</tr>" for r in b.rows[1:])
            out.append(f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
    out.append("</body></html>")
    return "\n".join(out) + "\n"
