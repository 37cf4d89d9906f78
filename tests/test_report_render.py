"""A document of blocks rendered as Markdown (table.md), LaTeX (table.tex), HTML (report.html)
and Rich (the terminal), and kept as data (tables.json)."""

from __future__ import annotations

import json
import math
import re

from rich.console import Console

from waiter_cli.report.render import LONG, to_html, to_latex, to_markdown, to_terminal
from waiter_cli.report.table import Bullets, Heading, Image, Paragraph, Table, from_dict, to_dict

TABLE = Table(["configuration", "tests", "pass_rate %", "note"],
              [["Tray1", 30, 96.66, "`cartesian_path` ≤ 3° & **ok**"],
               ["Tray2", 30, math.nan, "<b>raw</b> a|b"],
               ["Tray3", None, 90.0, ""]],
              caption="Runs per tray:", digits=[None, None, 1, None], notes=["50% of #runs"])
DOC = [Heading("demo (kind, profile default)", 1), Heading("Table 6 (simulated)", 2), TABLE,
       Paragraph("'as expected': the goal reached, see [table.md](st/table.md)."),
       Bullets(["one item_a", "two"]), Image("plots/variation.png", "variation")]
CELLS = [["Tray1", "30", "96.7", "`cartesian_path` ≤ 3° & **ok**"], ["Tray2", "30", "—", "<b>raw</b> a|b"],
         ["Tray3", "—", "90.0", ""]]


def test_cells_are_formatted_and_aligned_by_default():
    assert TABLE.text_rows() == CELLS
    assert TABLE.alignment() == ["l", "r", "r", "l"]  # text left, numbers (and missing numbers) right
    assert Table(["a"], [[1]], align=["c"]).alignment() == ["c"]


def test_markdown_has_every_cell():
    md = to_markdown(DOC)
    assert md.startswith("# demo (kind, profile default)\n\n## Table 6 (simulated)\n\nRuns per tray:\n\n")
    assert "| configuration | tests | pass_rate % | note |\n|:---|---:|---:|:---|\n" in md
    assert "| Tray1 | 30 | 96.7 | `cartesian_path` ≤ 3° & **ok** |" in md
    assert r"| Tray2 | 30 | — | <b>raw</b> a\|b |" in md and "| Tray3 | — | 90.0 |  |" in md
    assert "\n\n50% of #runs\n\n" in md and "- one item_a\n- two" in md and "![variation](plots/variation.png)" in md


def test_latex_escapes_and_uses_booktabs():
    tex = to_latex(DOC)
    assert r"\section*{demo (kind, profile default)}" in tex and r"\subsection*{Table 6 (simulated)}" in tex
    assert r"\begin{tabular}{lrrl}" in tex and r"\toprule" in tex and r"\bottomrule" in tex
    assert r"\caption{Runs per tray}" in tex and r"\textbf{pass\_rate \%}" in tex
    assert r"Tray1 & 30 & 96.7 & \texttt{cartesian\_path} $\le$ 3$^\circ$ \& \textbf{ok} \\" in tex
    assert r"Tray2 & 30 & --- & \textless{}b\textgreater{}raw\textless{}/b\textgreater{} a\textbar{}b \\" in tex
    assert r"50\% of \#runs" in tex and r"\item one item\_a" in tex
    assert r"see table.md (\texttt{st/table.md})" in tex
    assert r"\includegraphics[width=\linewidth]{plots/variation.png}" in tex
    body = [line for line in tex.splitlines() if not line.startswith("%")]
    assert not any(re.search(r"(?<!\\)[%#_&]", line.replace(" & ", " ")) for line in body), \
        "an unescaped LaTeX special character"


def test_long_tables_become_longtables():
    long = Table(["trial", "v"], [[i, "x"] for i in range(LONG + 1)], caption="All trials:")
    tex = to_latex([long])
    assert r"\begin{longtable}{rl}" in tex and r"\endhead" in tex and r"\begin{table}" not in tex
    assert r"\caption{All trials} \\" in tex
    assert tex.count(r" \\") == LONG + 3  # caption + header + rows
    assert r"\begin{tabular}" in to_latex([Table(["trial"], [[i] for i in range(LONG)])])


def test_html_is_escaped_and_aligned():
    page = to_html(DOC, "t <1>")
    assert page.startswith("<!doctype html>") and "<title>t &lt;1&gt;</title>" in page
    assert '<h1 id="demo-kind-profile-default">demo (kind, profile default)</h1>' in page
    assert "<h2>Table 6 (simulated)</h2>" in page and "<caption>Runs per tray</caption>" in page
    assert '<th style="text-align:right">tests</th>' in page and '<td style="text-align:right">30</td>' in page
    assert "&lt;b&gt;raw&lt;/b&gt; a|b" in page and "<b>raw</b>" not in page
    assert "<code>cartesian_path</code>" in page and "<strong>ok</strong>" in page
    assert '<a href="st/table.md">table.md</a>' in page and '<p class="note">50% of #runs</p>' in page
    assert '<img src="plots/variation.png" alt="variation">' in page and "<li>one item_a</li>" in page


def test_html_folds_long_tables_and_embeds_images(tmp_path):
    (tmp_path / "plots").mkdir()
    (tmp_path / "plots" / "variation.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    trials = Table(["trial"], [[0], [1]], caption="Every trial:", fold=True)
    page = to_html([*DOC, trials, Table(["t"], [[i] for i in range(LONG + 1)])], "t", base=tmp_path)
    assert '<details><summary>Every trial (2 rows)</summary><div class="wide"><table><thead>' in page  # marked fold
    assert f"<details><summary>table ({LONG + 1} rows)</summary>" in page  # longer than LONG
    assert page.count("<details>") == 2 and "<caption>Runs per tray</caption>" in page  # the rest as is
    assert '<img src="data:image/png;base64,iVBORw0KGgo=" alt="variation">' in page
    assert "![variation](plots/variation.png)" in to_markdown([*DOC, trials])  # Markdown: as is
    assert from_dict(to_dict([trials]))[0].fold is True


def test_terminal_is_rich_with_the_same_cells():
    from rich.table import Table as RichTable

    from waiter_cli.report.render import TerminalTable

    out = to_terminal(DOC)
    assert len(out) == len(DOC)
    assert isinstance(out[2], TerminalTable)
    table = out[2].table()
    assert isinstance(table, RichTable) and table.row_count == 3
    assert [c.header.plain for c in table.columns] == TABLE.columns
    assert [c.justify for c in table.columns] == ["left", "right", "right", "left"]
    console = Console(width=200, record=True, color_system=None)
    for r in out:
        console.print(r)
    text = console.export_text()
    for row in CELLS:
        line = next(x for x in text.splitlines() if row[0] in x)
        plain = [c.replace("`", "").replace("**", "") for c in row]
        assert all(c in line for c in plain), (row, line)
    assert "<b>raw</b>" in text and "Runs per tray:" in text and "50% of #runs" in text  # no Rich markup read


def test_a_document_round_trips_through_json():
    data = json.loads(json.dumps(to_dict(DOC), allow_nan=False))
    assert data["blocks"][2]["type"] == "table" and data["blocks"][2]["rows"][1][2] is None  # NaN is null
    back = from_dict(data)
    assert [type(b) for b in back] == [type(b) for b in DOC]
    assert back[2].rows[0] == TABLE.rows[0] and back[2].digits == TABLE.digits and back[2].notes == TABLE.notes
    assert to_markdown(back) == to_markdown(DOC) and to_latex(back) == to_latex(DOC)
