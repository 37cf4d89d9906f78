"""table.md / report.md rendered as LaTeX (table.tex) and HTML (report.html)."""

from __future__ import annotations

import re

from waiter_cli.report.render import LONG, parse, to_html, to_latex

MD = """# demo (kind, profile default)

## Table 6 (simulated)

| configuration | tests | pass_rate % | note |
|:---|---:|---:|:---|
| Tray1 | 30 | 96.7 | `cartesian_path` ≤ 3° & **ok** |
| Tray2 | 30 | 90 | <b>raw</b> |

'as expected': the goal reached, 50% of #runs.

- one item_a
- two

![variation](plots/variation.png)
"""


def test_parse_finds_every_block_with_alignment():
    kinds = [b.kind for b in parse(MD)]
    assert kinds == ["heading", "heading", "table", "paragraph", "list", "image"]
    table = parse(MD)[2]
    assert table.align == ["l", "r", "r", "l"] and len(table.rows) == 3 and table.rows[0][2] == "pass_rate %"


def test_latex_escapes_and_uses_booktabs():
    tex = to_latex(MD)
    assert r"\section*{demo (kind, profile default)}" in tex and r"\subsection*{Table 6 (simulated)}" in tex
    assert r"\begin{tabular}{lrrl}" in tex and r"\toprule" in tex and r"\bottomrule" in tex
    assert r"\textbf{pass\_rate \%}" in tex
    assert r"\texttt{cartesian\_path} $\le$ 3$^\circ$ \& \textbf{ok} \\" in tex
    assert r"50\% of \#runs" in tex and r"\item one item\_a" in tex
    assert r"\includegraphics[width=\linewidth]{plots/variation.png}" in tex
    body = [line for line in tex.splitlines() if not line.startswith("%")]
    assert not any(re.search(r"(?<!\\)[%#_&]", line.replace(" & ", " ")) for line in body), \
        "an unescaped LaTeX special character"


def test_long_tables_become_longtables():
    rows = "\n".join(f"| {i} | x |" for i in range(LONG + 1))
    tex = to_latex(f"| trial | v |\n|---:|:---|\n{rows}\n")
    assert r"\begin{longtable}{rl}" in tex and r"\endhead" in tex and r"\begin{table}" not in tex
    assert tex.count(r" \\") == LONG + 2  # header + rows


def test_html_is_escaped_and_aligned():
    page = to_html(MD, "t")
    assert page.startswith("<!doctype html>") and "<h1>demo (kind, profile default)</h1>" in page
    assert '<th style="text-align:right">tests</th>' in page and '<td style="text-align:right">30</td>' in page
    assert "&lt;b&gt;raw&lt;/b&gt;" in page and "<b>raw</b>" not in page
    assert "<code>cartesian_path</code>" in page and "<strong>ok</strong>" in page
    assert '<img src="plots/variation.png" alt="variation">' in page and "<li>one item_a</li>" in page
