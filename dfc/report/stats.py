"""The statistics of the report: mean +- sd, learning times, Kruskal-Wallis and Mann-Whitney U (scipy.stats).

Every function takes plain numbers and returns plain numbers (or None where a statistic is undefined, with the
reason), so each can be checked against scipy on hand-made data.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

LEARNED_BELOW = 0.01
"""The paper's criterion: a goal is learned once its learning progress stays below 0.01."""


@dataclass(frozen=True)
class MeanSd:
    mean: Optional[float]
    sd: Optional[float]
    n: int

    def text(self, digits: int = 2) -> str:
        """``m ± sd`` (sd with N - 1; ``m`` alone for one value, ``–`` for none)."""
        if self.mean is None:
            return "–"
        return f"{self.mean:.{digits}f}" if self.sd is None else f"{self.mean:.{digits}f} ± {self.sd:.{digits}f}"


def mean_sd(values: Sequence[Optional[float]]) -> MeanSd:
    """Mean and sample standard deviation (ddof = 1) of the values that are not None/NaN."""
    x = np.array([v for v in values if v is not None and math.isfinite(v)], dtype=float)
    if not len(x):
        return MeanSd(None, None, 0)
    return MeanSd(float(x.mean()), float(x.std(ddof=1)) if len(x) > 1 else None, len(x))


@dataclass(frozen=True)
class LearningTime:
    """When a goal's LP last exceeded 0.01 within [0, end]: ``time_s``; ``censored`` when it is still above at
    the end (the learning time is then at least ``time_s`` = the last sample); ``time_s`` None if never above."""

    time_s: Optional[float]
    censored: bool


def learning_time(time_s: np.ndarray, lp: np.ndarray, end_s: float, threshold: float = LEARNED_BELOW) -> LearningTime:
    """The paper's learning time, "the time spent until the activation of the learning progress falls below 0.01":
    max { t <= end : LP(t) > 0.01 }."""
    inside = np.asarray(time_s) <= end_s + 1e-9
    t, x = np.asarray(time_s)[inside], np.asarray(lp)[inside]
    above = np.flatnonzero(x > threshold)
    if not len(above):
        return LearningTime(None, False)
    return LearningTime(float(t[above[-1]]), bool(above[-1] == len(x) - 1))


@dataclass(frozen=True)
class Test:
    """A test's statistic and two-sided p-value, with the sample sizes; ``note`` says why it is undefined."""

    statistic: Optional[float]
    p: Optional[float]
    sizes: tuple[int, ...]
    note: str = ""


def kruskal(samples: Sequence[Sequence[float]]) -> Test:
    """Kruskal-Wallis H over the groups (``scipy.stats.kruskal``, tie-corrected; df = groups - 1)."""
    from scipy import stats

    groups = [np.asarray(s, dtype=float) for s in samples]
    sizes = tuple(len(g) for g in groups)
    if sum(n > 0 for n in sizes) < 2 or any(n == 0 for n in sizes):
        return Test(None, None, sizes, "a group has no value")
    if len(np.unique(np.concatenate(groups))) < 2:
        return Test(None, None, sizes, "all values are equal")
    result = stats.kruskal(*groups)
    return Test(float(result.statistic), float(result.pvalue), sizes)


def mann_whitney(a: Sequence[float], b: Sequence[float]) -> Test:
    """Mann-Whitney U of ``a`` against ``b``, two-sided (``scipy.stats.mannwhitneyu``, its default method: exact
    for small samples without ties, else the normal approximation with tie and continuity corrections)."""
    from scipy import stats

    x, y = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if not len(x) or not len(y):
        return Test(None, None, (len(x), len(y)), "a group has no value")
    if len(np.unique(np.concatenate([x, y]))) < 2:
        return Test(None, None, (len(x), len(y)), "all values are equal")
    result = stats.mannwhitneyu(x, y, alternative="two-sided")
    return Test(float(result.statistic), float(result.pvalue), (len(x), len(y)))


def mwu_min_p_exact(n1: int, n2: int) -> float:
    """The smallest two-sided p an exact Mann-Whitney U test of n1 vs n2 values can give: 2 / C(n1 + n2, n1)."""
    return min(1.0, 2.0 / math.comb(n1 + n2, n1))


def mwu_min_p_normal(n1: int, n2: int) -> float:
    """The smallest two-sided p of the normal approximation without ties (complete separation, U = 0), with the
    continuity correction: 2 * Phi(-(n1 n2 / 2 - 1/2) / sqrt(n1 n2 (n1 + n2 + 1) / 12))."""
    from scipy import stats

    sd = math.sqrt(n1 * n2 * (n1 + n2 + 1) / 12.0)
    return float(2.0 * stats.norm.sf((n1 * n2 / 2.0 - 0.5) / sd))


def ratio(slow: Optional[float], fast: Optional[float]) -> Optional[float]:
    """R_avg = S_avg / F_avg (None when undefined)."""
    if slow is None or fast is None or fast == 0:
        return None
    return slow / fast


def fmt_p(p: Optional[float]) -> str:
    """A p-value as the paper writes them: 3 significant digits, scientific below 0.001."""
    if p is None:
        return "–"
    return f"{p:.3g}" if p >= 1e-3 else f"{p:.2e}"


def mwu_exact_p_values(n1: int, n2: int) -> np.ndarray:
    """p[u] = the exact two-sided p of U = u (u <= n1 n2 / 2) for n1 vs n2 values without ties:
    2 * #{arrangements with U <= u} / C(n1 + n2, n1) (the counts by the recursion N(m, n, u) = N(m - 1, n, u - n)
    + N(m, n - 1, u))."""
    table = [[np.ones(1)] * (n2 + 1)] + [[np.ones(1)] + [None] * n2 for _ in range(n1)]
    for m in range(1, n1 + 1):
        for n in range(1, n2 + 1):
            counts = np.zeros(m * n + 1)
            counts[n : n + len(table[m - 1][n])] += table[m - 1][n]
            counts[: len(table[m][n - 1])] += table[m][n - 1]
            table[m][n] = counts
    cdf = np.cumsum(table[n1][n2]) / math.comb(n1 + n2, n1)
    return np.minimum(1.0, 2.0 * cdf[: n1 * n2 // 2 + 1])


def printed_match(p: float, candidates: np.ndarray) -> bool:
    """Whether one of ``candidates`` rounds to ``p`` as printed (to its significant digits, at most 4)."""
    digits = len(f"{p:.4g}".split("e")[0].replace(".", "").lstrip("0").rstrip("0")) or 1
    return bool(np.any(np.abs(candidates - p) <= 0.5 * 10 ** (math.floor(math.log10(p)) - digits + 1) * 1.0001))
