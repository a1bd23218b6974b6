"""Fig. 10 of the paper: TD3's training reward, with the three stages marked.

The paper's x axis runs over 2000 "episodes" with stage boundaries at 1000 and 1500, the step
counts of Table 2, so its episode is one training step. The top panel is that view: the reward
of every step and its moving average. The bottom panel shows our episodes (one car placement,
at most `env.relocate_steps` steps): the total reward of each and its moving average. Both
share the step axis, so the stage boundaries (green, dashed, as in the paper) line up.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from vtd3.analysis.figures.common import save  # noqa: E402
from vtd3.jobs import read_checked_csv  # noqa: E402

STAGE_NAMES = {1: "random", 2: "noise", 3: "policy"}
# The training.csv columns that Fig. 10 and the report's training summary read; of these only
# s1 and s2 may be NaN (steps that lost the car).
TRAINING_COLUMNS = ("step", "stage", "episode", "reward", "s1", "s2", "detected")
NEVER_NAN = ("step", "stage", "episode", "reward")
STEP_WINDOW = 50  # steps in the moving average of the per-step reward
EPISODE_WINDOW = 5  # episodes in the moving average of the per-episode reward


class TrainingLogError(ValueError):
    """A training.csv is missing, empty, cut short or not a training log; the message names it."""


def read_training_log(path: str | os.PathLike[str], expected_steps: int | None = None
                      ) -> pd.DataFrame:
    """Read one seed's training.csv for Fig. 10 or the report, refusing what a finished training
    cannot have written: no file, no bytes or no rows, a missing column, a step, stage, episode
    or reward that is not a number (a row cut mid-line), a `detected` that is not True / False,
    steps that do not count 0, 1, 2, ... and (with `expected_steps`, td3.total_steps) fewer or
    more steps than the training ran. A figure or a summary of such a log would still look
    plausible, so each raises TrainingLogError naming the file."""
    path = Path(path)
    log = read_checked_csv(path, "training log", TRAINING_COLUMNS, TrainingLogError)
    if log.empty:
        raise TrainingLogError(f"training log {path} has a header and no rows")
    for column in NEVER_NAN:
        values = pd.to_numeric(log[column], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(values))
        if len(bad):
            raise TrainingLogError(
                f"training log {path}: {column} is not a finite number on data row {bad[0] + 1} "
                f"({str(log[column].iloc[bad[0]])!r}); the file was cut or damaged")
    if not pd.api.types.is_bool_dtype(log["detected"]):
        raise TrainingLogError(f"training log {path}: detected holds values other than True / "
                               "False; the file was cut or damaged")
    steps = log["step"].to_numpy(dtype=float)
    gaps = np.flatnonzero(steps != np.arange(len(steps)))
    if len(gaps):
        raise TrainingLogError(f"training log {path}: data row {gaps[0] + 1} has step "
                               f"{steps[gaps[0]]:g}, not {gaps[0]}: steps must count 0, 1, 2, ...")
    if expected_steps is not None and len(log) != expected_steps:
        raise TrainingLogError(f"training log {path} has {len(log)} steps, the training ran "
                               f"{expected_steps}: the file was cut short or is another run's")
    return log


def episode_totals(log: pd.DataFrame) -> pd.DataFrame:
    """One row per episode of a training.csv: its last step, number of steps and total reward."""
    grouped = log.groupby("episode")
    return pd.DataFrame({
        "end_step": grouped["step"].max(),
        "steps": grouped["step"].size(),
        "reward": grouped["reward"].sum(),
    }).reset_index()


def stage_starts(log: pd.DataFrame) -> dict[int, int]:
    """First step of each stage after the first that the log reaches."""
    firsts = log.groupby("stage")["step"].min()
    return {int(stage): int(step) for stage, step in firsts.items() if stage > 1}


def _mark_stages(ax: plt.Axes, starts: Mapping[int, int], label: bool) -> None:
    for stage, step in starts.items():
        ax.axvline(step, color="tab:green", linestyle="--", linewidth=1.2)
        if label:
            ax.text(step, 1.0, f" {STAGE_NAMES[stage]}", transform=ax.get_xaxis_transform(),
                    va="bottom", ha="left", fontsize=8, color="tab:green")
    if label:
        ax.text(0, 1.0, f" {STAGE_NAMES[1]}", transform=ax.get_xaxis_transform(),
                va="bottom", ha="left", fontsize=8, color="tab:green")


def fig10_td3_training(logs: Mapping[int, pd.DataFrame], png: str | os.PathLike[str],
                       pdf: str | os.PathLike[str]) -> None:
    """Draw Fig. 10 from the training logs of one or more seeds (keyed by seed)."""
    if not logs:
        raise ValueError("Fig. 10 needs at least one training log")
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    first = min(logs)
    # As in the paper: blue for the raw reward, orange for its average. Further seeds take
    # colours that are neither these nor the stage lines' green.
    others = itertools.cycle(["tab:red", "tab:purple", "tab:brown", "tab:pink", "tab:gray"])
    for seed, log in sorted(logs.items()):
        color = "tab:orange" if seed == first else next(others)
        average = log["reward"].rolling(STEP_WINDOW, min_periods=1).mean()
        if seed == first:
            top.plot(log["step"], log["reward"], color="tab:blue", linewidth=0.5, alpha=0.5,
                     label=f"reward per step (seed {seed})")
        top.plot(log["step"], average, color=color, linewidth=1.8,
                 label=f"moving average, {STEP_WINDOW} steps (seed {seed})")
        episodes = episode_totals(log)
        bottom.plot(episodes["end_step"], episodes["reward"], "o", markersize=3,
                    color="tab:blue" if seed == first else color,
                    alpha=0.6, label=f"total per episode (seed {seed})")
        bottom.plot(episodes["end_step"],
                    episodes["reward"].rolling(EPISODE_WINDOW, min_periods=1).mean(),
                    color=color, linewidth=1.8,
                    label=f"moving average, {EPISODE_WINDOW} episodes (seed {seed})")
    # The lost-target penalty makes rare deep spikes; keep the axis on the bulk of the steps.
    low, high = np.percentile(logs[first]["reward"], [1.0, 99.5])
    pad = 0.05 * (high - low)
    top.set_ylim(low - pad, high + pad)
    starts = stage_starts(logs[first])
    _mark_stages(top, starts, label=True)
    _mark_stages(bottom, starts, label=False)
    top.set_ylabel("reward per step")
    top.set_title("TD3 training reward (the paper's episode = one step)", fontsize=10, pad=14)
    bottom.set_ylabel("total reward per episode")
    bottom.set_xlabel("training step")
    bottom.set_title("Per episode (one car placement)", fontsize=10)
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    save(fig, png, pdf)
