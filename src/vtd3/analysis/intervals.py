"""Confidence intervals of TD3's improvement over a PD, paired by seed, by scipy's bootstrap.

The paper's claims are percent improvements of the means, 100 (PD - TD3) / PD (claims.py), so
the interval is of that same statistic: scipy.stats.bootstrap with `paired=True` resamples the
seeds, each seed carrying its PD and its TD3 value together (the seed fixes the drone's start and
TD3's training, so the two runs of one seed share their luck), and recomputes the relative
reduction of the resampled means. Two alternatives were set aside: bootstrapping the per-seed
differences PD - TD3 and dividing by PD's mean treats that mean as known, so the interval is too
narrow where PD's own spread matters; the mean of the per-seed percentages is another statistic
than the one the tables and the paper state (a mean of ratios, not a ratio of means).

An aggregate over several (metric, trajectory) pairs (the paper's "average improvement" over the
four trajectories, its "up to" maxima, the margin of the largest improvement over the next) is
bootstrapped the same way, with one resample of the seeds shared by all its pairs: a seed's
policy flies every trajectory, so its runs are not independent across pairs.

No interval is defined with one seed, or where PD's metric is 0 on a seed (a resample of such
seeds has no relative improvement), or undefined (PD's front beyond its ends, matched.py); those
give NaN, and the claims check says "undecided".
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy import stats

from vtd3.analysis.metrics import METRICS
from vtd3.config import ReportParams

BASELINES, CANDIDATE = ("pd", "pd_tuned"), "td3"
# How tables, claims and figures name each controller.
LABELS = {"pd": "PD", "pd_tuned": "PD (tuned)", "pi": "PI", "pi_tuned": "PI (tuned)", "td3": "TD3",
          "td3_paper": "TD3 (paper)", "front": "PD's front"}
METHODS = ("BCa", "percentile", "basic")

# Reduces per-pair improvements (pairs on axis 0, then any resample axes) to one statistic.
Reduce = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Bootstrap:
    """How every interval is drawn (config `report`): a fixed seed and resample count, so the
    same runs give byte-identical tables."""

    resamples: int
    confidence: float
    seed: int
    method: str = "BCa"


@dataclass(frozen=True)
class Interval:
    """A statistic, its confidence interval, and why the interval is undefined (NaN) if so."""

    estimate: float
    low: float
    high: float
    undefined: str = ""

    @property
    def defined(self) -> bool:
        return not self.undefined


@dataclass(frozen=True)
class Paired:
    """One (metric, trajectory): PD's and TD3's value on each seed, in the same seed order."""

    baseline: np.ndarray
    candidate: np.ndarray


# Our paired runs of each (metric, trajectory) against one baseline.
Pairs = Mapping[tuple[str, str], Paired]


def percent_improvement(baseline: np.ndarray, candidate: np.ndarray,
                        axis: int = -1) -> np.ndarray:
    """100 (mean PD - mean TD3) / mean PD along `axis`; NaN where PD's mean is 0."""
    b, c = np.mean(baseline, axis=axis), np.mean(candidate, axis=axis)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(b == 0, np.nan, 100.0 * (b - c) / b)


def paired_runs(metrics: pd.DataFrame, baseline: str, candidate: str = CANDIDATE) -> Pairs:
    """From metrics.csv, the paired values of `candidate` and `baseline` on every trajectory
    both ran, sorted by seed; a trajectory where they ran different seeds is refused."""
    out: dict[tuple[str, str], Paired] = {}
    for trajectory, runs in metrics.groupby("trajectory", sort=False):
        by = {c: runs[runs["controller"] == c].set_index("seed").sort_index()
              for c in (baseline, candidate)}
        if by[baseline].empty or by[candidate].empty:
            continue
        if tuple(by[baseline].index) != tuple(by[candidate].index):
            raise ValueError(f"trajectory {trajectory!r}: {baseline} ran seeds "
                             f"{tuple(by[baseline].index)}, {candidate} "
                             f"{tuple(by[candidate].index)}; the comparison pairs runs by seed")
        for metric in METRICS:
            out[(metric, str(trajectory))] = Paired(by[baseline][metric].to_numpy(float),
                                                   by[candidate][metric].to_numpy(float))
    return out


def single(x: np.ndarray) -> np.ndarray:
    return x[0]


def mean(x: np.ndarray) -> np.ndarray:
    return x.mean(axis=0)


def largest(x: np.ndarray) -> np.ndarray:
    return x.max(axis=0)


def smallest(x: np.ndarray) -> np.ndarray:
    return x.min(axis=0)


def interval(pairs: Sequence[Paired], reduce: Reduce, boot: Bootstrap,
             baseline: str = "PD") -> Interval:
    """The statistic reduce(per-pair improvements) and its bootstrap interval, the seeds
    resampled together across `pairs` (scipy's paired=True). `baseline` names the baseline in
    the reason an interval is undefined (the perception ablation's is a perception)."""
    n = {len(p.baseline) for p in pairs} | {len(p.candidate) for p in pairs}
    if len(n) != 1:
        raise ValueError(f"paired runs of different lengths {sorted(n)}")
    base = np.stack([p.baseline for p in pairs])
    cand = np.stack([p.candidate for p in pairs])
    if np.isnan(base).any() or np.isnan(cand).any():
        return Interval(math.nan, math.nan, math.nan, f"{baseline} undefined on a seed")
    estimate = float(reduce(percent_improvement(base, cand)))
    seeds = n.pop()
    if math.isnan(estimate):
        return Interval(estimate, math.nan, math.nan, f"{baseline}'s mean is 0")
    if seeds < 2:
        return Interval(estimate, math.nan, math.nan, "one seed")
    if (base == 0).any():
        return Interval(estimate, math.nan, math.nan, f"{baseline}'s metric is 0 on a seed")
    k = len(pairs)

    def statistic(*samples: np.ndarray, axis: int = -1) -> np.ndarray:
        return reduce(percent_improvement(np.stack(samples[:k]), np.stack(samples[k:]),
                                          axis=axis))

    # A degenerate distribution (every resample equal) is handled below; BCa warns on it and
    # divides 0 by 0 for its acceleration.
    with warnings.catch_warnings(), np.errstate(divide="ignore", invalid="ignore"):
        warnings.simplefilter("ignore", stats.DegenerateDataWarning)
        res = stats.bootstrap((*base, *cand), statistic, paired=True, vectorized=True,
                              n_resamples=boot.resamples, confidence_level=boot.confidence,
                              method=boot.method, rng=np.random.default_rng(boot.seed))
    spread = np.ptp(res.bootstrap_distribution)
    if spread <= 1e-9 * max(1.0, abs(estimate)):
        return Interval(estimate, estimate, estimate)
    low, high = float(res.confidence_interval.low), float(res.confidence_interval.high)
    if not (math.isfinite(low) and math.isfinite(high)):
        return Interval(estimate, math.nan, math.nan, f"no {boot.method} interval")
    return Interval(estimate, low, high)


def pair_interval(pair: Paired, boot: Bootstrap, baseline: str = "PD") -> Interval:
    """The interval of one (metric, trajectory)'s improvement."""
    return interval([pair], single, boot, baseline)


def from_report(params: ReportParams) -> Bootstrap:
    """The bootstrap the config's `report` section sets."""
    return Bootstrap(params.bootstrap_resamples, params.confidence, params.bootstrap_seed,
                     params.bootstrap_method)


def format_interval(iv: Interval, unit: str = " %") -> str:
    """'+25.0 % [+20.1, +30.2]'; the reason in place of the bounds where they are undefined."""
    if math.isnan(iv.estimate):
        return "-"
    if not iv.defined:
        return f"{iv.estimate:+.1f}{unit} (no interval: {iv.undefined})"
    return f"{iv.estimate:+.1f}{unit} [{iv.low:+.1f}, {iv.high:+.1f}]"
