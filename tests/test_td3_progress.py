"""SB3's logger and the progress bar in the TD3 training: a row of losses per update round
(progress.csv), and neither the log nor the bar changes the training by a single bit."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from conftest import EXACT_BOXES_CAPS_SIGMA, config_with
from stable_baselines3.common.callbacks import BaseCallback

from vtd3.loop.evaluation import make_training_perception
from vtd3.rl import training

# 30 random steps, then an update of 4 minibatches every 10 steps: rounds after steps 40 to 80.
TD3 = {"random_steps": 30, "noise_steps": 30, "policy_steps": 20, "train_freq": 10,
       "gradient_steps": 4, "batch_size": 8, "caps_sigma": EXACT_BOXES_CAPS_SIGMA}
COLUMNS = ["time/episodes", "time/total_timesteps", "train/actor_loss", "train/critic_loss",
           "train/learning_rate", "train/n_updates"]


def train(**kwargs) -> training.Training:
    cfg = config_with(env={"box_noise": "none", "relocate_steps": 25}, td3=TD3)
    return training.train_td3(cfg, make_training_perception(cfg, {}, 4), 4, **kwargs)


class _NoDump(BaseCallback):
    """The training as it was without SB3's log: nothing is ever dumped."""

    def _on_step(self) -> bool:
        return True


@pytest.fixture(scope="module")
def logged() -> training.Training:
    return train(progress=True)


def test_a_row_of_losses_per_update_round(logged, tmp_path):
    table = logged.progress
    assert list(table.columns) == COLUMNS
    assert table["time/total_timesteps"].tolist() == [40, 50, 60, 70, 80]
    assert table["train/n_updates"].tolist() == [4, 8, 12, 16, 20]
    assert np.isfinite(table[["train/actor_loss", "train/critic_loss"]].to_numpy()).all()
    assert (table["train/critic_loss"] >= 0).all()
    assert (table["train/learning_rate"] == config_with().td3.learning_rate).all()
    assert table["time/episodes"].is_monotonic_increasing
    paths = [tmp_path / name for name in ("model.zip", "training.csv", "progress.csv")]
    logged.save(*paths)
    pd.testing.assert_frame_equal(pd.read_csv(paths[2]), table)


def test_the_log_and_the_bar_change_nothing(logged, monkeypatch):
    monkeypatch.setattr(training, "_DumpUpdates", _NoDump)
    quiet = train(progress=False)
    assert quiet.progress.empty
    pd.testing.assert_frame_equal(quiet.log, logged.log, check_exact=True)
    ours, theirs = logged.model.policy.state_dict(), quiet.model.policy.state_dict()
    assert ours.keys() == theirs.keys()
    for key in ours:
        assert ours[key].equal(theirs[key]), key
