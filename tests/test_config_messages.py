"""What a user reads when a config is wrong: one line, naming the file and its line, or the key,
and for an unknown key the nearest known one.

- `UNKNOWN_KEYS`: overlays with a key the schema does not have, each refused by `load_config`
  with the message given (difflib's nearest key at that level);
- `read_config_file`: a missing file, a file that is not YAML (with the line), one that holds no
  mapping;
- `snakemake -n` in a copy of the repository: a bad key, a rule between keys and a missing recipe
  each stop with that one line and no traceback; a missing or unparsable `--configfile`, which
  Snakemake reads before the Snakefile runs, stops with Snakemake's own message (what
  config/README.md says), and `python -m vtd3.config` names the file and the line.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import ROOT, copy_repo

from vtd3.config import ConfigError, load_config, merge, read_yaml
from vtd3.config.__main__ import main as check_main
from vtd3.config.model import read_config_file

SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
TIMEOUT_S = 120

# (id, overlay merged on config/config.yaml, the whole message).
UNKNOWN_KEYS: list[tuple[str, str, str]] = [
    ("top-level-typo", "seed: [0]",
     "invalid config at '<top level>': Additional properties are not allowed ('seed' was "
     "unexpected); did you mean `seeds`?"),
    ("section-typo", "td3: {polcy_steps: 10}",
     "invalid config at 'td3': Additional properties are not allowed ('polcy_steps' was "
     "unexpected); did you mean `policy_steps`?"),
    ("px4-name-typo", "px4: {MPC_XY_VEL_P: 1.0}",
     "invalid config at 'px4': Additional properties are not allowed ('MPC_XY_VEL_P' was "
     "unexpected); did you mean `MPC_XY_VEL_P_ACC`?"),
    ("wall-typo", "trajectories: {square_wave: {walls: [{x: 55, y: 95, widht: 8}]}}",
     "invalid config at 'trajectories/square_wave/walls/0': Additional properties are not "
     "allowed ('widht' was unexpected); did you mean `width`?"),
    ("nothing-near", "zzzz: 1",
     "invalid config at '<top level>': Additional properties are not allowed ('zzzz' was "
     "unexpected); no known key is like it (config/schema.yaml lists them)"),
    ("two-keys", "td3: {polcy_steps: 1, batch: 3}",
     "invalid config at 'td3': Additional properties are not allowed ('batch', 'polcy_steps' "
     "were unexpected); did you mean `batch_size` for 'batch' and `policy_steps` for "
     "'polcy_steps'?"),
]


@pytest.fixture(scope="module")
def study() -> dict:
    return read_yaml(ROOT / "config" / "config.yaml")


@pytest.mark.parametrize(("overlay", "message"), [row[1:] for row in UNKNOWN_KEYS],
                         ids=[row[0] for row in UNKNOWN_KEYS])
def test_an_unknown_key_names_the_nearest_known_one(study, overlay, message):
    with pytest.raises(ConfigError) as err:
        load_config(merge(study, yaml.safe_load(overlay)))
    assert str(err.value) == message


# ----------------------------------------------------------------------------- config files

# (id, file text, the message after "invalid config file 'FILE'").
BAD_FILES: list[tuple[str, str, str]] = [
    ("unclosed-list", "seeds: [0, 1\ntd3: {policy_steps: 5}\n",
     ", line 2: not valid YAML: expected ',' or ']', but got ':' (while parsing a flow sequence "
     "from line 1)"),
    ("bad-indent", "td3:\n  policy_steps: 5\n bad: 1\n",
     ", line 3: not valid YAML: expected <block end>, but found '<block mapping start>' (while "
     "parsing a block mapping from line 1)"),
    ("tab", "seeds:\n\t- 1\n",
     ", line 2: not valid YAML: found character '\\t' that cannot start any token (while "
     "scanning for the next token)"),
    ("a-list", "- seeds\n", ": it holds a list, not a mapping of keys (key: value lines)"),
]


@pytest.mark.parametrize(("text", "message"), [row[1:] for row in BAD_FILES],
                         ids=[row[0] for row in BAD_FILES])
def test_a_bad_file_is_named_with_its_line(tmp_path, text, message):
    path = tmp_path / "mine.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as err:
        read_yaml(ROOT / "config" / "config.yaml", path)
    assert str(err.value) == f"invalid config file '{path}'{message}"
    assert "\n" not in str(err.value)


def test_a_missing_file_is_named(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError) as err:
        read_yaml("nope.yaml")
    assert str(err.value) == (f"invalid config file 'nope.yaml': it does not exist (relative "
                              f"paths start at {tmp_path})")


def test_an_empty_file_changes_nothing(tmp_path):
    (tmp_path / "empty.yaml").write_text("# nothing yet\n")
    assert read_config_file(tmp_path / "empty.yaml") == {}


def test_the_check_prints_one_line(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(ROOT)
    assert check_main(["config/smoke.yaml"]) == 0
    out = capsys.readouterr().out
    assert out.startswith("valid: config/config.yaml + config/smoke.yaml (seeds 0;"), out
    bad = tmp_path / "bad.yaml"
    for text, message in (("seeds: [0, 1\n", f"invalid config file '{bad}', line 2: "),
                          ("td3: {polcy_steps: 10}\n", "did you mean `policy_steps`?")):
        bad.write_text(text)
        assert check_main([str(bad)]) == 1
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1, err
    assert check_main([str(tmp_path / "nope.yaml")]) == 1
    assert "nope.yaml': it does not exist" in capsys.readouterr().err


# ----------------------------------------------------------------------------- snakemake


@pytest.fixture(scope="module")
def repo_copy(tmp_path_factory) -> Path:
    """The working tree as git sees it (conftest.copy_repo), without paper/results or any
    results, so that nothing lands in the user's results/."""
    work = copy_repo(tmp_path_factory.mktemp("wf"))
    return work


def dry_run(work: Path, *args: str) -> tuple[int, list[str]]:
    """`snakemake -n ARGS`: its return code and the lines it printed, less Snakemake's notes on
    the profile and the config files it read."""
    run = subprocess.run([SNAKEMAKE, "-n", *args], cwd=work, capture_output=True, text=True,
                         timeout=TIMEOUT_S)
    notes = ("Using workflow specific profile", "Config file config/config.yaml is extended")
    lines = [line for line in (run.stderr + run.stdout).splitlines()
             if line.strip() and not line.startswith(notes)]
    return run.returncode, lines


# (id, overlay file text, the one line the dry run prints).
ONE_LINE_ERRORS: list[tuple[str, str, str]] = [
    ("unknown-key", "seed: [0]\n", UNKNOWN_KEYS[0][2]),
    ("rule-between-keys", "vehicle: {accel_s: 9}\n",
     "invalid config at 'vehicle/accel_s': 9 leaves no constant-speed phase in a 16.5 s segment "
     "(needs 2*accel_s < segment_s)"),
    ("missing-recipe", "td3_paper: {recipe: config/nope.yaml}\n",
     "td3_paper.recipe: {work}/config/nope.yaml does not exist"),
]


@pytest.mark.parametrize(("text", "message"), [row[1:] for row in ONE_LINE_ERRORS],
                         ids=[row[0] for row in ONE_LINE_ERRORS])
def test_snakemake_stops_with_the_one_line(repo_copy, text, message):
    (repo_copy / "mine.yaml").write_text(text)
    code, lines = dry_run(repo_copy, "--configfile", "mine.yaml")
    assert code != 0
    assert lines == [message.format(work=repo_copy)], lines


def test_a_config_override_names_the_nearest_key(repo_copy):
    code, lines = dry_run(repo_copy, "--config", "td3={polcy_steps: 5}")
    assert code != 0
    assert lines == [UNKNOWN_KEYS[1][2]], lines


def test_a_missing_configfile_stops_snakemake_naming_it(repo_copy):
    # Snakemake 9.27 opens the file before the Snakefile runs, outside the `try` that would turn
    # its FileNotFoundError into "Config file nope.yaml not found.": a traceback, whose last line
    # names the file.
    code, lines = dry_run(repo_copy, "--configfile", "nope.yaml")
    assert code != 0
    assert "nope.yaml" in lines[-1], lines
    assert not any(re.match(r"^(rule|Job stats)", line) for line in lines)


def test_a_configfile_that_is_not_yaml_stops_snakemake(repo_copy):
    # Snakemake's own message names neither the file nor the line (python -m vtd3.config does).
    (repo_copy / "mine.yaml").write_text(BAD_FILES[0][1])
    code, lines = dry_run(repo_copy, "--configfile", "mine.yaml")
    assert code != 0
    assert any("Config file is not valid JSON or YAML" in line for line in lines), lines
    assert not any(re.match(r"^(rule|Job stats)", line) for line in lines)
