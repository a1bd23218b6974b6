"""The config a TD3 controller trains and flies with: the study's own for `td3`, the paper's
recipe for `td3_paper`.

The paper's TD3 stands beside the study's in every table, so both must come from one config:
`td3_paper` takes the td3, reward and env sections of `td3_paper.recipe` (config/paper.yaml,
where the paper's values live, and nowhere else) over the schema's defaults, and everything
else (the seeds, the camera, the detector and tracker in the loop, the physics) from the study.
A section the recipe does not name is the schema's default, never the study's choice, so no
study choice leaks into the paper's recipe.
"""

from __future__ import annotations

from pathlib import Path

from vtd3.config.declared import redeclare
from vtd3.config.errors import ConfigError
from vtd3.config.model import Config, load_config, read_yaml

TD3_CONTROLLERS = ("td3", "td3_paper")
RECIPE_SECTIONS = ("td3", "reward", "env")


def recipe_config(cfg: Config, controller: str, root: str | Path = ".") -> Config:
    """The config `controller` trains and flies with; `root` is the directory the recipe's
    path is relative to (the workflow's). A job's declared config (declared.py) gives a recipe
    config under the same declaration."""
    if controller == "td3":
        return cfg
    if controller != "td3_paper":
        raise ValueError(f"{controller!r} is no TD3 controller; expected one of "
                         f"{', '.join(TD3_CONTROLLERS)}")
    path = Path(root) / cfg.td3_paper.recipe
    if not path.is_file():
        raise ConfigError(f"td3_paper.recipe: {path} does not exist")
    recipe = read_yaml(path)
    raw = {key: value for key, value in cfg.raw.items() if key not in RECIPE_SECTIONS}
    raw.update({key: recipe.get(key, {}) for key in RECIPE_SECTIONS})
    try:
        return redeclare(cfg, load_config(raw))
    except ConfigError as err:
        raise ConfigError(f"td3_paper.recipe {path}: {err}") from err
