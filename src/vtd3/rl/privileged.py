"""The training observation of td3.privileged_critic: the actor's stacked frames, then the truth
the critics see (`control.asymmetric`), taken from the env's info.

A vector-env wrapper on top of the frame stack, so the block is appended once, after the stacked
frames, where `AsymmetricTD3Policy`'s actor view stops. SB3's replay buffer keeps each
transition's successor as the observation the step returned, or on an episode end as the info's
`terminal_observation`: that one gets the truth of the terminal step (its info), the next
episode's first observation the truth of its reset.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnv, VecEnvWrapper
from stable_baselines3.common.vec_env.base_vec_env import VecEnvStepReturn

from vtd3.control.asymmetric import PRIVILEGED_HIGH, PRIVILEGED_LOW


class VecPrivileged(VecEnvWrapper):
    """`venv`'s observation with the critics' privileged block (info `privileged`) after it."""

    def __init__(self, venv: VecEnv) -> None:
        inner = venv.observation_space
        space = gym.spaces.Box(np.concatenate([inner.low, PRIVILEGED_LOW]),
                               np.concatenate([inner.high, PRIVILEGED_HIGH]), dtype=np.float32)
        super().__init__(venv, observation_space=space)

    def reset(self) -> np.ndarray:
        observation = self.venv.reset()
        return self._with(observation, [info["privileged"] for info in self._reset_infos()])

    def step_wait(self) -> VecEnvStepReturn:
        observation, rewards, dones, infos = self.venv.step_wait()
        truths = []
        for i, info in enumerate(infos):
            if dones[i]:
                info["terminal_observation"] = np.concatenate(
                    [info["terminal_observation"], info["privileged"]]).astype(np.float32)
                truths.append(self._reset_infos()[i]["privileged"])
            else:
                truths.append(info["privileged"])
        return self._with(observation, truths), rewards, dones, infos

    def _reset_infos(self) -> list[dict]:
        """The infos of the inner envs' last resets (DummyVecEnv's, under the frame stack)."""
        return self.venv.unwrapped.reset_infos

    @staticmethod
    def _with(observation: np.ndarray, truths: list[np.ndarray]) -> np.ndarray:
        return np.concatenate([observation, np.stack(truths)], axis=1).astype(np.float32)
