"""The Rich progress bars of ``waiter run campaign`` and ``waiter run suite`` (on stderr):
one bar per campaign with its pass / fail / error counts, and for a suite an overall bar
over all its trials that says which campaign runs. A line fits an 80-column terminal: the
description is cut with an ellipsis, counts and times are compact (``10 pass 1 fail 0 err
1:05<3:20``, elapsed < remaining)."""

from __future__ import annotations

from collections.abc import Callable


def _clock(seconds: float | None) -> str:
    """``m:ss``, or ``h:mm:ss`` from an hour on; ``-:--`` when unknown."""
    if seconds is None:
        return "-:--"
    s = int(seconds)
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


def _time_column():
    """Elapsed and remaining time in one compact column: ``1:05<3:20``."""
    from rich.progress import ProgressColumn
    from rich.text import Text

    class TimeColumn(ProgressColumn):
        def render(self, task) -> Text:
            remaining = None if task.finished else task.time_remaining
            tail = "" if task.finished else f"<{_clock(remaining)}"
            return Text(f"{_clock(task.finished_time if task.finished else task.elapsed)}{tail}",
                        style="yellow", no_wrap=True)

    return TimeColumn()


class RunProgress:
    """``with RunProgress() as bars: on_start, on_row = bars.campaign(name)``, then pass the
    two callbacks to the driver's ``run_campaign``. ``total`` (a suite's trials over all its
    campaigns) adds the overall bar titled ``title``."""

    def __init__(self, title: str | None = None, total: int | None = None, console=None):
        from rich.console import Console
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn
        from rich.table import Column

        self.console = console or Console(stderr=True)
        # the rest needs up to 52 columns (3-digit counts, hour-long times): 80 columns leave 18
        bar = 10 if self.console.width <= 100 else 20
        desc = max(10, min(48, self.console.width - bar - 52))
        self.bars = Progress(TextColumn("[bold]{task.description}", table_column=Column(
                                 width=desc, no_wrap=True, overflow="ellipsis")),
                             BarColumn(bar_width=bar), MofNCompleteColumn(),
                             TextColumn("[green]{task.fields[p]} pass [yellow]{task.fields[f]} fail "
                                        "[red]{task.fields[e]} err", table_column=Column(no_wrap=True)),
                             _time_column(), console=self.console)
        self.title = title
        self.totals = {"pass": 0, "fail": 0, "error": 0}
        self.overall = None
        self.started = False
        if total is not None:
            self.overall = self.bars.add_task(title or "all", total=total, p=0, f=0, e=0)

    def __enter__(self) -> RunProgress:
        return self  # the bars appear with the first trials: an error before them prints no empty bar

    def __exit__(self, *exc) -> None:
        if self.started:
            self.bars.stop()

    def _start(self) -> None:
        if not self.started:
            self.started = True
            self.bars.start()

    def _update_overall(self, advance: int) -> None:
        if self.overall is not None:
            t = self.totals
            self.bars.update(self.overall, advance=advance, p=t["pass"], f=t["fail"], e=t["error"])

    def campaign(self, label: str, position: str = "", say_resuming: bool = True) -> tuple[Callable, Callable]:
        """Callbacks ``on_start(total, done)`` and ``on_row(row)`` for one campaign's bar;
        ``position`` (e.g. ``2/5``) goes first into the overall bar's description."""
        if self.overall is not None and position:
            self.bars.update(self.overall, description=f"{position} {label} ({self.title})")  # ellipsised
        counts = {"pass": 0, "fail": 0, "error": 0}
        task = None

        def on_start(total: int, done: dict[str, int]) -> None:
            nonlocal task
            self._start()
            skipped = sum(done.values())
            if skipped and say_resuming:
                which = f" {label}" if self.overall is not None else ""
                self.console.print(f"resuming{which}: {skipped} of {total} trials already done")
            counts.update(done)
            for k, v in done.items():
                self.totals[k] += v
            self._update_overall(skipped)
            task = self.bars.add_task(label, total=total, completed=skipped, p=counts["pass"], f=counts["fail"],
                                      e=counts["error"])

        def on_row(row: dict) -> None:
            counts[row["status"]] += 1
            self.totals[row["status"]] += 1
            self.bars.update(task, advance=1, p=counts["pass"], f=counts["fail"], e=counts["error"])
            self._update_overall(1)

        return on_start, on_row

    def variants(self, names: list[str], per_variant_bars: int = 12) -> tuple[Callable, Callable]:
        """Callbacks ``on_start(k, total, done)`` and ``on_row(k, row)`` for the driver's
        ``run_many`` over a sweep's variants ``names``: the overall bar (give ``total``), one
        bar per variant when there are at most ``per_variant_bars`` of them, and one
        "resuming" line for all variants."""
        bars = [self.campaign(n, say_resuming=False) for n in names] if len(names) <= per_variant_bars else None
        resumed = {"trials": 0, "total": 0, "complete": 0}

        def on_start(k: int, total: int, done: dict[str, int]) -> None:
            self._start()
            n = sum(done.values())
            resumed["trials"] += n
            resumed["total"] += total
            resumed["complete"] += n >= total
            if bars is not None:
                bars[k][0](total, done)
            else:
                for s, v in done.items():
                    self.totals[s] += v
                self._update_overall(n)
            if k == len(names) - 1 and resumed["trials"]:
                self.console.print(f"resuming: {resumed['trials']} of {resumed['total']} trials already done "
                                   f"({resumed['complete']} of {len(names)} variants complete)")

        def on_row(k: int, row: dict) -> None:
            if bars is not None:
                bars[k][1](row)
            else:
                self.totals[row["status"]] += 1
                self._update_overall(1)

        return on_start, on_row
