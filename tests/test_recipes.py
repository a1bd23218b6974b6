"""The config each TD3 controller trains and flies with (config/recipes.py): the study's own for
td3, config/paper.yaml's td3, reward and env over the schema's defaults for td3_paper."""

from __future__ import annotations

import pytest
from conftest import ROOT, config_with

from vtd3.config import ConfigError, recipe_config


def test_td3_is_the_study_itself(cfg):
    assert recipe_config(cfg, "td3", ROOT) is cfg


def test_td3_paper_trains_table_2_on_rendered_frames_with_the_papers_reward(cfg):
    paper = recipe_config(cfg, "td3_paper", ROOT)
    td3 = paper.td3
    assert (td3.random_steps, td3.noise_steps, td3.policy_steps) == (1000, 500, 500)
    assert (td3.gradient_steps, td3.action, td3.observe_command) == (500, "absolute", False)
    assert (td3.caps_temporal, td3.caps_spatial, td3.frame_stack) == (0.0, 0.0, 1)
    assert (paper.reward.form, paper.reward.weights) == ("paper", (100.0, 0.1, 0.2))
    assert (paper.env.box, paper.env.moving_fraction) == ("perception", 0.0)
    # The study's TD3 is another recipe; the loop it flies in is the same.
    assert (cfg.td3.action, cfg.env.box) == ("residual", "projected")
    for section in ("seeds", "camera", "detector", "tracker", "sim", "pd", "perception"):
        assert getattr(paper, section) == getattr(cfg, section), section


def test_a_key_the_recipe_does_not_name_is_the_schemas_default_not_the_studys():
    study = config_with(td3={"max_increment": 0.1}, reward={"far_state": 2.0})
    paper = recipe_config(study, "td3_paper", ROOT)
    assert (study.td3.max_increment, paper.td3.max_increment) == (0.1, 0.25)
    assert (study.reward.far_state, paper.reward.far_state) == (2.0, 1.5)


def test_a_missing_or_bad_recipe_is_named(tmp_path):
    with pytest.raises(ConfigError, match="td3_paper.recipe: .*none.yaml does not exist"):
        recipe_config(config_with(td3_paper={"recipe": "none.yaml"}), "td3_paper", tmp_path)
    (tmp_path / "bad.yaml").write_text("reward:\n  weights: [1, 2]\n")
    with pytest.raises(ConfigError, match=r"td3_paper.recipe .*bad.yaml: .*weights"):
        recipe_config(config_with(td3_paper={"recipe": "bad.yaml"}), "td3_paper", tmp_path)
    with pytest.raises(ValueError, match="'pd' is no TD3 controller"):
        recipe_config(config_with(), "pd", tmp_path)
