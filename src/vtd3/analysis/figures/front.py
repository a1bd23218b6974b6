"""Fig. 18 (ours): PD's accuracy-smoothness front on each axis and trajectory, with the hand PD
and each TD3 seed on it (src/vtd3/analysis/front.py builds the front).

One row per axis (x: Xdif against JvX; y: Ydif against JvY), one column per evaluation
trajectory. Every member of the family is a grey dot, hollow where its command is low-passed
(beta > 0); the front, the members no other beats on error at less or equal jitter, is the
black line, dashed where it is held at its ends (its least error beyond its stiffest point, its
least jitter beyond its softest). The error axis is logarithmic. The hand PD's seeds and each
TD3 seed are drawn in shapes and colours that no member of the family has: a TD3 point below
the line tracks closer than every PD that jitters as little.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import FuncFormatter  # noqa: E402

from vtd3.analysis.figures.common import save  # noqa: E402
from vtd3.analysis.front import AXES  # noqa: E402
from vtd3.analysis.tables import LABELS, UNITS  # noqa: E402

# (marker, colour) of the controllers drawn on the front; none is grey or black like the family.
MARKS = {"pd": ("P", "tab:green"), "td3": ("^", "tab:blue"), "td3_paper": ("D", "tab:purple")}
# The log error axis in plain metres, its minor ticks labelled at 2, 3 and 5 of each decade.
PLAIN = FuncFormatter(lambda v, _: f"{v:g}")
SOME_MINOR = FuncFormatter(lambda v, _: f"{v:g}" if f"{v:.0e}"[0] in "235" else "")


def front_figure(front: pd.DataFrame, metrics: pd.DataFrame) -> Figure:
    """Fig. 18 from front.csv (`front`) and metrics.csv's runs of the front's trajectories."""
    flown = set(front["trajectory"])  # in the study's order, as metrics.csv has them
    trajectories = [t for t in dict.fromkeys(metrics["trajectory"]) if t in flown]
    trajectories += sorted(flown - set(trajectories))
    fig, axes = plt.subplots(len(AXES), len(trajectories), squeeze=False,
                             figsize=(3.6 * len(trajectories), 3.4 * len(AXES)))
    for row, (axis, (error, jitter, _)) in enumerate(AXES.items()):
        for col, trajectory in enumerate(trajectories):
            ax = axes[row, col]
            points = front[(front["trajectory"] == trajectory) & (front["axis"] == axis)]
            filtered = points["beta"] > 0
            ax.scatter(points.loc[~filtered, "jitter"], points.loc[~filtered, "error"], s=22,
                       color="gray", zorder=2, label="PD family, unfiltered")
            if filtered.any():
                ax.scatter(points.loc[filtered, "jitter"], points.loc[filtered, "error"], s=22,
                           facecolors="none", edgecolors="gray", zorder=2,
                           label="PD family, low-passed (beta > 0)")
            line = points[points["on_front"].astype(bool)].sort_values("jitter")
            [drawn] = ax.plot(line["jitter"], line["error"], color="black", lw=1.2, zorder=1,
                              label="PD's front")
            drawn.set_gid(f"front/{axis}/{trajectory}")
            runs = metrics[metrics["trajectory"] == trajectory]
            for controller, (marker, colour) in MARKS.items():
                seeds = runs[runs["controller"] == controller]
                if seeds.empty:
                    continue
                dots = ax.scatter(seeds[jitter], seeds[error], marker=marker, s=46,
                                  color=colour, edgecolors="black", linewidths=0.5, zorder=3,
                                  label=f"{LABELS.get(controller, controller)}, each seed")
                dots.set_gid(f"{controller}/{axis}/{trajectory}")
            ax.set_title(f"{trajectory.replace('_', ' ')}, {axis}", fontsize=9)
            ax.set_xlabel(f"{jitter} ({UNITS[jitter]})", fontsize=8)
            ax.set_ylabel(f"{error} ({UNITS[error]}, log)", fontsize=8)
            # Log: a controller far behind the front (the paper's TD3, tens of metres) and the
            # front itself (a metre or two) are both read on one panel.
            ax.set_yscale("log")
            ax.yaxis.set_major_formatter(PLAIN)
            ax.yaxis.set_minor_formatter(SOME_MINOR)
            _held_ends(ax, line, f"{axis}/{trajectory}")
            ax.tick_params(which="both", labelsize=7)
            ax.grid(alpha=0.3)
    seen = {}  # one legend entry per label, from whichever panel has it
    for ax in axes.flat:
        handles, labels = ax.get_legend_handles_labels()
        seen.update(zip(labels, handles, strict=True))
    fig.legend(list(seen.values()), list(seen), loc="lower center", ncol=len(seen),
               fontsize=8, frameon=False)
    fig.suptitle("PD's accuracy-smoothness front per axis, the hand PD and TD3 "
                 "(lower left is better)")
    fig.tight_layout(rect=(0, 0.06, 1, 0.96))
    return fig


def _held_ends(ax: plt.Axes, line: pd.DataFrame, where: str) -> None:
    """The front where it is held at its ends (front.py): its least error to the right of its
    stiffest point, its least jitter above its softest, dashed to the panel's edges."""
    if line.empty:
        return
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    soft, stiff = line.iloc[0], line.iloc[-1]
    [held] = ax.plot([stiff["jitter"], x1], [stiff["error"]] * 2, color="black", lw=1.0,
                     ls="--", zorder=1, label="PD's front, held at its ends")
    held.set_gid(f"front_held/stiff/{where}")
    [up] = ax.plot([soft["jitter"]] * 2, [soft["error"], y1], color="black", lw=1.0, ls="--",
                   zorder=1)
    up.set_gid(f"front_held/soft/{where}")
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)


def fig18_pd_front(front: pd.DataFrame, metrics: pd.DataFrame, png: str | Path,
                   pdf: str | Path) -> None:
    save(front_figure(front, metrics), png, pdf)
