"""The comparison's figures, named after the paper's (Section 4.3, Figures 11 to 16).

    fig11_trajectories   the car's paths with the occluding walls (from the config)
    fig12_tracking       one row per trajectory: x, y, z over time, then vx and vy; car red,
                         TD3 blue, PD green (one seed's rollouts)
    fig13_triangular ... fig16_square_wave
                         one per trajectory: grouped bars of the metrics for PD and TD3, mean
                         over seeds with the sample std as error bar and each seed as a dot;
                         left axis Xdif and Ydif, right axis the rest, as in the paper

Fig. 18 (PD's front, ours) is figures/front.py's.

A trajectory the paper does not have gets `bars_{name}`. Every figure is written as PNG and PDF,
atomically, with matplotlib's Agg backend and its bundled DejaVu fonts (nothing is downloaded).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from vtd3.analysis.figures.common import save  # noqa: E402
from vtd3.analysis.tables import LABELS, UNITS, car_value  # noqa: E402
from vtd3.config import Trajectory, VehicleParams  # noqa: E402
from vtd3.sim.trajectories import CarPath  # noqa: E402

# The paper's figure of each of its trajectories (Figures 13 to 16).
PAPER_BAR_FIGURES = {"triangular": 13, "square": 14, "sawtooth": 15, "square_wave": 16}
CAR, COLORS = "tab:red", {"td3": "tab:blue", "td3_paper": "tab:purple", "pd": "tab:green",
                         "pd_tuned": "tab:orange", "pi": "tab:brown", "pi_tuned": "tab:olive"}
LEFT, RIGHT = ("Xdif", "Ydif"), ("Zdif", "JvX", "JvY", "JrmsX", "JrmsY")


def bar_figure_name(trajectory: str) -> str:
    number = PAPER_BAR_FIGURES.get(trajectory)
    return f"fig{number}_{trajectory}" if number else f"bars_{trajectory}"


def _grid(n: int, ncols: int, size: tuple[float, float]) -> tuple[Figure, np.ndarray]:
    nrows = math.ceil(n / ncols)
    fig, axes = plt.subplots(nrows, ncols, figsize=(size[0] * ncols, size[1] * nrows),
                             squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, axes


def trajectories_figure(trajectories: Sequence[Trajectory], vehicle: VehicleParams,
                        drone_start: tuple[float, float]) -> Figure:
    """The car's path on each trajectory (sampled from the simulator's own CarPath every 0.1 s,
    an arrow on each leg) with its walls as gray boxes, the car's start (red dot) and the
    drone's (black triangle)."""
    fig, axes = _grid(len(trajectories), min(2, len(trajectories)), (5.5, 4.5))
    for ax, trajectory in zip(axes.flat, trajectories, strict=False):
        path = CarPath(trajectory, vehicle)
        poses = [path.pose(t) for t in np.arange(0.0, path.duration + 1e-9, 0.1)]
        ax.plot([p.x for p in poses], [p.y for p in poses], color=CAR, lw=2, label="car path")
        for (x0, y0), (x1, y1) in itertools.pairwise(trajectory.waypoints):
            ax.annotate("", xy=(x0 + 0.55 * (x1 - x0), y0 + 0.55 * (y1 - y0)),
                        xytext=(x0 + 0.45 * (x1 - x0), y0 + 0.45 * (y1 - y0)),
                        arrowprops={"arrowstyle": "-|>", "color": CAR, "lw": 2})
        ax.plot(*trajectory.waypoints[0], "o", color=CAR, ms=7, label="car start")
        ax.plot(*drone_start, "^", color="black", ms=7, label="drone start")
        for wall in trajectory.walls:
            ax.add_patch(Rectangle((wall.x - wall.width / 2, wall.y - wall.thickness / 2),
                                   wall.width, wall.thickness, facecolor="gray",
                                   edgecolor="gray", lw=4, label="wall"))
        ax.set_title(trajectory.name.replace("_", " "))
        ax.set_xlabel("X (m)")
        ax.set_ylabel("Y (m)")
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    _shared_legend(fig, axes, top=1.02)
    fig.tight_layout(rect=(0, 0, 1, 0.97))
    return fig


def _shared_legend(fig: Figure, axes: np.ndarray, top: float) -> None:
    """One legend above all panels, each label once (the panels share their lines' labels)."""
    handles: dict[str, object] = {}
    for ax in axes.flat:
        for h, label in zip(*ax.get_legend_handles_labels(), strict=True):
            handles.setdefault(label, h)
    fig.legend(handles.values(), handles.keys(), loc="upper center", ncol=len(handles),
               frameon=False, bbox_to_anchor=(0.5, top))


def fig11_trajectories(trajectories: Sequence[Trajectory], vehicle: VehicleParams,
                       drone_start: tuple[float, float], png: str | Path) -> None:
    save(trajectories_figure(trajectories, vehicle, drone_start), png)


TRACKING_PANELS = (("x", "X (m)"), ("y", "Y (m)"), ("z", "Z (m)"), ("vx", "vx (m/s)"),
                   ("vy", "vy (m/s)"))


def _car_series(log: pd.DataFrame, key: str) -> np.ndarray | None:
    t = log["t"].to_numpy()
    if key in ("x", "y"):
        return log[f"vehicle_{key}"].to_numpy()
    if key in ("vx", "vy"):
        return np.gradient(log[f"vehicle_{key[1]}"].to_numpy(), t)
    return None  # the car has no altitude to track; the panel shows the setpoint instead


def tracking_figure(rollouts: Mapping[str, Mapping[str, pd.DataFrame]], distance: float,
                    altitude_sp: float) -> Figure:
    """`rollouts[trajectory][controller]` is one rollout log; one row of panels per trajectory.
    The car's velocity is the time derivative of its logged position; the y panel also shows
    where the drone should be, `distance` behind the car."""
    fig, axes = plt.subplots(len(rollouts), len(TRACKING_PANELS),
                             figsize=(4.0 * len(TRACKING_PANELS), 2.8 * len(rollouts)),
                             squeeze=False)
    for row, (trajectory, logs) in zip(axes, rollouts.items(), strict=True):
        any_log = next(iter(logs.values()))
        for ax, (key, label) in zip(row, TRACKING_PANELS, strict=True):
            car = _car_series(any_log, key)
            if car is None:
                ax.axhline(altitude_sp, color="gray", ls="--", lw=1, label="altitude setpoint")
            else:
                ax.plot(any_log["t"], car, color=CAR, lw=1.5, label="car")
            if key == "y":
                ax.plot(any_log["t"], any_log["vehicle_y"] - distance, color=CAR, lw=1, ls="--",
                        label=f"car y - {distance:g} m (drone's goal)")
            for controller, log in logs.items():
                ax.plot(log["t"], log[f"drone_{key}"], color=COLORS.get(controller),
                        lw=1.2, label=LABELS.get(controller, controller))
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        row[0].annotate(trajectory.replace("_", " "), xy=(-0.35, 0.5), xycoords="axes fraction",
                        rotation=90, va="center", ha="center", fontsize=12, fontweight="bold")
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    _shared_legend(fig, axes, top=1.01)
    fig.tight_layout(rect=(0.02, 0, 1, 0.98))
    return fig


def fig12_tracking(rollouts: Mapping[str, Mapping[str, pd.DataFrame]], distance: float,
                   altitude_sp: float, png: str | Path) -> None:
    save(tracking_figure(rollouts, distance, altitude_sp), png)


def bars_figure(trajectory: str, metrics: pd.DataFrame) -> Figure:
    """Grouped bars of one trajectory's metrics (rows of metrics.csv) per controller, and over
    JvX, JvY, JrmsX and JrmsY a dashed line at the car's own value, what a perfect follower
    would score, where metrics.csv has it (not in older tables, which redraws still read)."""
    runs = metrics[metrics["trajectory"] == trajectory]
    if runs.empty:
        raise ValueError(f"metrics table has no runs on trajectory {trajectory!r}")
    controllers = list(dict.fromkeys(runs["controller"]))
    order = (*LEFT, *RIGHT)
    width = 0.8 / len(controllers)
    fig, left = plt.subplots(figsize=(10, 4.8))
    right = left.twinx()
    for i, controller in enumerate(controllers):
        sel = runs[runs["controller"] == controller]
        for j, metric in enumerate(order):
            ax = left if metric in LEFT else right
            x = j + (i - (len(controllers) - 1) / 2) * width
            values = sel[metric].to_numpy()
            mean = float(values.mean())
            std = float(values.std(ddof=1)) if len(values) > 1 else 0.0
            bars = ax.bar(x, mean, width, yerr=std if len(values) > 1 else None, capsize=3,
                          color=COLORS.get(controller), alpha=0.85,
                          label=LABELS.get(controller, controller) if j == 0 else None)
            bars.patches[0].set_gid(f"{controller}/{metric}")  # found by the tests
            ax.plot(np.full(len(values), x), values, "o", color="black", ms=2.5, zorder=3)
            # Above the error bar and above every seed's dot (one may lie beyond mean + std),
            # upright: three bars of a metric are narrower than their labels side by side.
            ax.annotate(f"{mean:.3g}", (x, max(mean + std, float(values.max()))), xytext=(0, 3),
                        textcoords="offset points", ha="center", va="bottom", fontsize=7,
                        rotation=90)
    label = "car (a perfect follower)"  # once in the legend
    for j, metric in enumerate(order):
        floor = car_value(runs, metric)  # NaN but for the car's metrics, all on the right axis
        if math.isnan(floor):
            continue
        line, = right.plot([j - 0.45, j + 0.45], [floor, floor], color="black", ls="--", lw=1.2,
                           zorder=4, label=label)
        line.set_gid(f"car/{metric}")  # found by the tests
        label = None
    left.axvline(len(LEFT) - 0.5, color="gray", ls=":", lw=1)
    left.set_xticks(range(len(order)),
                    [f"{m}\n({UNITS[m].replace('^3', '³')})" for m in order])
    left.set_ylabel("Xdif, Ydif (m)")
    right.set_ylabel("Zdif (m), Jv (m/s), Jrms (m/s³)")
    for ax in (left, right):  # room above the tallest bar for its label
        ax.set_ylim(0, ax.get_ylim()[1] * 1.15)
    names = " and ".join(LABELS.get(c, c) for c in controllers)
    n_seeds = runs.groupby("controller")["seed"].nunique().min()
    left.set_title(f"{names} on the {trajectory.replace('_', ' ')} trajectory "
                   f"(mean ± std over {n_seeds} seed{'s' if n_seeds > 1 else ''})")
    handles, labels = left.get_legend_handles_labels()
    car_handles, car_labels = right.get_legend_handles_labels()
    left.legend(handles + car_handles, labels + car_labels, loc="upper left")
    left.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    return fig


def fig_bars(trajectory: str, metrics: pd.DataFrame, png: str | Path) -> None:
    save(bars_figure(trajectory, metrics), png)
