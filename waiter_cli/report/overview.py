"""The report's overview: one group of rows per thesis table (5 perception, 6 manipulation,
7 navigation repeatability, 8 navigation scenarios, 9 integration), the thesis's figure beside
waiter's under its default profile and under the thesis's profile, each with a 95 % interval
and a verdict against the thesis (see :mod:`waiter_cli.report.stats`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Union

import numpy as np

from waiter_cli.report.folders import Campaign
from waiter_cli.report.stats import (BOOT_RESAMPLES, BOOT_SEED, Verdict, fisher_verdict, finite, mean_text,
                                     rate_text, welch_verdict)
from waiter_cli.report.table import Table

Counts = tuple  # (k, n)
Value = Union[Counts, np.ndarray]
NOT_RUN = "not run"
# Table 8: the thesis lists this configuration as 0 pass / 5 fail, the failure being the required
# refusal; waiter's pass is that refusal, so the thesis's "as expected" count is its fail count.
EXPECTED_REFUSAL = {"goal too close to the wall"}


@dataclass
class Measure:
    """One overview row: ``thesis`` is (k, n) for a pass rate or the per-trial values for an
    error (lower is better); ``ours(campaign)`` gives the same from a campaign folder."""

    label: str
    thesis: Value
    ours: Callable[[Campaign], Value]
    only: tuple | None = None  # the configurations a campaign must have run for this row (a combined row)
    needs: str | None = None  # the configuration a campaign must have run for this row ("not run" else)

    def cell(self, c: Campaign) -> list[str]:
        """The campaign's value and verdict for this row ("" when the row is another run's combination)."""
        if self.only is not None and run_key(c) != self.only:
            return ["", ""]
        v = self.value(c)
        if v is None:
            return [NOT_RUN, ""]
        return [self.text(v, len(c.rows)), self.verdict(v).text()]

    def value(self, c: Campaign) -> Value | None:
        """The campaign's value for this row; None when the row is not the campaign's (another
        run's combination, or a configuration it did not run)."""
        if self.only is not None and run_key(c) != self.only:
            return None
        if self.needs is not None and c.configurations and self.needs not in c.configurations_run:
            return None
        return self.ours(c)

    @property
    def is_rate(self) -> bool:
        return isinstance(self.thesis, tuple)

    def text(self, v: Value, trials: int | None = None) -> str:
        """A rate as k/n with its interval; values as mean ± sd with theirs (n when fewer than ``trials``)."""
        return rate_text(*v) if self.is_rate else mean_text(v, trials=trials)

    def verdict(self, v: Value) -> Verdict:
        return fisher_verdict(*v, *self.thesis) if self.is_rate else welch_verdict(v, self.thesis)


@dataclass(frozen=True)
class ThesisTable:
    number: int
    title: str
    kind: str
    profiles: tuple[str, str]  # waiter's default profile, the thesis's
    measures: Callable[[list[Campaign]], list[Measure]]  # given the compared campaigns

    @property
    def label(self) -> str:
        return f"Table {self.number}: {self.title}"

    @property
    def anchor(self) -> str:
        from waiter_cli.report.render import slug

        return slug(self.label)


def _rows(c: Campaign, where=None) -> list[dict]:
    return [r for r in c.rows if where is None or where(r)]


def passed(where=None) -> Callable[[Campaign], Counts]:
    def count(c: Campaign) -> Counts:
        rs = _rows(c, where)
        return sum(r.get("status") == "pass" for r in rs), len(rs)
    return count


def values(key: str, where=None) -> Callable[[Campaign], np.ndarray]:
    return lambda c: finite(r.get(key) for r in _rows(c, where))


def _thesis(name: str) -> list[dict]:
    from waiter_cli.thesis import table

    return table(name)


def run_key(c: Campaign) -> tuple:
    """The configurations a campaign ran, in its order (() for a kind without configurations)."""
    return tuple(c.configurations_run) if c.configurations else ()


def configuration_measures(thesis: dict[str, Counts], picks: list[Campaign], what: str, everything: str,
                           match: Callable[[str], str | None] = lambda name: name,
                           rows: str = "thesis", bare: bool = False) -> list[Measure]:
    """The rows of a table made of configurations: one combined row per distinct set of configurations
    the compared campaigns ran, against the thesis's matching configurations only (``everything``, e.g.
    "all trays", only when a campaign ran all of its configurations and they cover the thesis's), then one
    row per configuration: the thesis's (``rows="thesis"``) or the campaigns' own, each against the
    thesis configuration ``match`` gives (``rows="waiter"``, Table 9's one thesis test), labelled
    ``what, name`` (``bare``: the name alone)."""
    def combined(key: tuple, c: Campaign | None) -> Measure:
        ran = [n for n in key if match(n) in thesis]
        matched = list(dict.fromkeys(match(n) for n in ran))
        kn = (sum(thesis[t][0] for t in matched), sum(thesis[t][1] for t in matched))
        complete = c is None or not c.configurations or (set(c.configurations) <= set(key)
                                                         and set(matched) == set(thesis))
        ours = passed() if c is None or not c.configurations else \
            passed(lambda r, ran=tuple(ran or key): r.get("configuration") in ran)  # none matches: all it ran
        if complete:
            return Measure(f"{what}, {everything}", tuple(map(sum, zip(*thesis.values()))) if c is None else kn,
                           ours, only=None if c is None else key)
        label = f"{what}, {', '.join(ran)} only (the configurations run; thesis: the same configurations)" if ran \
            else f"{what}: ran {', '.join(key)}, none of the thesis's configurations"
        return Measure(label, kn, ours, only=key)

    keys = list(dict.fromkeys(run_key(c) for c in picks))
    out = [combined(k, next(c for c in picks if run_key(c) == k)) for k in keys] or [combined((), None)]
    if len(out) == 1 and all(run_key(c) == keys[0] for c in picks):
        out[0].only = None  # one combination: every compared campaign fills it
    if rows == "thesis":
        names = list(thesis)
    else:
        names = list(dict.fromkeys(n for c in picks for n in c.configurations if match(n) in thesis))
    return out + [Measure(name if bare else f"{what}, {name}", thesis[match(name)],
                          passed(lambda r, name=name: r.get("configuration") == name), needs=name) for name in names]


def _t5(picks: list[Campaign]) -> list[Measure]:
    t5 = _thesis("table5_perception")

    def err(side: str) -> np.ndarray:
        return np.array([1000 * np.sqrt(sum((float(r[f"{side}_computed_{a}"]) - float(r[f"{side}_actual_{a}"])) ** 2
                                            for a in "xyz")) for r in t5])

    def found(c: Campaign) -> Counts:
        ok = [len(finite([r.get("left_err_3d_mm"), r.get("right_err_3d_mm")])) == 2 for r in c.rows]
        return sum(ok), len(ok)

    return [Measure("both handles found", (len(t5), len(t5)), found),
            Measure("left handle 3D error (mm)", err("left"), values("left_err_3d_mm")),
            Measure("right handle 3D error (mm)", err("right"), values("right_err_3d_mm"))]


def _confs(name: str) -> dict[str, dict]:
    from waiter_cli.thesis import configurations

    return configurations(name)


def _t6(picks: list[Campaign]) -> list[Measure]:
    confs = {name: (c["pass"], c["tests"]) for name, c in _confs("table6_manipulation").items()}
    return configuration_measures(confs, picks, "pass", "all trays")


def _t7(picks: list[Campaign]) -> list[Measure]:
    t7 = _thesis("table7_navigation_repeatability")
    err = np.array([1000 * np.hypot(float(r["achieved_x"]) - float(r["goal_x"]),
                                    float(r["achieved_y"]) - float(r["goal_y"])) for r in t7])
    reached = (lambda r: str(r.get("reached")).lower() in ("true", "1"))
    return [Measure("pass (goal reached)", (len(t7), len(t7)), passed()),
            Measure("position error (mm)", err, values("pos_error_mm", reached))]


def _t8(picks: list[Campaign]) -> list[Measure]:
    confs = {name: (c["fail"] if name in EXPECTED_REFUSAL else c["pass"], c["tests"])
             for name, c in _confs("table8_navigation_scenarios").items()}
    return configuration_measures(confs, picks, "as expected", "all", bare=True)


def _t9(picks: list[Campaign]) -> list[Measure]:
    """The thesis ran one configuration (the whole task from its start pose); each of waiter's
    configurations is that task (``from the cafe`` drives to the tray table first), so each is
    compared with it, and so is any combination of them."""
    confs = {name: (c["pass"], c["tests"]) for name, c in _confs("table9_integration").items()}
    [task] = confs
    return configuration_measures(confs, picks, "pass", "all configurations", match=lambda name: task, rows="waiter")


THESIS_TABLES = (
    ThesisTable(5, "perception", "perception", ("default", "thesis"), _t5),
    ThesisTable(6, "manipulation", "manipulation", ("default", "thesis"), _t6),
    ThesisTable(7, "navigation repeatability", "navigation", ("safe", "fast"), _t7),
    ThesisTable(8, "navigation scenarios", "navigation_scenarios", ("safe", "fast"), _t8),
    ThesisTable(9, "integration", "integration", ("default", "thesis"), _t9),
)


def _base_name(c: Campaign) -> str:
    return c.name[: -len(c.profile) - 1] if c.name.endswith(f"-{c.profile}") else c.name


def ordered(spec: ThesisTable, campaigns: list[Campaign]) -> list[Campaign]:
    """The table's campaigns (its kind): default profile, then the thesis's, then others; within a
    profile the campaign named after the kind (e.g. ``perception``, ``perception-thesis``) first."""
    mine = [c for c in campaigns if c.kind == spec.kind]
    rank = {p: i for i, p in enumerate(spec.profiles)}
    return sorted(mine, key=lambda c: (rank.get(c.profile, len(rank)), c.profile, _base_name(c) != spec.kind,
                                       c.name))


def chosen(spec: ThesisTable, campaigns: list[Campaign], profile: str) -> Campaign | None:
    """The campaign compared in the overview for ``profile`` (the first of :func:`ordered`)."""
    return next((c for c in ordered(spec, campaigns) if c.profile == profile), None)


NOTES = [
    "k/n = pass rate [95 % Wilson interval, %]; errors: mean ± sd [95 % bootstrap interval of the mean, "
    f"{BOOT_RESAMPLES} resamples, seed {BOOT_SEED}], n = the trials with a value when not all have one.",
    "Verdict against the thesis at 95 % (two-sided): pass rates by Fisher's exact test on the pass/fail counts; "
    "errors (Tables 5 and 7) by Welch's t-test against the thesis's per-trial errors, recomputed from its "
    "published rows (lower is better). \"no difference\" means not distinguishable at 95 %, not equal.",
    "Profiles: Tables 5, 6 and 9 `default` (waiter's method) and `thesis` (the thesis's method); "
    "Tables 7 and 8 `safe` (0.35 m/s) and `fast` (the thesis's 1.85 m/s).",
    "Table 8: the thesis lists \"goal too close to the wall\" as 0 pass / 5 fail, the refusal being the "
    "required behaviour; it is counted here as 5/5 as expected, as waiter's pass is that refusal.",
    "Tables 6, 8 and 9: a campaign is compared only with the thesis's configurations it ran; a combined row "
    "covers \"all\" only when every configuration ran. \"partial (k of n trials)\": fewer trials finished "
    "than the campaign's configurations hold (e.g. `--trials 4`).",
    "Table 9: the thesis ran one configuration (the whole task from its start); each of waiter's configurations "
    "is compared with it.",
]


def thesis_failures_note() -> str:
    """Table 9's failure kinds as the thesis lists them (its CSV), beside which the integration
    section lists waiter's failure reasons."""
    [(task, t)] = _confs("table9_integration").items()
    kinds = "; ".join(f"{count}x {kind}" for count, kind in t["failures"])
    return f"Table 9: the thesis's {t['fail']} failures of {t['tests']}: {kinds} (waiter's: in its section)."


def table_measures(campaigns: list[Campaign]):
    """(spec, picks, measures) per thesis table in table order: the campaign chosen for each of
    the table's profiles (None: not run) and the table's measures over those run."""
    for spec in THESIS_TABLES:
        picks = [chosen(spec, campaigns, p) for p in spec.profiles]
        yield spec, picks, spec.measures([c for c in picks if c is not None])


def overview(campaigns: list[Campaign]) -> Table:
    """The overview table over every thesis table, in table order."""
    from waiter_cli.report.method_note import method_notes

    rows: list[list] = []
    used: list[str] = []
    chosen_by: dict[int, list] = {}
    for spec, picks, measures in table_measures(campaigns):
        chosen_by[spec.number] = list(zip(spec.profiles, picks))
        used += [f"`{c.rel.as_posix()}` ({c.profile}{', ' + c.partial if c.partial else ''})"
                 for c in picks if c is not None]
        for i, m in enumerate(measures):
            cells: list = [f"[{spec.label}](#{spec.anchor})" if i == 0 else "", m.label,
                           m.text(m.thesis, len(m.thesis))]
            for profile, c in zip(spec.profiles, picks):
                if c is None:
                    cells += [NOT_RUN if i == 0 else "", ""]
                    continue
                value, verdict = m.cell(c)
                if i == 0 and c.partial:
                    value = f"{value}; {c.partial}" if value else c.partial
                cells += [value, verdict]
            rows.append(cells)
    notes = NOTES + [thesis_failures_note(), *method_notes(chosen_by), f"Compared: {', '.join(used)}." if used else "No thesis table was run."]
    return Table(["thesis table", "measure", "thesis", "waiter, default profile", "vs thesis",
                  "waiter, thesis profile", "vs thesis"], rows,
                 "Overview: waiter against the thesis, default profile (`default` / `safe`) and the thesis's "
                 "(`thesis` / `fast`):", align=["l", "l", "r", "r", "l", "r", "l"], notes=notes)
