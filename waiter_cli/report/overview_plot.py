"""The overview's figure: the pass rate of every thesis table's rows (the overview's rate rows,
:mod:`waiter_cli.report.overview`), the thesis beside waiter's default and thesis profiles, each
with its Wilson 95 % interval (:func:`waiter_cli.report.stats.wilson`)."""

from __future__ import annotations

import re
import textwrap
from pathlib import Path

from waiter_cli.report.folders import Campaign

FILE = "report_overview.png"
CAPTION = ("Pass rate per thesis table and configuration: the thesis (black) beside waiter under its default "
           "profile (blue) and under the thesis's profile (orange), each with its Wilson 95 % interval; "
           "a missing marker is a profile not run.")


def overview_rows(campaigns: list[Campaign]) -> list[tuple[str, list]]:
    """(label, [thesis (k, n), default profile's (k, n) or None, thesis profile's or None]) for
    every pass-rate row of the overview, in table order; tables no campaign ran are left out."""
    from waiter_cli.report.overview import table_measures

    out = []
    for spec, picks, measures in table_measures(campaigns):
        if not any(picks):
            continue
        for m in measures:
            if not m.is_rate:
                continue
            ours = [None if c is None else m.value(c) for c in picks]
            if not any(v is not None and v[1] > 0 for v in ours):
                continue
            label = re.sub(r"\s*\(.*\)", "", m.label)
            out.append((f"Table {spec.number}: {label}", [m.thesis, *ours]))
    return out


def overview_figure(campaigns: list[Campaign], out: Path) -> Path | None:
    """Draw the figure into ``out`` (removing a stale one when there is nothing to draw); its path or None."""
    rows = overview_rows(campaigns)
    out = Path(out)
    if not rows:
        out.unlink(missing_ok=True)
        return None
    key = _key(rows)
    if _drawn_key(out) == key:
        return out  # the same rows drawn before: matplotlib is not even imported
    from waiter_cli.report.figures import pyplot, save_figure
    from waiter_cli.report.stats import wilson

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(8.5, max(2.4, 0.42 * len(rows) + 1.5)))
    series = (("thesis", "k", "s", -0.22), ("waiter, default profile", "tab:blue", "o", 0.0),
              ("waiter, thesis profile", "tab:orange", "^", 0.22))
    for j, (name, colour, marker, dy) in enumerate(series):
        for i, (_, vals) in enumerate(rows):
            v = vals[j]
            if v is None or v[1] <= 0:
                continue
            k, n = v
            lo, hi = wilson(k, n)
            y = i + dy
            ax.plot([100 * lo, 100 * hi], [y, y], color=colour, lw=1.6)
            ax.plot([100 * k / n], [y], marker=marker, color=colour, ls="", ms=6)
    tables = [label.split(":")[0] for label, _ in rows]
    for i in range(1, len(rows)):
        if tables[i] != tables[i - 1]:
            ax.axhline(i - 0.5, color="0.8", lw=0.8)
    ax.set_yticks(range(len(rows)), ["\n".join(textwrap.wrap(label, 42)) for label, _ in rows], fontsize=8)
    ax.set_ylim(len(rows) - 0.5, -0.5)
    ax.set_xlim(-2, 102)
    ax.set_xlabel("pass rate (%), Wilson 95 % interval")
    ax.grid(axis="x", alpha=0.3)
    handles = [plt.Line2D([], [], color=colour, marker=marker, lw=1.6, label=name)
               for name, colour, marker, _ in series]  # all three, also when a profile did not run
    ax.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=3, fontsize=8, frameon=False)
    save_figure(fig, out, metadata={KEY: key})  # the rows' key kept in the PNG
    return out


KEY = "waiter-overview-key"


def _key(rows) -> str:
    import hashlib

    return hashlib.sha1(repr((rows, CAPTION, Path(__file__).stat().st_mtime_ns)).encode()).hexdigest()


def _drawn_key(png: Path) -> str | None:
    """The key an earlier figure was drawn with (a PNG text chunk), None if there is none."""
    if not png.is_file():
        return None
    try:
        from PIL import Image

        with Image.open(png) as im:
            return im.text.get(KEY)
    except (OSError, ValueError):
        return None
