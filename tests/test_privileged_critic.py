"""Critics that see the privileged state (td3.privileged_critic; asymmetric actor-critic).

Off, training is bit for bit what it was: a short training's weights hash to the digests pinned
here, on the study's recipe and on one with every observation option, stacking and the PD in
the behaviour policy."""

from __future__ import annotations

import hashlib

import pytest
import stable_baselines3
import torch
from conftest import config_with
from test_privileged import TINY

from vtd3.config import Config
from vtd3.loop.evaluation import make_training_perception
from vtd3.rl.training import train_td3

EVERY_OPTION = {"observe_previous_state": True, "observe_base_command": True,
                "observe_integral": 0.5, "frame_stack": 2, "caps_on": "command",
                "warmup": "pd", "pd_share": 0.3}
# Weights after training with the key off (seed 2), hashed by `weights_digest`; bit-exact
# floats, so pinned to the torch and stable-baselines3 that computed them (on an x86-64 CPU).
WEIGHTS = {
    "study": "4262293835eb4f8894694079f1da938b48da535d18503b1af70b032f7b8b718e",
    "every_option": "7a2503d6c4e9f34f1b2d16c424eb2ae04125ab5af9b1776afcf359c413f0d880",
}
PINNED_ON = ("2.14.1+cu130", "2.9.2")


def tiny_cfg(**td3: object) -> Config:
    """The study's recipe on exact projected boxes, trained for TINY's 40 steps."""
    return config_with(env={"box": "projected", "box_noise": "none", "relocate_steps": 15},
                       td3={**TINY, **td3})


def weights_digest(model) -> str:
    """SHA-256 over the policy's tensors (actor, critics and their targets), by name."""
    digest = hashlib.sha256()
    for name, tensor in sorted(model.policy.state_dict().items()):
        digest.update(name.encode())
        digest.update(tensor.detach().cpu().numpy().tobytes())
    return digest.hexdigest()


@pytest.mark.parametrize("recipe, td3", [("study", {}), ("every_option", EVERY_OPTION)])
def test_off_trains_the_same_weights_as_before(recipe, td3):
    if (torch.__version__, stable_baselines3.__version__) != PINNED_ON:
        pytest.skip(f"weights pinned on torch and stable-baselines3 {PINNED_ON}")
    cfg = tiny_cfg(**td3)
    training = train_td3(cfg, make_training_perception(cfg, {}, seed=0), seed=2, progress=False)
    assert weights_digest(training.model) == WEIGHTS[recipe]
