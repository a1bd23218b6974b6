"""PI's front against PD's (front.py): what integral action alone buys over a PD, before TD3 is
credited with it.

For each (trajectory, axis) and each member of the PI family on PI's own front, with its error
E and jitter J (x: Xdif and JvX; y: Ydif and JvY):

    accuracy at equal smoothness    100 (F_E(J) - E) / F_E(J)
    smoothness at equal accuracy    100 (F_J(E) - J) / F_J(E)

where F_E is PD's front's error at a jitter and F_J its jitter at an error, read as matched.py
reads them for TD3 (`Front.error_at`, `Front.jitter_at`: interpolated, held beyond PD's stiffest
or softest member, NaN where PI is smoother, or closer, than every PD). Positive: the PI tracks
closer than every PD that jitters as little (or jitters less than every PD that tracks as close).

Both families are flown at one seed, the fronts' own, so each number is one rollout's against an
envelope of single rollouts: no interval.

Controller pi_tuned flies the family's best member against PD's front, picked per axis by
`pick_pi_gains`: every member of the family is read against PD's front at its own jitter on
every trajectory of PI's table, and the member of highest mean accuracy at equal smoothness is
picked among those defined on every trajectory. Accuracy at equal smoothness, as the claims
read TD3 against PD's front (matched.py). Every member, not only those on PI's own front: one
that another member beats on one trajectory may still be the best over all of them. Defined on
every trajectory: a mean over fewer would set members against each other on different tracks.
The axes are picked apart, as each flies its own state (front.py): x gives pi_tuned's kp and
ki on x, y on y.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

from vtd3.analysis.front import AXES, Front, fronts
from vtd3.jobs import atomic_path, write_json

PI_VS_PD_COLUMNS = ("trajectory", "axis", "error_metric", "jitter_metric", "seed", "point", "kp",
                    "ki", "error", "jitter", "pd_error_at_jitter", "accuracy_pct",
                    "accuracy_note", "pd_jitter_at_error", "smoothness_pct", "smoothness_note")


def _against(pd_front: Front | None, value: float, at: str) -> tuple[float, str]:
    """PD's front read at a PI member's jitter (`at` "jitter": its error) or at its error
    (`at` "error": its jitter), or NaN and why."""
    if pd_front is None:
        return math.nan, "no PD front on this trajectory"
    if at == "jitter":
        read, least, beyond = float(pd_front.error_at(value)), pd_front.jitter[0], "smoother"
    else:
        read, least, beyond = float(pd_front.jitter_at(value)), pd_front.error[-1], "closer"
    if math.isnan(read):
        return math.nan, f"{beyond} than every PD, whose least {at} is {least:.3g}"
    return read, ""


def _pct(front: float, ours: float) -> float:
    return 100.0 * (front - ours) / front


def _one_seed(pd_table: pd.DataFrame, pi_table: pd.DataFrame) -> int:
    """The seed both tables were flown at, refusing two tables of different seeds."""
    seeds = {int(s) for s in pd_table["seed"]} | {int(s) for s in pi_table["seed"]}
    if len(seeds) != 1:
        raise ValueError(f"PD's and PI's fronts were flown at seeds {sorted(seeds)}, not at "
                         "one: their points are not comparable")
    [seed] = seeds
    return seed


def pi_vs_pd_table(pd_table: pd.DataFrame, pi_table: pd.DataFrame) -> pd.DataFrame:
    """pi_vs_pd.csv: one row per (trajectory, axis) of PI's table and member on PI's front,
    x before y, trajectories in PI's table's order, members from the smoothest; see the module
    docstring for the numbers."""
    _one_seed(pd_table, pi_table)
    pd_fronts = fronts(pd_table)
    order = {t: i for i, t in enumerate(dict.fromkeys(pi_table["trajectory"]))}
    rows = []
    for (trajectory, axis), group in sorted(
            pi_table[pi_table["on_front"].astype(bool)].groupby(["trajectory", "axis"],
                                                                sort=False),
            key=lambda item: (item[0][1], order[item[0][0]])):
        pd_front = pd_fronts.get((str(trajectory), str(axis)))
        for _, member in group.sort_values("jitter").iterrows():
            error, jitter = float(member["error"]), float(member["jitter"])
            pd_error, accuracy_note = _against(pd_front, jitter, "jitter")
            pd_jitter, smoothness_note = _against(pd_front, error, "error")
            rows.append({
                "trajectory": trajectory, "axis": axis, "error_metric": AXES[axis][0],
                "jitter_metric": AXES[axis][1], "seed": int(member["seed"]),
                "point": int(member["point"]), "kp": member["kp"], "ki": member["ki"],
                "error": error, "jitter": jitter, "pd_error_at_jitter": pd_error,
                "accuracy_pct": _pct(pd_error, error), "accuracy_note": accuracy_note,
                "pd_jitter_at_error": pd_jitter, "smoothness_pct": _pct(pd_jitter, jitter),
                "smoothness_note": smoothness_note,
            })
    return pd.DataFrame(rows, columns=list(PI_VS_PD_COLUMNS))


def _value(x: float) -> str:
    return "-" if math.isnan(x) else f"{x:.3g}"


def _cell(pct: float, note: str) -> str:
    return f"undefined ({note})" if math.isnan(pct) else f"{pct:+.1f} %"


def pi_vs_pd_markdown(table: pd.DataFrame) -> str:
    """pi_vs_pd.md: a table per axis, one row per trajectory and member on PI's front."""
    seed = ", ".join(str(s) for s in dict.fromkeys(table["seed"])) or "-"
    lines = ["# PI's front against PD's at equal smoothness and at equal accuracy", "",
             "Positive: the PI tracks closer than PD's front at the same jitter, or jitters "
             "less at the same error; negative: behind it (src/vtd3/analysis/pi_vs_pd.py).",
             f"One seed (the fronts', seed {seed}), so no interval.", ""]
    for axis, (error, jitter, _) in AXES.items():
        rows = table[table["axis"] == axis]
        if rows.empty:
            continue
        lines += [f"**{axis} axis: {error} against {jitter}**", "",
                  f"| trajectory | kp | ki | {error} | PD's {error} at its {jitter} "
                  f"| accuracy at equal smoothness | {jitter} | PD's {jitter} at its {error} "
                  "| smoothness at equal accuracy |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for _, row in rows.iterrows():
            notes = row[["accuracy_note", "smoothness_note"]].fillna("")
            lines.append(
                f"| {str(row['trajectory']).replace('_', ' ')} | {row['kp']:g} | {row['ki']:g} "
                f"| {_value(row['error'])} | {_value(row['pd_error_at_jitter'])} "
                f"| {_cell(row['accuracy_pct'], notes['accuracy_note'])} "
                f"| {_value(row['jitter'])} | {_value(row['pd_jitter_at_error'])} "
                f"| {_cell(row['smoothness_pct'], notes['smoothness_note'])} |")
        lines.append("")
    return "\n".join(lines)


def write_pi_vs_pd(pd_table: pd.DataFrame, pi_table: pd.DataFrame, csv: str | Path,
                   md: str | Path) -> pd.DataFrame:
    """pi_vs_pd.csv and pi_vs_pd.md, each written whole or not at all."""
    table = pi_vs_pd_table(pd_table, pi_table)
    with atomic_path(csv) as tmp:
        table.to_csv(tmp, index=False)
    with atomic_path(md) as tmp:
        Path(tmp).write_text(pi_vs_pd_markdown(table))
    return table


# ----------------------------------------------------------------------------- pi_tuned's gains

PICK_RULE = ("per axis, the member of pi_front of highest mean accuracy at equal smoothness "
             "against PD's front over the trajectories, among those defined on every one")


@dataclass(frozen=True)
class AxisPick:
    """The member of PI's family picked on one axis: its point in pi_front.csv, its gains on
    that axis and its mean accuracy at equal smoothness (%) over the trajectories."""

    point: int
    kp: float
    ki: float
    accuracy_pct: float


@dataclass(frozen=True)
class PIPick:
    """pi_tuned's gains, one member picked on each axis (`axes`, x then y), at the fronts'
    seed."""

    axes: dict[str, AxisPick]
    seed: int

    @property
    def kp(self) -> tuple[float, float]:
        return self.axes["x"].kp, self.axes["y"].kp

    @property
    def ki(self) -> tuple[float, float]:
        return self.axes["x"].ki, self.axes["y"].ki

    def as_dict(self) -> dict[str, Any]:
        return {"kp": list(self.kp), "ki": list(self.ki), "rule": PICK_RULE,
                "seed": self.seed,
                **{axis: {"point": p.point, "accuracy_pct": p.accuracy_pct}
                   for axis, p in self.axes.items()}}


def _pick_axis(pd_fronts: dict[tuple[str, str], Front], rows: pd.DataFrame,
               trajectories: list[str], axis: str) -> AxisPick:
    """The pick among one axis's `rows` of PI's table (see pick_pi_gains)."""
    accuracy = [_pct(_against(pd_fronts.get((str(r["trajectory"]), axis)),
                              float(r["jitter"]), "jitter")[0], float(r["error"]))
                for _, r in rows.iterrows()]
    # A member absent from a trajectory is NaN there too, as undefined as a member beyond
    # PD's front.
    by_point = (rows.assign(accuracy=accuracy)
                .pivot(index="point", columns="trajectory", values="accuracy")
                .reindex(columns=trajectories).dropna())
    if by_point.empty:
        raise ValueError(f"no member of PI's family is defined against PD's front on every "
                         f"trajectory ({', '.join(trajectories)}) on the {axis} axis: "
                         "pi_tuned has no gains to fly there")
    mean = by_point.mean(axis=1)
    point = int(mean.idxmax())  # of equal means, the first member
    member = rows[rows["point"] == point].iloc[0]
    return AxisPick(point=point, kp=float(member["kp"]), ki=float(member["ki"]),
                    accuracy_pct=float(mean[point]))


def pick_pi_gains(pd_table: pd.DataFrame, pi_table: pd.DataFrame) -> PIPick:
    """pi_tuned's gains from front.csv (`pd_table`) and pi_front.csv (`pi_table`), both of one
    seed, by the rule of the module docstring: on each axis the member of highest mean accuracy
    at equal smoothness over the trajectories of `pi_table` (the first of equal ones), among
    those defined on every one. No member so defined on an axis raises ValueError naming it."""
    seed = _one_seed(pd_table, pi_table)
    pd_fronts = fronts(pd_table)
    trajectories = [str(t) for t in dict.fromkeys(pi_table["trajectory"])]
    table = pi_table.assign(trajectory=pi_table["trajectory"].astype(str))
    return PIPick({axis: _pick_axis(pd_fronts, table[table["axis"] == axis], trajectories, axis)
                   for axis in AXES}, seed)


def write_pi_gains(path: str | os.PathLike[str], pick: PIPick) -> None:
    """pi_tuned's gains.json, written whole or not at all: kp and ki as [x, y] (what its
    rollouts read, control/pi.py's read_pi_gains), and what a reader needs to judge them: the
    rule, the fronts' seed and per axis the member picked and its mean accuracy."""
    write_json(path, pick.as_dict())
