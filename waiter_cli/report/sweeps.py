"""A sweep's comparison: its variants side by side (``waiter report`` and the end of a sweep run).

A *variant* folder is a campaign folder whose campaign.yaml has a ``sweep`` entry; the
variants in one folder form a sweep, described by that folder's ``sweep.json`` (axes, variant
order, the kind's key metrics; when it is missing the axes are read from the variants). The
comparison is a table (variant, its values, trials, pass k/n with the Wilson 95 % interval,
errors, the medians of the key metrics), ``plots/pass_rate.png`` (pass rate per variant,
Wilson intervals as error bars) and ``plots/metrics.png`` (a box plot per key metric across
the variants, as OMPL's Planner Arena shows planners), written into the sweep's folder.

Key metrics: those ``sweep.json`` lists (the kind's ``key_metrics``) that have a value; else
the numeric columns, timings (``*_s``) aside, whose medians differ between variants (at most
``FALLBACK_METRICS``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from waiter_cli.report.folders import Campaign, find_campaigns
from waiter_cli.report.stats import finite, rate_text, wilson
from waiter_cli.report.table import Block, Image, Paragraph, Table

MAX_METRICS = 6
FALLBACK_METRICS = 4
PASS_PNG, METRICS_PNG = "pass_rate.png", "metrics.png"


@dataclass
class SweepFolder:
    path: Path
    rel: Path  # relative to the report's root
    doc: dict
    variants: list[tuple[dict, Campaign]] = field(default_factory=list)  # (sweep.json entry, its folder)

    @property
    def name(self) -> str:
        return str(self.doc.get("sweep") or self.path.name)

    @property
    def axes(self) -> list[dict]:
        return list(self.doc.get("axes") or [])


def _read_doc(folder: Path) -> dict:
    try:
        doc = json.loads((folder / "sweep.json").read_text())
        return doc if isinstance(doc, dict) else {}
    except (OSError, ValueError):
        return {}


def _derived_axes(campaigns: list[Campaign]) -> list[dict]:
    axes: dict[str, list] = {}
    for c in campaigns:
        for k, v in (c.resolved["sweep"].get("values") or {}).items():
            if v not in axes.setdefault(k, []):
                axes[k].append(v)
    return [{"key": k, "name": k.split(".")[-1], "values": vs} for k, vs in axes.items()]


def find_sweeps(root: Path, campaigns: list[Campaign]) -> tuple[list[SweepFolder], list[Campaign]]:
    """The sweeps among ``campaigns`` (variant folders grouped by the folder holding them), and
    the campaigns that are no variant."""
    groups: dict[Path, list[Campaign]] = {}
    rest = []
    for c in campaigns:
        if isinstance(c.resolved.get("sweep"), dict):
            groups.setdefault(c.path.parent, []).append(c)
        else:
            rest.append(c)
    sweeps = []
    for folder, cs in sorted(groups.items()):
        doc = _read_doc(folder)
        if not doc.get("axes"):
            doc = {**doc, "axes": _derived_axes(cs)}
        by_folder = {c.path.name: c for c in cs}
        entries = [e for e in doc.get("variants") or [] if isinstance(e, dict) and e.get("folder") in by_folder]
        listed = {e["folder"] for e in entries}
        entries += [{"name": c.path.name, "folder": c.path.name, "values": c.resolved["sweep"].get("values") or {}}
                    for c in cs if c.path.name not in listed]
        sweeps.append(SweepFolder(folder, folder.relative_to(root), doc,
                                  [(e, by_folder[e["folder"]]) for e in entries]))
    return sweeps, rest


def _is_number(v) -> bool:
    return len(finite([v])) == 1 and not isinstance(v, bool) and str(v).strip().lower() not in ("true", "false")


def key_metrics(sweep: SweepFolder) -> list[str]:
    rows = [r for _, c in sweep.variants for r in c.rows]
    have = {k for r in rows for k, v in r.items() if _is_number(v)}
    listed = [m for m in sweep.doc.get("metrics") or [] if m in have]
    if listed:
        return listed[:MAX_METRICS]
    cols = [k for k in (sweep.variants[0][1].rows[0] if rows and sweep.variants[0][1].rows else {})
            if k in have and k not in ("trial", "seed") and not k.endswith("_s")]
    varying = []
    for k in cols:
        medians = {float(np.median(v)) for _, c in sweep.variants if len(v := finite(c.column(k)))}
        if len(medians) > 1:
            varying.append(k)
    return varying[:FALLBACK_METRICS]


def _value_cell(v):
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return v
    return v if isinstance(v, str) else json.dumps(v, default=str)


def _counts(c: Campaign) -> tuple[int, int, int]:
    status = c.column("status")
    return status.count("pass"), len(status), status.count("error")


def comparison_table(sweep: SweepFolder, metrics: list[str], link: bool = True) -> Table:
    """Variant (a link to its folder; left out with ``link=False``, for a terminal, where the
    values name it), its values, trials, pass k/n [Wilson 95 %], errors, key metric medians."""
    names = [a.get("name") or a.get("key") for a in sweep.axes]
    keys = [a.get("key") for a in sweep.axes]
    rows = []
    for entry, c in sweep.variants:
        k, n, err = _counts(c)
        label = entry.get("name") or c.path.name
        values = entry.get("values") or {}
        med = [float(np.median(v)) if len(v := finite(c.column(m))) else None for m in metrics]
        rows.append([f"[{label}]({(sweep.rel / c.path.name).as_posix()}/)", *[_value_cell(values.get(key))
                                                                            for key in keys], n, rate_text(k, n),
                     err, *med])
    first = len(names) + 4
    digits: list[int | None] = [None] * first
    for j in range(len(metrics)):
        top = max((abs(r[first + j]) for r in rows if r[first + j] is not None), default=0.0)
        digits.append(1 if top >= 100 else 2 if top >= 1 else 4)
    align = ["l"] + ["l" if any(isinstance(r[1 + i], str) for r in rows) else "r" for i in range(len(names))]
    table = Table(["variant", *names, "trials", "pass [95 % CI]", "error", *[f"median {m}" for m in metrics]], rows,
                  f"Sweep {sweep.name}: pass rate [Wilson 95 % interval, %] and medians, per variant:",
                  align=align + ["r"] * (3 + len(metrics)), digits=digits)
    if not link:  # a terminal's 80 columns: no variant column, k/n [interval], no error column if none
        keep = [i for i in range(1, len(table.columns)) if i != first - 1 or any(r[i] for r in rows)]
        short = []
        for (entry, c), r in zip(sweep.variants, rows):
            k, n, _ = _counts(c)
            lo, hi = wilson(k, n) or (float("nan"), float("nan"))
            r = [*r[:first - 2], f"{k}/{n} [{100 * lo:.0f}, {100 * hi:.0f}]" if n else "—", *r[first - 1:]]
            short.append([r[i] for i in keep])
        columns = [*names, "trials", "pass [95 % CI, %]", "error", *[m.replace("_", " ") for m in metrics]]  # wrap
        table = Table([columns[i - 1] for i in keep], short, f"Sweep {sweep.name}: pass k/n [Wilson 95 % interval, "
                      "%] and the medians of the metrics, per variant:", align=[table.align[i] for i in keep],
                      digits=[digits[i] for i in keep])
    return table


def _labels(sweep: SweepFolder) -> list[str]:
    return [e.get("name") or c.path.name for e, c in sweep.variants]


def pass_rate_plot(sweep: SweepFolder, path: Path) -> Path:
    from waiter_cli.report.figures import pyplot, save_figure

    plt = pyplot()
    labels = _labels(sweep)
    counts = [_counts(c) for _, c in sweep.variants]
    rate = np.array([k / n if n else np.nan for k, n, _ in counts])
    ci = [wilson(k, n) or (np.nan, np.nan) for k, n, _ in counts]
    lo = np.nan_to_num(rate - np.array([c[0] for c in ci]))
    hi = np.nan_to_num(np.array([c[1] for c in ci]) - rate)
    x = np.arange(len(labels))
    fig, ax = plt.subplots(figsize=(max(6.0, 0.7 * len(labels) + 2.5), 4.2))
    ax.bar(x, np.nan_to_num(rate), yerr=[lo, hi], capsize=4, color="#4c78a8", ecolor="black")
    for xi, (k, n, _) in zip(x, counts):
        ax.text(xi, 1.02, f"{k}/{n}", ha="center", va="bottom", fontsize=8)
    ax.set_xticks(x, labels, rotation=30, ha="right", fontsize=8)
    ax.set_ylim(0, 1.12)
    ax.set_ylabel("pass rate")
    ax.set_title(f"{sweep.name}: pass rate per variant\n(error bars: Wilson 95 % interval)", fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    return save_figure(fig, path)


def metrics_plot(sweep: SweepFolder, metrics: list[str], path: Path) -> Path:
    from waiter_cli.report.figures import pyplot, save_figure

    plt = pyplot()
    labels = _labels(sweep)
    fig, axes = plt.subplots(len(metrics), 1, figsize=(max(6.0, 0.7 * len(labels) + 2.5), 2.6 * len(metrics) + 0.8),
                             squeeze=False, sharex=True)
    for ax, m in zip(axes[:, 0], metrics):
        data = [finite(c.column(m)) for _, c in sweep.variants]
        pos = [i for i, d in enumerate(data) if len(d)]
        if pos:
            ax.boxplot([data[i] for i in pos], positions=pos, widths=0.6, showfliers=False)
            rng = np.random.default_rng(0)  # every trial as a dot, spread sideways (same picture every time)
            for i in pos:
                ax.scatter(i + rng.uniform(-0.15, 0.15, len(data[i])), data[i], s=9, color="#4c78a8", alpha=0.6,
                           zorder=3)
        ax.set_ylabel(m, fontsize=8)
        ax.grid(axis="y", alpha=0.3)
    axes[-1, 0].set_xticks(range(len(labels)), labels, rotation=30, ha="right", fontsize=8)
    axes[-1, 0].set_xlim(-0.6, len(labels) - 0.4)
    axes[0, 0].set_title(f"{sweep.name}: key metrics per variant\n(box: quartiles and median, whiskers: 1.5 IQR, "
                         "dots: trials)", fontsize=9)
    return save_figure(fig, path)


def sweep_blocks(sweep: SweepFolder) -> list[Block]:
    """The comparison (paragraph, table, the two figures, written now into the sweep's
    ``plots/``); images relative to the report's root."""
    metrics = key_metrics(sweep)
    plots = sweep.path / "plots"
    plots.mkdir(exist_ok=True)
    rel = (sweep.rel / "plots").as_posix()
    axes = "; ".join(f"`{a.get('key')}` {', '.join(map(str, a.get('values') or []))}" for a in sweep.axes)
    together = [g for g in sweep.doc.get("zip") or [] if isinstance(g, list)]
    zipped = "".join(f"; {' and '.join(f'`{k}`' for k in g)} vary together" for g in together)
    kind = sweep.doc.get("kind") or (sweep.variants[0][1].kind if sweep.variants else "?")
    doc: list[Block] = [Paragraph(f"kind `{kind}`, {len(sweep.variants)} variants, axes: {axes}{zipped}; "
                                  f"one folder per variant under `{sweep.rel.as_posix()}/`.")]
    if not sweep.variants:
        return doc
    doc.append(comparison_table(sweep, metrics))
    doc.append(Image(f"{rel}/{pass_rate_plot(sweep, plots / PASS_PNG).name}", f"{sweep.name} pass rate",
                     f"The pass rate of each variant of sweep {sweep.name}, with its Wilson 95 % interval."))
    if metrics:
        doc.append(Image(f"{rel}/{metrics_plot(sweep, metrics, plots / METRICS_PNG).name}", f"{sweep.name} metrics",
                         f"The key metrics of each variant of sweep {sweep.name} as box plots (median, quartiles, "
                         f"whiskers at 1.5 IQR)."))
    from waiter_cli.report.error_budget import PNG, budget_plot

    if (budget := budget_plot(sweep, plots / PNG)) is not None:  # issue 26: one line per error source
        doc.append(Image(f"{rel}/{budget.name}", f"{sweep.name} error budget", f"Sweep {sweep.name}: the pass rate "
                         "(Wilson 95 % band) and the mean error against each error source's scale, one line per source."))
    return doc


def write_comparison(folder: Path) -> list[Block]:
    """The comparison of the sweep in ``folder`` as ``folder/comparison.md`` (and its plots);
    returns the table for a terminal (no links)."""
    from waiter_cli.report.render import to_markdown
    from waiter_cli.report.table import Heading

    folder = Path(folder)
    sweeps, _ = find_sweeps(folder.parent, find_campaigns(folder))
    sweeps = [s for s in sweeps if s.path == folder]
    if not sweeps:
        return []
    s = sweeps[0]
    s.rel = Path(".")
    blocks = sweep_blocks(s)
    (folder / "comparison.md").write_text(to_markdown([Heading(f"Sweep {s.name}", 1), *blocks]))
    return [comparison_table(s, key_metrics(s), link=False)] if s.variants else []
