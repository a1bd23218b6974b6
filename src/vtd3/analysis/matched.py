"""Each TD3 against PD's whole front (front.py) at equal smoothness and at equal accuracy, and
a PI (pi, pi_tuned) where one flies, so that what integral action alone buys stands beside it.

For a TD3 controller, a trajectory and an axis (x: Xdif and JvX; y: Ydif and JvY), per seed i
with TD3's error E_i and jitter J_i:

    accuracy at equal smoothness    100 (mean F_E(J_i) - mean E_i) / mean F_E(J_i)
    smoothness at equal accuracy    100 (mean F_J(E_i) - mean J_i) / mean F_J(E_i)

where F_E is the front's error at a jitter and F_J its jitter at an error, both interpolated
along the front and held at its end beyond its stiffest (F_E) or softest (F_J) point, where
every member qualifies (front.py); they are undefined only where TD3 is smoother, or closer,
than every member. Positive: TD3 tracks closer than every PD of the
family that jitters as little (or jitters less than every PD that tracks as close), beyond the
front; zero: on it; negative: behind it.

The front's own seed. The family is flown at one seed s (the study's first), TD3 at every seed;
a seed moves a PD's metrics as well (the drone's start, the detector's luck). Where the hand PD
ran every seed, its change from seed s to seed i, (dE_i, dJ_i), is taken as the front's at seed
i: F_E,i(J) = F_E(J - dJ_i) + dE_i, and likewise F_J. The front is moved whole by seed; its
shape is the one seed's. Each seed then pairs TD3's value with the front's, and the interval is
the paired bootstrap over the seeds of `vtd3.analysis.intervals` (the statistic the tables'
improvements use), so the front's seed spread enters through the hand PD's.

The jerk (JrmsX, JrmsY) is matched as the jitter is, at equal accuracy: the jerk of the front's
PD at TD3's error. `front_pairs` gives these per-seed front values as a baseline of the claims
check (claims.py), so each claim is also decided against the front at equal smoothness.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from vtd3.analysis.front import AXES, Front, fronts
from vtd3.analysis.intervals import LABELS, Bootstrap, Interval, Paired, Pairs, pair_interval
from vtd3.config import TD3_CONTROLLERS
from vtd3.jobs import atomic_path

HAND_PD = "pd"
FRONT = "front"  # the baseline name of the front's values in claims.csv
MATCHED_COLUMNS = ("controller", "trajectory", "axis", "error_metric", "jitter_metric",
                   "n_seeds", "error_mean", "jitter_mean", "front_error_at_jitter",
                   "accuracy_pct", "accuracy_low", "accuracy_high", "accuracy_note",
                   "front_jitter_at_error", "smoothness_pct", "smoothness_low",
                   "smoothness_high", "smoothness_note", "front_seed_shift")


MATCHED_CONTROLLERS = (*TD3_CONTROLLERS, "pi", "pi_tuned")


def td3_controllers(metrics: pd.DataFrame) -> list[str]:
    """The TD3 controllers of metrics.csv (td3, td3_paper), in their order there."""
    return [c for c in dict.fromkeys(metrics["controller"]) if c in TD3_CONTROLLERS]


def matched_controllers(metrics: pd.DataFrame) -> list[str]:
    """The controllers of metrics.csv that matched.csv sets against the front, in their order
    there: the TD3s and the PIs, not the PDs, which are the front's own family."""
    return [c for c in dict.fromkeys(metrics["controller"]) if c in MATCHED_CONTROLLERS]


def seed_shift(runs: pd.DataFrame, seeds: Sequence[int], front_seed: int,
               metrics: Sequence[str]) -> dict[str, np.ndarray] | None:
    """The hand PD's value of each of `metrics` on each of `seeds` less its value at
    `front_seed`, from its runs of one trajectory; None where it did not run all of them."""
    pd_runs = runs[runs["controller"] == HAND_PD].set_index("seed")
    if not set(seeds) | {front_seed} <= set(pd_runs.index):
        return None
    base, at = pd_runs.loc[front_seed], pd_runs.loc[list(seeds)]
    return {m: (at[m] - base[m]).to_numpy(float) for m in metrics}


@dataclass(frozen=True)
class Matched:
    """One TD3 controller on one (trajectory, axis): per seed, its own error, jitter and jerk
    and the front's at its jitter (error) or at its error (jitter, jerk), the front moved by
    seed; `shifted` says whether the hand PD's seeds moved it, `outside` why a value is NaN."""

    seeds: list[int]
    ours: dict[str, np.ndarray]
    front: dict[str, np.ndarray]
    shifted: bool
    outside: dict[str, str]


def _outside(values: np.ndarray, seeds: Sequence[int], what: str, least: float) -> str:
    """Why a matched value is undefined: the seeds below the front's least jitter or error,
    where no member of the family is as smooth or as close."""
    off = [f"seed {s} ({v:.3g})" for s, v in zip(seeds, values, strict=True) if not v >= least]
    return f"below the front's least {what} {least:.3g}: " + ", ".join(off) if off else ""


def matched_runs(front: Front, axis: str, runs: pd.DataFrame, controller: str,
                 front_seed: int) -> Matched | None:
    """`controller`'s runs of one trajectory (rows of metrics.csv) against the front of one of
    its axes; None where it did not run there."""
    error, jitter, jerk = AXES[axis]
    ours = runs[runs["controller"] == controller].sort_values("seed")
    if ours.empty:
        return None
    seeds = ours["seed"].astype(int).to_list()
    shift = seed_shift(runs, seeds, front_seed, AXES[axis])
    d = shift or {m: np.zeros(len(seeds)) for m in AXES[axis]}
    values = {m: ours[m].to_numpy(float) for m in AXES[axis]}
    at_jitter = values[jitter] - d[jitter]  # TD3's jitter on the front's seed
    at_error = values[error] - d[error]
    return Matched(
        seeds=seeds, ours=values,
        front={error: front.error_at(at_jitter) + d[error],
               jitter: front.jitter_at(at_error) + d[jitter],
               jerk: front.jerk_at(at_error) + d[jerk]},
        shifted=shift is not None,
        outside={error: _outside(at_jitter, seeds, "jitter", front.jitter[0]),
                 jitter: _outside(at_error, seeds, "error", front.error[-1])},
    )


def _by_trajectory(front_table: pd.DataFrame, metrics: pd.DataFrame, controller: str
                   ) -> list[tuple[str, str, Matched]]:
    """(trajectory, axis, Matched) of `controller` on every front, x before y, trajectories in
    metrics.csv's order."""
    front_seed = int(front_table["seed"].iloc[0])
    order = {t: i for i, t in enumerate(dict.fromkeys(metrics["trajectory"]))}
    out = []
    for (trajectory, axis), front in sorted(fronts(front_table).items(),
                                           key=lambda i: (i[0][1], order.get(i[0][0], 0))):
        matched = matched_runs(front, axis, metrics[metrics["trajectory"] == trajectory],
                               controller, front_seed)
        if matched is not None:
            out.append((trajectory, axis, matched))
    return out


def front_pairs(front_table: pd.DataFrame, metrics: pd.DataFrame, controller: str) -> Pairs:
    """`controller` paired by seed with the front's value at its own jitter or error, per
    (metric, trajectory) of the front's axes: the front as a baseline of the claims check."""
    pairs: dict[tuple[str, str], Paired] = {}
    for trajectory, _, matched in _by_trajectory(front_table, metrics, controller):
        for metric, front in matched.front.items():
            pairs[(metric, trajectory)] = Paired(front, matched.ours[metric])
    return pairs


def _improvement(matched: Matched, metric: str, boot: Bootstrap) -> tuple[float, Interval]:
    """The front's mean value of `metric` and TD3's improvement over it, with its interval;
    where a seed is smoother or closer than every member, NaN and the seeds named."""
    front = matched.front[metric]
    note = matched.outside.get(metric, "")
    if note or np.isnan(front).any():
        why = note or "smoother or closer than every member"
        return math.nan, Interval(math.nan, math.nan, math.nan, why)
    return float(front.mean()), pair_interval(Paired(front, matched.ours[metric]), boot,
                                              "the front")


def matched_table(front_table: pd.DataFrame, metrics: pd.DataFrame,
                  boot: Bootstrap) -> pd.DataFrame:
    """matched.csv: one row per TD3 or PI controller, trajectory of the front and axis; see
    the module docstring for the statistics."""
    rows = []
    for controller in matched_controllers(metrics):
        for trajectory, axis, matched in _by_trajectory(front_table, metrics, controller):
            error, jitter, _ = AXES[axis]
            f_error, accuracy = _improvement(matched, error, boot)
            f_jitter, smooth = _improvement(matched, jitter, boot)
            rows.append({
                "controller": controller, "trajectory": trajectory, "axis": axis,
                "error_metric": error, "jitter_metric": jitter, "n_seeds": len(matched.seeds),
                "error_mean": matched.ours[error].mean(),
                "jitter_mean": matched.ours[jitter].mean(),
                "front_error_at_jitter": f_error, "accuracy_pct": accuracy.estimate,
                "accuracy_low": accuracy.low, "accuracy_high": accuracy.high,
                "accuracy_note": accuracy.undefined,
                "front_jitter_at_error": f_jitter, "smoothness_pct": smooth.estimate,
                "smoothness_low": smooth.low, "smoothness_high": smooth.high,
                "smoothness_note": smooth.undefined,
                "front_seed_shift": "hand PD" if matched.shifted else "none",
            })
    return pd.DataFrame(rows, columns=list(MATCHED_COLUMNS))


def _cell(row: pd.Series, what: str) -> str:
    estimate, low, high = row[f"{what}_pct"], row[f"{what}_low"], row[f"{what}_high"]
    if math.isnan(estimate):
        return f"undefined ({row[f'{what}_note']})"
    if math.isnan(low):
        return f"{estimate:+.1f} % (no interval: {row[f'{what}_note']})"
    return f"{estimate:+.1f} % [{low:+.1f}, {high:+.1f}]"


def _value(x: float) -> str:
    return "-" if math.isnan(x) else f"{x:.3g}"


def matched_markdown(matched: pd.DataFrame, boot: Bootstrap) -> str:
    """matched.md: a table per axis, one row per TD3 or PI controller and trajectory."""
    lines = ["# TD3 against PD's front at equal smoothness and at equal accuracy", "",
             "Positive: TD3 beyond the front (closer at the same jitter, or smoother at the "
             "same error); negative: behind it. Means over the seeds; in brackets the "
             f"{100 * boot.confidence:g} % paired bootstrap interval ({boot.method}, "
             f"{boot.resamples} resamples) over the seeds, the front moved by seed as the "
             "hand PD moves (src/vtd3/analysis/matched.py).", ""]
    for axis, (error, jitter, _) in AXES.items():
        rows = matched[matched["axis"] == axis]
        if rows.empty:
            continue
        lines += [f"**{axis} axis: {error} against {jitter}**", "",
                  f"| controller | trajectory | {error} | front's {error} at its {jitter} "
                  f"| accuracy at equal smoothness | {jitter} | front's {jitter} at its "
                  f"{error} | smoothness at equal accuracy |",
                  "|---|---|---|---|---|---|---|---|"]
        for _, row in rows.iterrows():
            lines.append(
                f"| {LABELS.get(row['controller'], row['controller'])} "
                f"| {row['trajectory'].replace('_', ' ')} | {_value(row['error_mean'])} "
                f"| {_value(row['front_error_at_jitter'])} | {_cell(row, 'accuracy')} "
                f"| {_value(row['jitter_mean'])} | {_value(row['front_jitter_at_error'])} "
                f"| {_cell(row, 'smoothness')} |")
        lines.append("")
    return "\n".join(lines)


def write_matched(front_table: pd.DataFrame, metrics: pd.DataFrame, boot: Bootstrap,
                  csv: str | Path, md: str | Path) -> pd.DataFrame:
    """matched.csv and matched.md, each written whole or not at all."""
    matched = matched_table(front_table, metrics, boot)
    with atomic_path(csv) as tmp:
        matched.to_csv(tmp, index=False)
    with atomic_path(md) as tmp:
        Path(tmp).write_text(matched_markdown(matched, boot))
    return matched
