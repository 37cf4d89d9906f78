"""The error budget figure (issue 26): pass rate and error against each calibration error
source's scale, one line per source, with Wilson 95 % bands.

A sweep is an error budget when one of its axes sets whole ``errors:`` blocks (``...errors`` or
``...error_budget``, values ``{name, only, scale}``, see ``campaigns/sweep_error_budget.yaml``):
the variant with ``scale: 0`` (all sources off) is every line's first point. The error panel
shows the mean of the kind's error (Table 7: ``pos_error_mm``; Table 6: the two handles'
``*_handle_err_mm``, the perception's error before the pre-grasp look corrects it).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from waiter_cli.report.stats import finite, wilson

ERROR_METRICS = (("pos_error_mm",), ("left_handle_err_mm", "right_handle_err_mm"), ("left_err_3d_mm", "right_err_3d_mm"))
PNG = "error_budget.png"


def budget_axis(sweep) -> str | None:
    """The sweep's axis of whole errors: blocks, if it has one."""
    for a in sweep.axes:
        key = str(a.get("key", ""))
        if key.endswith((".errors", ".error_budget")) and all(isinstance(v, dict) for v in a.get("values") or []):
            return key
    return None


def _error(c, metrics) -> list[float]:
    cols = [finite(c.column(m)) for m in metrics]
    return [v for col in cols for v in col]


def points(sweep, key: str) -> tuple[dict, str]:
    """source -> sorted [(scale, passes, trials, mean error)], and the error's label."""
    metrics = next((ms for ms in ERROR_METRICS
                    if any(len(finite(c.column(ms[0]))) for _, c in sweep.variants)), ERROR_METRICS[0])
    zero, lines = None, {}
    for e, c in sweep.variants:
        block = (e.get("values") or {}).get(key) or {}
        status = c.column("status")
        err = _error(c, metrics)
        pt = (float(block.get("scale", 1.0)), status.count("pass"), len(status),
              float(np.mean(err)) if err else float("nan"))
        if block.get("only") is None:
            if pt[0] == 0:
                zero = pt
            continue
        lines.setdefault(block["only"], []).append(pt)
    for src in lines:
        lines[src] = sorted(([zero] if zero else []) + lines[src])
    return lines, " / ".join(metrics)


def budget_plot(sweep, path: Path) -> Path | None:
    """The two-panel figure, or None when the sweep is no error budget."""
    key = budget_axis(sweep)
    if key is None or not sweep.variants:
        return None
    from waiter_cli.report.figures import pyplot, save_figure

    lines, label = points(sweep, key)
    plt = pyplot()
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10.0, 4.2))
    for i, (src, pts) in enumerate(sorted(lines.items())):
        s = np.array([p[0] for p in pts])
        rate = np.array([p[1] / p[2] if p[2] else np.nan for p in pts])
        ci = np.array([wilson(p[1], p[2]) or (np.nan, np.nan) for p in pts], dtype=float)
        color = f"C{i}"
        a1.plot(s, rate, "o-", color=color, label=src)
        a1.fill_between(s, ci[:, 0], ci[:, 1], color=color, alpha=0.12)
        a2.plot(s, [p[3] for p in pts], "o-", color=color, label=src)
    a1.set_ylim(-0.02, 1.05)
    a1.set_xlabel("scale (x realistic magnitude)")
    a1.set_ylabel("pass rate")
    a1.set_title(f"{sweep.name}: pass rate (bands: Wilson 95 %)", fontsize=9)
    a2.set_xlabel("scale (x realistic magnitude)")
    a2.set_ylabel(f"mean {label}", fontsize=8)
    a2.set_title(f"{sweep.name}: error", fontsize=9)
    a2.set_yscale("symlog", linthresh=10.0)  # mm-scale errors beside a lost run
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.set_xticks([0, 1, 2, 4])
    a1.legend(fontsize=7, loc="lower left")
    return save_figure(fig, path)
