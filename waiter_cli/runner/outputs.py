"""trials.csv, summary.json, table.md / table.tex / tables.json and plots/, (re)written from the rows at the end."""

from __future__ import annotations

import json
import math
from pathlib import Path

from waiter_cli.runner.worker import BASE_COLUMNS


def columns(rows: list[dict]) -> list[str]:
    cols = list(BASE_COLUMNS)
    for r in rows:
        for k in r:
            if k not in cols:
                cols.append(k)
    return cols


def write_csv(path: Path, rows: list[dict]) -> None:
    import pandas as pd

    df = pd.DataFrame(sorted(rows, key=lambda r: r["trial"]), columns=columns(rows))
    tmp = path.with_suffix(".csv.tmp")
    df.to_csv(tmp, index=False, lineterminator="\n")
    tmp.replace(path)


def _stats(values: list) -> dict:
    """mean, median, min, max, p95 (numpy's linear interpolation), std (sample, n - 1; None for
    one value) and n of the finite numbers among ``values`` ({} if none)."""
    import numpy as np

    vals = np.array([v for v in values if isinstance(v, (int, float)) and not isinstance(v, bool)
                     and math.isfinite(v)], dtype=float)
    if not len(vals):
        return {}
    n = len(vals)
    return {"mean": float(vals.mean()), "min": float(vals.min()), "max": float(vals.max()),
            "median": float(np.median(vals)), "p95": float(np.percentile(vals, 95)),
            "std": float(vals.std(ddof=1)) if n > 1 else None, "n": n}


GROUP_MAX_VALUES = 20  # a text column with more distinct values is not grouped (e.g. free text)


def _counts(rows: list[dict]) -> dict:
    counts = {s: sum(r["status"] == s for r in rows) for s in ("pass", "fail", "error")}
    return {"finished": len(rows), **counts, "pass_rate": counts["pass"] / len(rows) if rows else None}


def _metrics(rows: list[dict], cols: list[str]) -> dict:
    metrics = {}
    for col in cols:
        if col in ("trial", "seed"):
            continue
        st = _stats([r.get(col) for r in rows])
        if st:
            metrics[col] = st
    return metrics


def group_columns(rows: list[dict]) -> list[str]:
    """Text columns to group by (``configuration``, ``status``, ...): every value a string,
    at most GROUP_MAX_VALUES distinct ones; ``*reason`` columns (free text) excluded."""
    out = []
    for col in columns(rows):
        vals = [r[col] for r in rows if r.get(col) is not None]
        if (vals and not col.endswith("reason") and all(isinstance(v, str) for v in vals)
                and len(set(vals)) <= GROUP_MAX_VALUES):
            out.append(col)
    return out


def summarise(rows: list[dict], total: int, kind_summary: dict) -> dict:
    """summary.json: counts, pass rate, failure reasons, statistics of every numeric column,
    and ``groups[column][value]`` (the same counts and statistics per value of each text
    column, e.g. per ``configuration``), which ``expect:`` lines such as
    ``configuration == 'Tray2': pass_rate >= 0.9`` are judged on."""
    cols = columns(rows)
    reasons: dict[str, int] = {}
    for r in rows:
        if r["status"] != "pass":
            key = f"{r['failure_stage']}: {r['failure_reason']}"
            reasons[key] = reasons.get(key, 0) + 1
    groups: dict[str, dict] = {}
    for col in group_columns(rows):
        by: dict[str, list[dict]] = {}
        for r in rows:
            if r.get(col) is not None:
                by.setdefault(r[col], []).append(r)
        groups[col] = {v: {**_counts(g), "metrics": _metrics(g, cols)} for v, g in by.items()}
    return {"trials": total, **_counts(rows), "failures": reasons, "metrics": _metrics(rows, cols),
            "groups": groups, **({"kind": kind_summary} if kind_summary else {})}


def write_tables(out_dir: Path, resolved_dict: dict, blocks: list) -> None:
    """The kind's document under a title heading as table.md, table.tex and tables.json."""
    from waiter_cli.report.render import to_latex, to_markdown
    from waiter_cli.report.table import Heading, to_dict

    c = resolved_dict["campaign"]
    doc = [Heading(f"{c['name']} ({c['kind']}, profile {c['profile']})", 1), *blocks]
    (out_dir / "table.md").write_text(to_markdown(doc))
    (out_dir / "table.tex").write_text(to_latex(doc))
    (out_dir / "tables.json").write_text(json.dumps(to_dict(doc), indent=2, allow_nan=False) + "\n")


def write_outputs(out_dir: Path, resolved_dict: dict, rows: list[dict], total: int,
                  requested: int | None = None) -> dict:
    """Write trials.csv, summary.json, the tables, the plots and the provenance of ``rows``.
    The outputs cover every finished trial; when those go beyond ``requested`` (this run's
    ``--trials``, below an earlier, larger run's), summary.json notes it as ``requested``."""
    from waiter_cli.campaigns.registry import get_kind

    kind = get_kind(resolved_dict["campaign"]["kind"])
    rows = sorted(rows, key=lambda r: r["trial"])
    write_csv(out_dir / "trials.csv", rows)
    summary = summarise(rows, total, kind.summary(rows) if rows else {})
    if requested is not None and summary.get("trials", requested) > requested:
        summary["requested"] = requested
    (out_dir / "summary.json").write_text(json.dumps(summary, indent=2, default=str) + "\n")
    write_tables(out_dir, resolved_dict, kind.tables(rows, resolved_dict))
    plots_dir = out_dir / "plots"
    plots_dir.mkdir(exist_ok=True)
    if rows:
        kind.plots(rows, plots_dir, resolved_dict, out_dir / "artifacts")
    from waiter_cli.runner.provenance import write_provenance; write_provenance(out_dir, resolved_dict, rows)
    return summary
