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
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd

from vtd3.analysis.front import AXES, Front, fronts
from vtd3.jobs import atomic_path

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


def pi_vs_pd_table(pd_table: pd.DataFrame, pi_table: pd.DataFrame) -> pd.DataFrame:
    """pi_vs_pd.csv: one row per (trajectory, axis) of PI's table and member on PI's front,
    x before y, trajectories in PI's table's order, members from the smoothest; see the module
    docstring for the numbers."""
    seeds = {int(s) for s in pd_table["seed"]} | {int(s) for s in pi_table["seed"]}
    if len(seeds) != 1:
        raise ValueError(f"PD's and PI's fronts were flown at seeds {sorted(seeds)}, not at "
                         "one: their points are not comparable")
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
