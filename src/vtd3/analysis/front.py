"""PD's accuracy-smoothness front on each axis: the family of PDs behind Fig. 18 and the matched
comparison (matched.py); and a PI's front, found the same way (pi_vs_pd.py).

The paper gives no PD gains, so one PD is one point of a trade-off, not "PD": a stiffer PD
tracks closer and jitters more. A TD3 policy is better than PD only where it tracks closer than
every PD that jitters as little, so each TD3 is compared with the whole front of a family:

    x axis:  Xdif (error, m) against JvX (jitter, m/s)
    y axis:  Ydif (error, m) against JvY (jitter, m/s)

The family (config `pd_front`) is every combination of its kp, kd and beta (the command's
first-order low-pass, PD's `beta`, the first thing a control engineer tries against a noisy
box). Each axis's PD reads its own state (s1 -> vx, s2 -> vy), so member i flies its gains on
both axes at once and gives one point on each axis's front: the axes meet only through the
camera (a drone off to the side sees the car at a slant). Every member is flown with the
study's perception (YOLO + BoT-SORT) on every evaluation trajectory at the study's first seed.

The front of one (trajectory, axis) is the family's lower envelope: the points that no point of
less or equal jitter beats on error, joined by straight lines. Read as "the least error of a PD
that jitters at most J" (and "the least jitter of a PD that errs at most E"), it is known on
three sides. Between two of its points it is interpolated. Beyond its stiffest point (more
jitter than any member shows) every member qualifies, so it stays at the family's least error;
beyond its softest point (more error than any member shows) it stays at the family's least
jitter. Only smoother than its softest point and closer than its stiffest is it unknown, and
`error_at` and `jitter_at` say NaN there rather than extrapolate.

A velocity-form PI (control/pi.py) gets a front of its own the same way (config `pi_front`: every
combination of its kp and ki), so that it is compared with PD's as a family, not as one gain set.
A `Family` says what tells the two apart: the config sections a member is built from and the
gains its point file and its table name. Everything past the gains (the envelope, its
interpolation) is the same code for both.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from vtd3.analysis.metrics import tracking_metrics
from vtd3.config import Config, PDParams, PIParams
from vtd3.control.pd import GainsFileError, PDController, gain_pair
from vtd3.control.pi import PIController
from vtd3.jobs import read_checked_csv

if TYPE_CHECKING:
    from vtd3.perception.base import PerceptionFactory

# Each axis's error and jitter metric, and its jerk beside them (Fig. 18 and front.csv).
AXES = {"x": ("Xdif", "JvX", "JrmsX"), "y": ("Ydif", "JvY", "JrmsY")}


@dataclasses.dataclass(frozen=True)
class Family:
    """A family of classical controllers laid out as a front: the config section listing its
    gains (every combination is a member), the controller section each member starts from, and
    the gains each member names (pairs in its point file, a column each in its table, in this
    order)."""

    section: str
    controller: str
    gains: tuple[str, ...]

    @property
    def columns(self) -> tuple[str, ...]:
        """Its table's columns: the point, its gains, then what it flew and on which front."""
        return ("point", *self.gains, "seed", "trajectory", "axis", "error", "jitter", "jerk",
                "on_front")


PD_FRONT = Family("pd_front", "pd", ("kp", "kd", "beta"))
PI_FRONT = Family("pi_front", "pi", ("kp", "ki"))
FAMILIES = {family.section: family for family in (PD_FRONT, PI_FRONT)}
FRONT_COLUMNS = PD_FRONT.columns


def front_family(cfg: Config, family: Family = PD_FRONT) -> list[PDParams | PIParams]:
    """The family's members, its controller's config section with each combination of its
    gain lists, the same on both axes, the first gain slowest (PD's member i of kp k, kd d,
    beta b is ((k * n_kd) + d) * n_beta + b; a PI's of kp k, ki j is k * n_ki + j)."""
    lists, base = getattr(cfg, family.section), getattr(cfg, family.controller)
    return [dataclasses.replace(base, **{g: (v, v) for g, v in zip(family.gains, values,
                                                                    strict=True)})
            for values in itertools.product(*(getattr(lists, g) for g in family.gains))]


def fly_point(cfg: Config, params: PDParams | PIParams, trajectories: Sequence[str],
              perception: PerceptionFactory, seed: int) -> dict[str, Any]:
    """One member of a family (a PD's or a PI's) flown on each of `trajectories` at `seed`,
    with its gains (each pair of its params: kp, kd, beta or kp, ki) and its metrics per
    trajectory (as the rollout and metrics jobs compute them)."""
    # Imported here so that the tables and claims, which read the front, never load the
    # simulator.
    from vtd3.loop.rollout import run_rollout

    kind = PIController if isinstance(params, PIParams) else PDController
    metrics = {}
    for name in trajectories:
        controller = kind(params, cfg.sim.control_period_s, cfg.sim.max_speed)
        log = run_rollout(cfg, name, controller.act, perception, seed, progress=False)
        metrics[name] = tracking_metrics(log, cfg.sim.desired_distance, cfg.px4.altitude_sp)
    gains = {key: list(value) for key, value in dataclasses.asdict(params).items()
             if isinstance(value, tuple)}
    return {**gains, "seed": seed, "metrics": metrics}


def _beta(point: Mapping[str, Any], path: Path) -> tuple[float, float]:
    value = point.get("beta")
    if (not isinstance(value, list) or len(value) != 2
            or not all(isinstance(v, (int, float)) and 0 <= v < 1 for v in value)):
        raise GainsFileError(f"front point {path}: 'beta' must be a pair in [0, 1), got "
                             f"{value!r}")
    return float(value[0]), float(value[1])


def _family_of(point: Mapping[str, Any], path: Path) -> Family:
    """The family whose gains a point names (every key but its seed and metrics)."""
    if not isinstance(point, dict):
        raise GainsFileError(f"front point {path} holds {type(point).__name__}, not an object")
    named = set(point) - {"seed", "metrics"}
    for family in FAMILIES.values():
        if named == set(family.gains):
            return family
    known = "; ".join(f"{', '.join(f.gains)} ({f.section})" for f in FAMILIES.values())
    raise GainsFileError(f"front point {path} names the gains {', '.join(sorted(named))}, "
                         f"those of no family: {known}")


def read_point(path: str | os.PathLike[str]) -> dict[str, Any]:
    """A point file as `fly_point` wrote it, with its family (told by the gains it names),
    refusing one it cannot have written (not JSON, gains of no family or that are no pairs, a
    metric missing or not finite) with the file named."""
    path = Path(path)
    try:
        point = json.loads(path.read_text())
        family = _family_of(point, path)
        gains = {g: _beta(point, path) if g == "beta" else gain_pair(point, g, path)
                 for g in family.gains}
        metrics = {str(t): {k: float(m[k]) for axis in AXES.values() for k in axis}
                   for t, m in point["metrics"].items()}
        seed = int(point["seed"])
    except (OSError, json.JSONDecodeError, KeyError, TypeError, ValueError,
            AttributeError) as err:
        if isinstance(err, GainsFileError):
            raise
        raise GainsFileError(f"front point {path} is damaged or not a point file: "
                             f"{err!r}") from err
    if not metrics or not all(math.isfinite(v) for m in metrics.values() for v in m.values()):
        raise GainsFileError(f"front point {path} has no metrics or non-finite ones")
    return {"family": family, **gains, "seed": seed, "metrics": metrics}


def on_front(error: np.ndarray, jitter: np.ndarray) -> np.ndarray:
    """Which points lie on the lower envelope: no other point has less or equal jitter and
    less error (of two with the same jitter, the one with less error)."""
    order = np.lexsort((error, jitter))
    keep = np.zeros(len(error), dtype=bool)
    best = math.inf
    for i in order:
        if error[i] < best:
            keep[i], best = True, error[i]
    return keep


def front_table(paths: Sequence[str | os.PathLike[str]]) -> pd.DataFrame:
    """A family's table (front.csv for PD's, pi_front.csv for a PI's): one row per (point,
    trajectory, axis) of the point files, in their order, with the member's gains on that
    axis, the axis's error, jitter and jerk and whether the point is on that front. The points
    say which family they are, and must all be of one."""
    points = [read_point(path) for path in paths]
    families = {point["family"] for point in points}
    if len(families) != 1:
        raise GainsFileError(f"front points {', '.join(map(str, paths))} are of "
                             f"{len(families)} families, not one")
    [family] = families
    rows = []
    for index, point in enumerate(points):
        for trajectory, metrics in point["metrics"].items():
            for a, (axis, (error, jitter, jerk)) in enumerate(AXES.items()):
                rows.append({"point": index, **{g: point[g][a] for g in family.gains},
                             "seed": point["seed"], "trajectory": trajectory, "axis": axis,
                             "error": metrics[error], "jitter": metrics[jitter],
                             "jerk": metrics[jerk]})
    table = pd.DataFrame(rows, columns=list(family.columns[:-1]))
    table["on_front"] = False
    for _, group in table.groupby(["trajectory", "axis"], sort=False):
        keep = on_front(group["error"].to_numpy(), group["jitter"].to_numpy())
        table.loc[group.index, "on_front"] = keep
    return table


@dataclasses.dataclass(frozen=True)
class Front:
    """The lower envelope of one (trajectory, axis) of a family: jitter ascending, error
    descending, and the jerk of each of its points."""

    jitter: np.ndarray
    error: np.ndarray
    jerk: np.ndarray

    def error_at(self, jitter: float | np.ndarray) -> np.ndarray:
        """The front's error at `jitter`: its least error beyond its stiffest point, NaN below
        its least jitter (no member is that smooth)."""
        j = np.asarray(jitter, dtype=float)
        return np.where(j >= self.jitter[0], np.interp(j, self.jitter, self.error), np.nan)

    def jitter_at(self, error: float | np.ndarray) -> np.ndarray:
        """The front's jitter at `error`: its least jitter beyond its softest point, NaN below
        its least error (no member tracks that close)."""
        return self._at_error(self.jitter, error)

    def jerk_at(self, error: float | np.ndarray) -> np.ndarray:
        """The jerk of the front's member at `error`, read as `jitter_at` reads the jitter."""
        return self._at_error(self.jerk, error)

    def _at_error(self, values: np.ndarray, error: float | np.ndarray) -> np.ndarray:
        # np.interp holds the end values beyond the ends: the softest point's beyond error[0].
        e = np.asarray(error, dtype=float)
        return np.where(e >= self.error[-1], np.interp(e, self.error[::-1], values[::-1]),
                        np.nan)


def fronts(table: pd.DataFrame) -> dict[tuple[str, str], Front]:
    """The front of each (trajectory, axis) of a family's table (front.csv, pi_front.csv)."""
    out = {}
    for (trajectory, axis), group in table[table["on_front"].astype(bool)].groupby(
            ["trajectory", "axis"], sort=False):
        group = group.sort_values("jitter")
        out[(str(trajectory), str(axis))] = Front(*(group[c].to_numpy(float)
                                                    for c in ("jitter", "error", "jerk")))
    return out


def read_front_table(path: str | os.PathLike[str], family: Family = PD_FRONT) -> pd.DataFrame:
    """A family's table as its job wrote it (front.csv for PD's); a missing or damaged file
    raises naming it."""
    return read_checked_csv(path, f"{family.section} table", family.columns, GainsFileError)
