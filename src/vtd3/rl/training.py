"""TD3 as the paper trains it (Section 4.2, Table 2, Algorithm 1).

Training is stable-baselines3's TD3 on `VisualTrackingEnv` (or `CapsTD3`, with CAPS' smoothness
terms in the actor loss, where td3.caps_* ask for them), with the paper's three stages mapped
onto SB3's own mechanisms:

    stage 1  random actions     steps [0, random_steps)          SB3 learning_starts
             (or, td3.warmup pd, the PD baseline with noise: `vtd3.rl.pd_guided`)
    stage 2  policy + noise     next noise_steps                 `StagedGaussianNoise`
    stage 3  pure policy        next policy_steps                the same noise, now zero
             (td3.pd_share: on that share of the steps of stages 2 and 3, PD's command flies)

Updates: every `train_freq` (UPDATE_INTERVAL = 50) steps, `gradient_steps` minibatches (SB3
train_freq / gradient_steps); SB3 starts them after learning_starts. Actor and both critics are
2 x 64 ReLU MLPs; the actor's tanh output in [-1, 1] is scaled by the env to +-Max_action (or,
with td3.action increment, to the change of the last command, and with residual, to a
correction of the PD baseline's command: `command_from_action`).
`VecCheckNan` stops training on a NaN or inf in an observation, reward or action.

What the actor and the critics see is the paper's state (s1, s2), optionally with the previous
command, the previous state, PD's command for the state and a leaky integral of the state
appended (td3.observe_*), one frame that `Observed` builds with `control.observation.Observer`,
and the last few of those stacked (SB3 VecFrameStack, td3.frame_stack); `TD3Controller` builds
the same vector in rollouts with the same `Observer`. With td3.privileged_critic the critics
also see the truth the simulator knows (`VecPrivileged` appends it after the stacked frames) and
the actor's view drops it (`control.asymmetric.AsymmetricTD3Policy`), so the actor's inputs, and
every rollout's, are the same box-only vector.

SB3's logger records each update round's actor and critic losses (`Training.progress`,
progress.csv beside training.csv). A tqdm bar over the steps (`StepBar`) shows the training's
progress in the job's log: SB3's own bar is rich's, which draws only its last state into a file
that is not a terminal, so `tail -f` of a job's log would show nothing until the end.

Training runs on the job's torch device (vtd3.device). The networks are 2 x 64 MLPs with
minibatches of 64, where a GPU spends more time launching kernels and copying each batch from the
replay buffer (kept in host memory) than computing: SB3 on a GPU is usually slower than on a CPU
for networks this small. Not measured: no GPU was available to this project.

`vtd3.control.td3.TD3Controller` flies a saved policy deterministically in rollouts.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
import pandas as pd
import torch
from stable_baselines3 import TD3
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import KVWriter, Logger, filter_excluded_keys
from stable_baselines3.common.noise import ActionNoise
from stable_baselines3.common.vec_env import DummyVecEnv, VecCheckNan, VecEnv, VecFrameStack
from tqdm import tqdm

from vtd3.config import Config, TD3Params
from vtd3.control.asymmetric import AsymmetricTD3Policy
from vtd3.control.caps import CapsTD3
from vtd3.control.observation import (
    Observer,
    base_command_dims,
    observation_size,
    observed_state_dims,
)
from vtd3.jobs import atomic_path
from vtd3.perception.base import PerceptionFactory
from vtd3.rl.env import VisualTrackingEnv
from vtd3.rl.pd_guided import PDDemonstrator, PDGuidedCapsTD3, PDGuidedTD3
from vtd3.rl.privileged import VecPrivileged
from vtd3.rl.reward import TERMS

LOG_COLUMNS = ["step", "stage", "episode", "reward", *TERMS, "s1", "s2", "action_vx",
               "action_vy", "detected"]
QUALITY_WINDOW = 200  # the quality bar is taken over the last 200 training steps


class NonFiniteTrainingError(RuntimeError):
    """Training met a NaN or inf in an observation, reward or action and stopped."""


def stage_of(step: int, params: TD3Params) -> int:
    """1, 2 or 3: the training stage of Section 4.2.1 that the 0-based `step` belongs to."""
    if step < params.random_steps:
        return 1
    if step < params.random_steps + params.noise_steps:
        return 2
    return 3


class StagedGaussianNoise(ActionNoise):
    """The paper's exploration noise: N(0, sigma_k) with sigma_k = sigma * decay^k on the k-th
    step of stage 2, zero in stage 3 and in stage 1, whose actions are random; sigma in stage 1
    where PD flies it (td3.warmup pd), so that its demonstrations vary around PD's commands.

    SB3 calls the noise once per environment step from step 0 (it also adds it to the random
    actions of learning_starts), so the call count is the training step; `reset`, which SB3
    calls at every episode end, keeps the schedule, because the paper decays per step.
    """

    def __init__(self, params: TD3Params, dim: int, rng: np.random.Generator) -> None:
        super().__init__()
        self.start = params.random_steps
        self.stop = params.random_steps + params.noise_steps
        self.sigma, self.decay = params.noise_sigma, params.noise_decay
        self.warmup_sigma = params.noise_sigma if params.warmup == "pd" else 0.0
        self.dim, self.rng = dim, rng
        self.calls = 0

    def std(self, step: int) -> float:
        """The noise std on training step `step`."""
        if step < self.start:
            return self.warmup_sigma
        if step < self.stop:
            return self.sigma * self.decay ** (step - self.start)
        return 0.0

    def __call__(self) -> np.ndarray:
        std = self.std(self.calls)
        self.calls += 1
        if std == 0.0:
            return np.zeros(self.dim, dtype=np.float32)
        return self.rng.normal(0.0, std, self.dim).astype(np.float32)

    def reset(self) -> None:
        """Episode ends do not restart the per-step decay."""


class Observed(gym.Wrapper):
    """The training env's observation as the actor sees it: the frame `Observer` builds from
    the states the env returns, the commands it flew (not the actions: they differ where the
    action is a change or a correction) and its residual base for each state (info `base`).

    The history restarts at every reset, where the drone hovers (no command yet); a step that
    loses the car ends the episode with the last frame and the command just flown.
    """

    def __init__(self, env: gym.Env, cfg: Config) -> None:
        super().__init__(env)
        self.observer = Observer(cfg.td3, cfg.sim.max_speed, cfg.sim.control_period_s)
        self.observation_space = gym.spaces.Box(*self.observer.bounds, dtype=np.float32)

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        state, info = self.env.reset(**kwargs)
        self.observer.restart()
        return self.observer.see(state, np.zeros(2), info["base"]), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        state, reward, terminated, truncated, info = self.env.step(action)
        if info["detected"]:
            frame = self.observer.see(state, info["command"], info["base"])
        else:
            frame = self.observer.unseen(info["command"])
        return frame, reward, terminated, truncated, info


def make_training_env(cfg: Config, perception: PerceptionFactory) -> VecEnv:
    """The training env as the agent sees it: the observed frame, stacked, the critics'
    privileged block after it where td3.privileged_critic asks for it, NaN-checked."""

    def make() -> gym.Env:
        env = VisualTrackingEnv(cfg, perception)
        if cfg.td3.warmup == "pd" or cfg.td3.pd_share > 0:
            env = PDDemonstrator(env, cfg)
        return Observed(env, cfg)

    vec = DummyVecEnv([make])
    stacked = VecFrameStack(vec, cfg.td3.frame_stack)
    # SB3 repeats each bound of a frame in place (np.repeat), but lays the frames end to end:
    # the stacked bounds are the frame's, tiled.
    frame = vec.observation_space
    stacked.observation_space = gym.spaces.Box(np.tile(frame.low, cfg.td3.frame_stack),
                                               np.tile(frame.high, cfg.td3.frame_stack),
                                               dtype=np.float32)
    seen = VecPrivileged(stacked) if cfg.td3.privileged_critic else stacked
    return VecCheckNan(seen, raise_exception=True)


class TrainingLog(BaseCallback):
    """One row of `LOG_COLUMNS` per training step, from the env's info (training.csv)."""

    def __init__(self, params: TD3Params) -> None:
        super().__init__()
        self.params = params
        self.rows: list[list[Any]] = []
        self.episode = 0

    def _on_step(self) -> bool:
        info = self.locals["infos"][0]
        step = self.num_timesteps - 1
        command = info["command"]
        self.rows.append([
            step, stage_of(step, self.params), self.episode, float(self.locals["rewards"][0]),
            *(info[term] for term in TERMS), info["s1"], info["s2"],
            float(command[0]), float(command[1]), info["detected"],
        ])
        if self.locals["dones"][0]:
            self.episode += 1
        return True

    def table(self) -> pd.DataFrame:
        return pd.DataFrame(self.rows, columns=LOG_COLUMNS)


class _Rows(KVWriter):
    """An SB3 logger output that keeps every dump as a row, for progress.csv: what SB3's CSV
    output writes, kept in memory so that the job writes the file atomically with the rest."""

    def __init__(self) -> None:
        self.rows: list[dict[str, Any]] = []

    def write(self, key_values: dict[str, Any], key_excluded: dict[str, tuple[str, ...]],
              step: int = 0) -> None:
        self.rows.append(dict(filter_excluded_keys(key_values, key_excluded, "csv")))

    def table(self) -> pd.DataFrame:
        table = pd.DataFrame(self.rows)
        return table[sorted(table.columns)]


class _DumpUpdates(BaseCallback):
    """Dump SB3's logger once after every update round (`train_freq` steps, `gradient_steps`
    minibatches), with the step and episode it came after: a row of that round's mean actor
    and critic losses. SB3 dumps at episode ends only (`log_interval`), where a row would hold
    the last of several rounds, or none. It reads the model and writes the logger, and touches
    no random stream."""

    def __init__(self) -> None:
        super().__init__()
        self.updates = 0

    def _dump(self) -> None:
        if self.model._n_updates == self.updates:
            return
        self.updates = self.model._n_updates
        self.logger.record("time/total_timesteps", self.num_timesteps)
        self.logger.record("time/episodes", self.model._episode_num)
        self.logger.dump(self.num_timesteps)

    def _on_rollout_start(self) -> None:
        self._dump()

    def _on_step(self) -> bool:
        return True

    def _on_training_end(self) -> None:
        self._dump()


def build_model(cfg: Config, env: VecEnv, seed: int,
                caps_sigma: tuple[float, float] | None = None, device: str = "cpu") -> TD3:
    """SB3 TD3 with the paper's Table 2 (and SB3's TD3 defaults where the paper says nothing) on
    torch `device`; `CapsTD3` when a CAPS weight is set, with `caps_sigma` the std of its noise
    on (s1, s2); either with the PD baseline in the behaviour policy where td3.warmup is pd or
    td3.pd_share is set; with td3.privileged_critic an actor that sees the leading
    `observation_size` entries alone."""
    p = cfg.td3
    noise_seed, share_seed = np.random.SeedSequence(seed).spawn(2)
    noise_rng = np.random.default_rng(noise_seed)
    caps = {}
    if p.caps_temporal > 0 or p.caps_spatial > 0:
        caps = {"caps_temporal": p.caps_temporal, "caps_spatial": p.caps_spatial,
                "caps_sigma": caps_sigma or (0.0, 0.0), "state_dims": observed_state_dims(p)}
        if p.caps_on == "command":
            caps["caps_on_command"] = (base_command_dims(p), p.max_residual)
    guided = p.warmup == "pd" or p.pd_share > 0
    algorithm = {(False, False): TD3, (True, False): CapsTD3, (False, True): PDGuidedTD3,
                 (True, True): PDGuidedCapsTD3}[(bool(caps), guided)]
    # torch's fused Adam: one kernel per tensor instead of a loop of small ops each, which on
    # networks this small is a share of every gradient step (docs/performance.md).
    policy = {"net_arch": list(p.net_arch), "activation_fn": torch.nn.ReLU,
              "optimizer_kwargs": {"fused": True}}
    if p.privileged_critic:
        policy["actor_dims"] = observation_size(p)
    model = algorithm(
        AsymmetricTD3Policy if p.privileged_critic else "MlpPolicy",
        env,
        learning_rate=p.learning_rate,
        buffer_size=p.buffer_size,
        learning_starts=p.random_steps,
        batch_size=p.batch_size,
        tau=p.tau,
        gamma=p.gamma,
        train_freq=(p.train_freq, "step"),
        gradient_steps=p.gradient_steps,
        action_noise=StagedGaussianNoise(p, 2, noise_rng),
        policy_delay=p.policy_delay,
        target_policy_noise=p.target_policy_noise,
        target_noise_clip=p.target_noise_clip,
        policy_kwargs=policy,
        seed=seed,
        device=device,
        **caps,
    )
    if guided:
        model.guide(p.warmup == "pd", p.pd_share, np.random.default_rng(share_seed))
    return model


@dataclass(frozen=True)
class Training:
    """A trained model, its per-step log (`LOG_COLUMNS`) and SB3's log of its update rounds
    (`progress`: SB3's keys, time/total_timesteps and time/episodes where the round came, and
    train/actor_loss, train/critic_loss, train/learning_rate, train/n_updates)."""

    model: TD3
    log: pd.DataFrame
    progress: pd.DataFrame

    def save(self, model_path: str | os.PathLike[str], csv_path: str | os.PathLike[str],
             progress_path: str | os.PathLike[str] | None = None) -> None:
        """Write model.zip, training.csv and, given its path, progress.csv, each atomically."""
        with atomic_path(model_path) as tmp:
            self.model.save(tmp)
        with atomic_path(csv_path) as tmp:
            self.log.to_csv(tmp, index=False)
        if progress_path is not None:
            with atomic_path(progress_path) as tmp:
                self.progress.to_csv(tmp, index=False)

    def summary(self, window: int = QUALITY_WINDOW) -> dict[str, float]:
        """The issue's quality numbers: mean |s1| and |s2| over the last `window` steps (steps
        that lost the car excluded, and counted), and the mean reward of each stage."""
        return training_summary(self.log, window)


def training_summary(log: pd.DataFrame, window: int = QUALITY_WINDOW) -> dict[str, float]:
    last = log.tail(window)
    out = {
        f"last{window}_abs_s1": float(last["s1"].abs().mean()),
        f"last{window}_abs_s2": float(last["s2"].abs().mean()),
        f"last{window}_lost": int((~last["detected"].astype(bool)).sum()),
        "lost": int((~log["detected"].astype(bool)).sum()),
        "episodes": int(log["episode"].nunique()),
    }
    for stage, rows in log.groupby("stage"):
        out[f"stage{stage}_mean_reward"] = float(rows["reward"].mean())
    return out


class StepBar(BaseCallback):
    """tqdm's bar over the training steps, refreshed into the job's log as it goes."""

    def __init__(self, total: int, enabled: bool) -> None:
        super().__init__()
        self.bar = tqdm(total=total, desc="train td3", disable=not enabled, leave=False)

    def _on_step(self) -> bool:
        self.bar.update(1)
        return True

    def _on_training_end(self) -> None:
        self.bar.close()


def train_td3(cfg: Config, perception: PerceptionFactory, seed: int, threads: int = 1,
              progress: bool = True, caps_sigma: tuple[float, float] | None = None,
              device: str = "cpu") -> Training:
    """Train TD3 for the three stages of `cfg.td3` with one seed on torch `device` and `threads`
    CPU threads, with a progress bar where `progress`; returns the model, the per-step
    training log and SB3's log of the update rounds. `caps_sigma` is the std of the spatial CAPS
    noise on (s1, s2) where td3.caps_sigma leaves it to the box-noise model. Raises
    NonFiniteTrainingError on a NaN or inf from the env."""
    torch.set_num_threads(threads)
    env = make_training_env(cfg, perception)
    model = build_model(cfg, env, seed, cfg.td3.caps_sigma or caps_sigma, device)
    # SB3's default logger would make a /tmp/SB3-<date> folder every run; this one keeps rows.
    rows = _Rows()
    model.set_logger(Logger(folder=None, output_formats=[rows]))
    log = TrainingLog(cfg.td3)
    total = cfg.td3.total_steps
    try:
        model.learn(total_timesteps=total, callback=[log, _DumpUpdates(), StepBar(total, progress)],
                    log_interval=None)
    except ValueError as err:
        if "found nan" not in str(err) and "found inf" not in str(err):
            raise
        raise NonFiniteTrainingError(
            f"training stopped after {model.num_timesteps} of {total} steps (seed {seed}): the "
            f"environment produced a non-finite value: {' '.join(str(err).split())}"
        ) from err
    finally:
        env.close()
    return Training(model, log.table(), rows.table())
