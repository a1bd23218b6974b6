"""The comparison's figures, named after the paper's (Section 4.3, Figures 11 to 16).

    fig11_trajectories   the car's paths with the occluding walls (from the config)
    fig12_tracking       one row per trajectory: x, y, z over time, then vx and vy; car red,
                         TD3 blue, PD green (one seed's rollouts)
    fig13_triangular ... fig16_square_wave
                         one per trajectory: grouped bars of the metrics for PD and TD3, mean
                         over seeds with the sample std as error bar and each seed as a dot;
                         left axis Xdif and Ydif, right axis the rest, as in the paper

    fig18_pd_front       (ours) PD over a grid of gains in the plane (Xdif + Ydif, JvX + JvY),
                         the hand and tuned gains and each TD3 seed marked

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
from vtd3.analysis.tables import LABELS, UNITS  # noqa: E402
from vtd3.config import Trajectory, VehicleParams  # noqa: E402
from vtd3.sim.trajectories import CarPath  # noqa: E402

# The paper's figure of each of its trajectories (Figures 13 to 16).
PAPER_BAR_FIGURES = {"triangular": 13, "square": 14, "sawtooth": 15, "square_wave": 16}
CAR, COLORS = "tab:red", {"td3": "tab:blue", "pd": "tab:green", "pd_tuned": "tab:orange"}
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
    """Grouped bars of one trajectory's metrics (rows of metrics.csv) per controller."""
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
    left.legend(loc="upper left")
    left.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    return fig


def fig_bars(trajectory: str, metrics: pd.DataFrame, png: str | Path) -> None:
    save(bars_figure(trajectory, metrics), png)


def pareto_front(points: pd.DataFrame, x: str, y: str) -> pd.DataFrame:
    """The rows no other row beats on both `x` and `y` (lower is better), sorted by `x`."""
    ordered = points.sort_values([x, y])
    keep, best_y = [], math.inf
    for index, value in ordered[y].items():
        if value < best_y:
            keep.append(index)
            best_y = value
    return ordered.loc[keep]


def label_seeds(ax: plt.Axes, rows: pd.DataFrame, gap: float = 0.045) -> None:
    """Name each TD3 seed's dot in a column right of the seeds, the names at least `gap` of
    the axes' height apart and joined to their dots by thin lines: the seeds of one recipe
    land within a few centimetres and millimetres per second of each other, where labels
    beside the dots would lie on top of one another."""
    ax.autoscale_view()
    to_axes = ax.transAxes.inverted()
    placed = []
    for _, row in rows.sort_values("smoothness").iterrows():
        x, y = to_axes.transform(ax.transData.transform((row["accuracy"], row["smoothness"])))
        placed.append((row, x, max(y, placed[-1][2] + gap) if placed else y))
    # Right of the seeds, unless that is off the axes (then left of them).
    right = max(x for _, x, _ in placed) + 0.06
    column, ha = (right, "left") if right < 0.85 else (min(x for _, x, _ in placed) - 0.06, "right")
    for row, _, y in placed:
        ax.annotate(f"seed {int(row['seed'])}", (row["accuracy"], row["smoothness"]),
                    xytext=(column, y), textcoords="axes fraction", fontsize=7, ha=ha,
                    va="center", arrowprops={"arrowstyle": "-", "color": "gray", "lw": 0.5})


def pd_front_figure(grid: pd.DataFrame, marks: pd.DataFrame) -> Figure:
    """Fig. 18 (ours). `grid`: one row per PD gain set of the grid (kp, kd, accuracy =
    Xdif + Ydif, smoothness = JvX + JvY, means over the evaluation trajectories), drawn
    coloured by kp and sized by kd, its non-dominated points joined; `marks`: the hand and
    tuned PD and each TD3 seed (controller, seed, accuracy, smoothness). A TD3 seed left of and
    below the line beats every PD of the grid on both; right of it or above, some PD gain set
    is at least as accurate and as smooth."""
    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    kd_span = max(float(grid["kd"].max() - grid["kd"].min()), 1e-9)
    dots = ax.scatter(grid["accuracy"], grid["smoothness"], c=grid["kp"], cmap="viridis",
                      norm=matplotlib.colors.LogNorm(), s=20 + 60 * (grid["kd"] - grid["kd"].min())
                      / kd_span, edgecolors="black", linewidths=0.4, zorder=2,
                      label="PD, grid of gains (size: kd)")
    fig.colorbar(dots, ax=ax, label="kp (both axes)")
    front = pareto_front(grid, "accuracy", "smoothness")
    ax.step(front["accuracy"], front["smoothness"], where="post", color="gray", lw=1, ls="--",
            zorder=1, label="PD front (non-dominated grid points)")
    styles = {"pd": ("*", 260, "PD, hand gains"), "pd_tuned": ("P", 340, "PD, tuned gains"),
              "td3": ("o", 70, "TD3, one point per seed")}
    for controller, rows in marks.groupby("controller", sort=False):
        marker, size, label = styles.get(controller, ("D", 60, controller))
        if controller == "pd_tuned":
            # Hollow and on top: where the search kept the hand gains it sits on the star.
            ax.scatter(rows["accuracy"], rows["smoothness"], marker=marker, s=size,
                       facecolors="none", edgecolors=COLORS.get(controller), linewidths=1.8,
                       zorder=4, label=label)
            continue
        ax.scatter(rows["accuracy"], rows["smoothness"], marker=marker, s=size,
                   color=COLORS.get(controller), edgecolors="black", zorder=3, label=label)
        if controller == "td3":
            label_seeds(ax, rows)
    ax.set_xlabel("Xdif + Ydif (m), mean over the evaluation trajectories: lower is more accurate")
    ax.set_ylabel("JvX + JvY (m/s): lower is smoother")
    ax.set_title("PD's accuracy-smoothness front and TD3")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    return fig


def fig18_pd_front(grid: pd.DataFrame, marks: pd.DataFrame, png: str | Path,
                   pdf: str | Path) -> None:
    save(pd_front_figure(grid, marks), png, pdf)
