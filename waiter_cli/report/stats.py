"""The statistics of the report's overview: pass rates with Wilson intervals, means with
bootstrap intervals, and a verdict against the thesis at 95 % (Fisher's exact test on pass/fail
counts, Welch's t-test on per-trial errors). scipy is imported only when a test runs."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

ALPHA = 0.05
BOOT_RESAMPLES = 2000
BOOT_SEED = 2026
BETTER, SAME, WORSE = "better", "no difference", "worse"
NBSP = "\u00a0"


def wilson(k: int, n: int) -> tuple[float, float] | None:
    """The Wilson 95 % interval of a pass rate k/n (None when n is 0)."""
    if n <= 0:
        return None
    from scipy.stats import binomtest

    ci = binomtest(int(k), int(n)).proportion_ci(confidence_level=1 - ALPHA, method="wilson")
    return float(ci.low), float(ci.high)


def bootstrap_mean(values, resamples: int = BOOT_RESAMPLES, seed: int = BOOT_SEED) -> tuple[float, float] | None:
    """A percentile bootstrap 95 % interval of the mean (seeded; None without values)."""
    a = finite(values)
    if not len(a):
        return None
    rng = np.random.default_rng(seed)
    means = a[rng.integers(0, len(a), size=(resamples, len(a)))].mean(axis=1)
    lo, hi = np.percentile(means, [100 * ALPHA / 2, 100 * (1 - ALPHA / 2)])
    return float(lo), float(hi)


def finite(values) -> np.ndarray:
    out = []
    for v in values if values is not None else []:
        try:
            f = float(v)
        except (TypeError, ValueError):
            continue
        if math.isfinite(f):
            out.append(f)
    return np.array(out, dtype=float)


@dataclass
class Verdict:
    """``word`` is better / no difference / worse than the thesis (None: not comparable)."""

    word: str | None
    p: float | None = None
    test: str = ""

    def text(self) -> str:
        if self.word is None:
            return "—"
        p = "" if self.p is None else f"(p = {self.p:.2g})" if self.p >= 0.001 else "(p < 0.001)"
        word = f"**{self.word}**" if self.word != SAME else self.word
        return f"{word} {p}".strip().replace(" ", NBSP)  # one line


def fisher_verdict(k: int, n: int, k_thesis: int, n_thesis: int) -> Verdict:
    """Our pass rate against the thesis's, Fisher's exact test (two-sided) at 95 %."""
    if n <= 0 or n_thesis <= 0:
        return Verdict(None)
    from scipy.stats import fisher_exact

    p = float(fisher_exact([[k, n - k], [k_thesis, n_thesis - k_thesis]]).pvalue)
    if p >= ALPHA:
        return Verdict(SAME, p, "Fisher")
    return Verdict(BETTER if k / n > k_thesis / n_thesis else WORSE, p, "Fisher")


def welch_verdict(ours, thesis, lower_is_better: bool = True) -> Verdict:
    """Our per-trial values against the thesis's, Welch's t-test (two-sided) at 95 %."""
    a, b = finite(ours), finite(thesis)
    if len(a) < 2 or len(b) < 2:
        return Verdict(None)
    from scipy.stats import ttest_ind

    p = float(ttest_ind(a, b, equal_var=False).pvalue)
    if not math.isfinite(p):  # both constant: equal means or not
        p = 1.0 if a.mean() == b.mean() else 0.0
    if p >= ALPHA:
        return Verdict(SAME, p, "Welch")
    return Verdict(BETTER if (a.mean() < b.mean()) == lower_is_better else WORSE, p, "Welch")


def rate_text(k: int, n: int) -> str:
    """``k/n = r % [lo, hi]`` with the Wilson interval in percent; "—" when n is 0."""
    if n <= 0:
        return "—"
    lo, hi = wilson(k, n)
    return f"{k}/{n} = {100 * k / n:.0f} % [{100 * lo:.0f}, {100 * hi:.0f}]"


def mean_text(values, digits: int = 1, trials: int | None = None) -> str:
    """``mean ± sd [lo, hi]`` with the bootstrap interval of the mean, then ``, n=N`` unless
    every one of ``trials`` has a value; "—" without values."""
    a = finite(values)
    if not len(a):
        return "—"
    lo, hi = bootstrap_mean(a)
    sd = f" ± {a.std(ddof=1):.{digits}f}" if len(a) > 1 else ""
    n = "" if trials == len(a) else f", n={len(a)}"
    return f"{a.mean():.{digits}f}{sd} [{lo:.{digits}f}, {hi:.{digits}f}]{n}"
