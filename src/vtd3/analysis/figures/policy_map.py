"""Fig. 17 (not in the paper): what each trained TD3 policy does over the state plane.

For a grid of (s1, s2) the actor's command (vx, vy) / Max is drawn as a colour map, with the
previous command at rest (zero) where the actor sees it and, where it sees stacked frames, the
earlier ones equal to this one (the drone hovering there), one column per seed and one row per
axis (with td3.action increment, the first command from rest is the change the actor asks for,
at most max_increment; with residual, PD's command plus the actor's correction). A PD
controller's map is two planes: vx grows with s1 alone and vy falls with s2 alone, so the zero
contours are the axes. A policy whose contours wander off them, or whose map is saturated
everywhere (bang-bang), shows at a glance why it chatters or lags.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from vtd3.analysis.figures.common import save  # noqa: E402
from vtd3.config import TD3Params  # noqa: E402
from vtd3.control.pd import PDController  # noqa: E402
from vtd3.control.td3 import TD3Controller  # noqa: E402

S1 = np.linspace(-0.6, 0.6, 61)  # half image widths: the rollouts' range with margin
S2 = np.linspace(-0.8, 0.8, 81)  # the training placements' -0.75 to +0.78 with margin


def policy_map(model_path: str | os.PathLike[str], params: TD3Params, max_speed: float,
               base: PDController | None = None, period_s: float | None = None) -> np.ndarray:
    """(2, len(S2), len(S1)): the command / Max on each axis over the grid, from a controller
    reset at each point (previous command zero, stacked frames those of a drone hovering
    there); `base` is the PD a td3.action residual corrects (`control.td3.residual_base`),
    `period_s` the control period a td3.observe_integral integrates over."""
    controller = TD3Controller(model_path, max_speed, params, base, period_s=period_s)
    out = np.empty((2, len(S2), len(S1)))
    for i, s2 in enumerate(S2):
        for j, s1 in enumerate(S1):
            controller.reset(at=(float(s1), float(s2)))
            out[:, i, j] = controller.act((float(s1), float(s2))) / max_speed
    return out


def fig17_policy_map(models: Mapping[int, str | os.PathLike[str]], params: TD3Params,
                     max_speed: float, png: str | os.PathLike[str],
                     pdf: str | os.PathLike[str], base: PDController | None = None,
                     period_s: float | None = None) -> None:
    """Draw the policy maps of the seeds' models (keyed by seed)."""
    if not models:
        raise ValueError("Fig. 17 needs at least one trained model")
    seeds = sorted(models)
    fig, axes = plt.subplots(2, len(seeds), figsize=(2.6 * len(seeds) + 1.2, 5.2),
                             squeeze=False, sharex=True, sharey=True)
    for col, seed in enumerate(seeds):
        grid = policy_map(models[seed], params, max_speed, base, period_s)
        for row, name in enumerate(("vx", "vy")):
            ax = axes[row, col]
            image = ax.pcolormesh(S1, S2, grid[row], cmap="RdBu_r", vmin=-1, vmax=1,
                                  shading="nearest")
            ax.contour(S1, S2, grid[row], levels=[0.0], colors="k", linewidths=0.8)
            ax.axhline(0, color="0.5", linewidth=0.5)
            ax.axvline(0, color="0.5", linewidth=0.5)
            ax.set_title(f"seed {seed}: {name} / Max", fontsize=9)
            if row == 1:
                ax.set_xlabel("s1")
            if col == 0:
                ax.set_ylabel("s2")
    fig.colorbar(image, ax=axes, shrink=0.8, label="command / Max (previous command 0)")
    fig.suptitle("TD3 policy: command over the state (black: zero contour)", fontsize=10)
    save(fig, png, pdf)
