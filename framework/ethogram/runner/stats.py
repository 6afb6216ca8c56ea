"""Confidence intervals and a significance test for scores over seeds.

A comparison of learners has a handful of seeds per learner, one score per seed; whether two
learners differ is a question about those few numbers. Two small, dependency-free tools answer
it: Student's t interval of the mean (the scores of independent seeds, roughly normal), and an
exact two-sided permutation test of the difference of means — every relabelling of the pooled
scores when there are few (C(12, 6) = 924 for 6 seeds against 6), a fixed-seed sample of them
otherwise — which assumes nothing about the distribution, only that seeds are exchangeable.
Testing every pair of many learners, some pair differs at 5 % by chance alone; Holm's
step-down correction of the pairs' p-values keeps that chance, for all claimed pairs together,
at 5 %.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np

__all__ = ["t_quantile", "t_interval", "permutation_p", "holm"]

#: two-sided 95 % quantiles of Student's t, df = 1..30
_T975 = (12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
         2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
         2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042)
#: relabellings beyond which the permutation test samples instead of enumerating
EXACT_LIMIT = 20_000
SAMPLES = 100_000
#: relabellings drawn at a time (a chunk x values array of uniforms)
_CHUNK = 10_000


def t_quantile(df: int) -> float:
    """The 97.5 % quantile of Student's t with ``df`` degrees of freedom (normal past 30)."""
    if df < 1:
        return math.nan
    return _T975[df - 1] if df <= len(_T975) else 1.96


def t_interval(values: Sequence[float]) -> tuple[float, float, float]:
    """``(mean, low, high)``: the mean and its 95 % t interval (``nan`` bounds below 2 values)."""
    x = [float(v) for v in values if not math.isnan(float(v))]
    if not x:
        return math.nan, math.nan, math.nan
    mean = sum(x) / len(x)
    if len(x) < 2:
        return mean, math.nan, math.nan
    sd = math.sqrt(sum((v - mean) ** 2 for v in x) / (len(x) - 1))
    half = t_quantile(len(x) - 1) * sd / math.sqrt(len(x))
    return mean, mean - half, mean + half


def permutation_p(a: Sequence[float], b: Sequence[float]) -> float:
    """Two-sided p-value of the difference of means of ``a`` and ``b`` (permutation test).

    The share of relabellings of the pooled values whose absolute difference of means is at
    least the observed one (the observed labelling counts). Exact up to
    :data:`EXACT_LIMIT` relabellings, else :data:`SAMPLES` drawn with a fixed seed. The
    value does not depend on the order of the arguments or of the values in them (the
    sampled relabellings are drawn for the pooled values in one canonical order), so that
    ``p vs none`` and the same pair in a table of every pair agree.
    """
    a = sorted(float(v) for v in a)
    b = sorted(float(v) for v in b)
    if not a or not b:
        return math.nan
    if (len(b), b) < (len(a), a):  # one canonical order of the two groups
        a, b = b, a
    pooled = np.array(a + b)
    n, total = len(a), pooled.sum()
    observed = abs(sum(a) / n - sum(b) / len(b))
    tol = 1e-12 * max(1.0, abs(observed))

    def diff(sum_a: np.ndarray | float) -> np.ndarray | float:
        return abs(sum_a / n - (total - sum_a) / len(b))

    if math.comb(len(pooled), n) <= EXACT_LIMIT:
        sums = np.array([pooled[list(c)].sum()
                         for c in itertools.combinations(range(len(pooled)), n)])
        return float(np.mean(diff(sums) >= observed - tol))
    rng = np.random.default_rng(0)
    hits = 0
    for start in range(0, SAMPLES, _CHUNK):  # each row: a random relabelling's first group
        rows = min(_CHUNK, SAMPLES - start)
        chosen = np.argsort(rng.random((rows, len(pooled))), axis=1)[:, :n]
        hits += int(np.sum(diff(pooled[chosen].sum(axis=1)) >= observed - tol))
    return float((hits + 1) / (SAMPLES + 1))

def holm(pvalues: Sequence[float]) -> list[float]:
    """Holm's step-down adjustment of ``pvalues`` (Holm 1979), in their order.

    The ``k``-th smallest of ``m`` p-values is multiplied by ``m - k + 1`` (capped at 1), and
    each adjusted value is at least the one before it in that order, so that rejecting every
    hypothesis whose adjusted p is below ``alpha`` keeps the family-wise error rate at
    ``alpha``. ``nan`` values stay ``nan`` and do not count towards ``m``.
    """
    values = [float(p) for p in pvalues]
    order = sorted((i for i, p in enumerate(values) if not math.isnan(p)),
                   key=lambda i: values[i])
    out = [math.nan] * len(values)
    running = 0.0
    for k, i in enumerate(order):
        running = max(running, min(1.0, (len(order) - k) * values[i]))
        out[i] = running
    return out
