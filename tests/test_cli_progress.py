"""The progress bars fit an 80-column terminal: the count and the times stay on the line."""

from __future__ import annotations

import io

from rich.console import Console

from waiter_cli.runner.progress import RunProgress


def terminal() -> Console:
    return Console(width=80, record=True, force_terminal=True, file=io.StringIO())


def rendered(bars: RunProgress, console: Console) -> list[str]:
    """The bars' lines as the terminal shows them (after the live display stopped)."""
    console.export_text(clear=True)  # drop what the live display recorded
    console.print(bars.bars.make_tasks_table(bars.bars.tasks))
    return console.export_text(clear=True).splitlines()


def test_a_suite_line_fits_80_columns_with_its_count_and_times():
    console = terminal()
    with RunProgress("suite thesis-profiles", 240, console=console) as bars:
        on_start, on_row = bars.campaign("manipulation_workspace-thesis-profile", "2/5")
        on_start(160, {"pass": 100, "fail": 21, "error": 3})
        for status in ("pass", "fail", "error"):
            on_row({"status": status})
        for task in bars.bars.tasks:  # an hour-long run: the widest times
            task.start_time -= 3725
    lines = rendered(bars, console)
    assert len(lines) == 2, lines
    overall, campaign = lines
    assert all(len(line) <= 80 for line in lines), lines
    assert overall.startswith("2/5 manipulation") and "…" in overall
    assert " 127/240 " in overall and "101 pass 22 fail 4 err" in overall
    assert " 127/160 " in campaign and "101 pass 22 fail 4 err" in campaign
    for line in lines:
        assert "1:02:05<" in line  # elapsed (h:mm:ss), then the time remaining


def test_a_campaign_line_keeps_a_short_name_whole_and_shows_minutes():
    console = terminal()
    with RunProgress(console=console) as bars:
        on_start, on_row = bars.campaign("perception")
        on_start(10, {})
        on_row({"status": "pass"})
        bars.bars.tasks[0].start_time -= 65
    (line,) = rendered(bars, console)
    assert line.startswith("perception ") and " 1/10 " in line and "1 pass 0 fail 0 err" in line
    assert "1:05<" in line and len(line) <= 80


def test_nothing_is_drawn_before_the_first_trials():
    """An error before any trial (e.g. a bad --backend) leaves no empty bar or blank line."""
    console = terminal()
    with RunProgress(console=console) as bars:
        bars.campaign("perception")
    assert console.export_text() == ""
    assert not bars.started
