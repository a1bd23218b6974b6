"""`snakemake --config` overrides: strings read again by the schema's types (overrides.py), and
the workflow planning with them, its config what the override says and nothing else changed."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT

from vtd3.config import merge, read_yaml, validate
from vtd3.config.overrides import coerce

SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
SMOKE = ["--configfile", "config/smoke.yaml"]

# ----------------------------------------------------------------------------- coerce


@pytest.mark.parametrize(
    ("given", "expected"),
    [
        ({"seeds": ["0", "1"]}, {"seeds": [0, 1]}),
        ({"td3": {"policy_steps": "5"}}, {"td3": {"policy_steps": 5}}),
        ({"td3": {"learning_rate": "1e-3", "gamma": "0.95"}},  # YAML 1.1 reads 1e-3 as a string
         {"td3": {"learning_rate": 0.001, "gamma": 0.95}}),
        ({"td3": {"observe_command": "false", "net_arch": ["32", "32"]}},
         {"td3": {"observe_command": False, "net_arch": [32, 32]}}),
        ({"td3": {"net_arch": "[32, 32]"}}, {"td3": {"net_arch": [32, 32]}}),
        ({"td3": {"caps_sigma": "null"}}, {"td3": {"caps_sigma": None}}),  # oneOf: null
        ({"td3": {"caps_sigma": ["0.01", "0.03"]}}, {"td3": {"caps_sigma": [0.01, 0.03]}}),
        ({"pd": {"kp": ["20", "25.5"]}}, {"pd": {"kp": [20, 25.5]}}),  # through a $ref
        ({"detector": {"weights": "null"}}, {"detector": {"weights": None}}),
        ({"report": {"videos": "null"}}, {"report": {"videos": None}}),
        ({"trajectories": {"zig": {"waypoints": [["30", "100"], ["50", "120"]],
                                   "walls": [{"x": "40", "y": "95.5"}]}}},
         {"trajectories": {"zig": {"waypoints": [[30, 100], [50, 120]],
                                   "walls": [{"x": 40, "y": 95.5}]}}}),
    ],
    ids=["list", "nested", "exponent", "bool-and-list", "list-as-one-string", "oneof-null",
         "oneof-pair", "ref", "nullable-string", "nullable-array", "free-named"],
)
def test_strings_become_the_schemas_types(given, expected):
    assert coerce(given) == expected


@pytest.mark.parametrize(
    "given",
    [
        {"device": "cuda:0", "perception": "yolo", "detector": {"weights": "coco.pt"}},
        {"evaluate": ["square", "triangular"], "report": {"videos": ["square"]}},
        {"sim": {"max_speed": 6, "physics_hz": 240}, "td3": {"observe_command": True}},
    ],
    ids=["strings-stay-strings", "string-lists", "typed-values"],
)
def test_values_of_a_type_the_schema_takes_are_left_alone(given):
    assert coerce(given) == given


def test_an_integer_for_a_number_stays_an_integer():
    assert type(coerce({"sim": {"max_speed": 6}})["sim"]["max_speed"]) is int


@pytest.mark.parametrize(
    ("given", "expected"),
    [
        ({"seeds": ["0", "x"]}, {"seeds": [0, "x"]}),
        ({"sim": {"physics_hz": "fast"}}, None),
        ({"sim": {"physics_hz": "240.5"}}, None),  # a number, but no integer
        ({"td3": {"net_arch": "[32,"}}, None),  # no YAML
        ({"td3": {"caps_sigma": "x"}}, None),  # neither null nor a pair
        ({"px4": {"MPC_XY_VEL_P": "1.0"}}, None),  # a key the schema does not know
    ],
    ids=["word-in-list", "word", "float-for-integer", "broken-yaml", "no-alternative", "unknown"],
)
def test_what_cannot_be_read_stays_for_validation_to_name(given, expected):
    assert coerce(given) == (expected or given)


def test_coerce_leaves_its_input_unchanged():
    given = {"td3": {"policy_steps": "5"}}
    coerce(given)
    assert given == {"td3": {"policy_steps": "5"}}


def test_the_study_configs_are_left_as_they_are():
    for files in (["config.yaml"], ["config.yaml", "smoke.yaml"], ["config.yaml", "paper.yaml"]):
        raw = validate(read_yaml(*(ROOT / "config" / f for f in files)))
        assert coerce(raw) == raw


# ----------------------------------------------------------------------------- snakemake


@pytest.fixture(scope="module")
def repo_copy(tmp_path_factory) -> Path:
    """The working tree as git sees it, without results, tests or research, and a Snakefile that
    runs the workflow's and writes the config it validated to config.json."""
    work = tmp_path_factory.mktemp("wf")
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT,
                           capture_output=True, check=True).stdout.decode().split("\0")
    for name in filter(None, files):
        if name.startswith(("paper/results/", "tests/", "benchmarks/", "research/", "results/")):
            continue
        if (ROOT / name).is_file():
            (work / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, work / name)
    (work / "probe.smk").write_text(
        'include: "Snakefile"\n\n\n'
        'import json\n\n'
        'with open("config.json", "w") as fh:\n'
        '    json.dump(config, fh)\n'
    )
    return work


def plan(work: Path, *override: str) -> tuple[int, str, dict | None]:
    """`snakemake -n` of the smoke overlay with `--config override...`: return code, output and
    the config the workflow validated (None where it stopped first)."""
    (work / "config.json").unlink(missing_ok=True)
    run = subprocess.run(
        [SNAKEMAKE, "-n", "--quiet", "--snakefile", "probe.smk", *SMOKE, "--config", *override],
        cwd=work, capture_output=True, text=True, timeout=120,
    )
    written = work / "config.json"
    return (run.returncode, run.stderr + run.stdout,
            json.loads(written.read_text()) if written.exists() else None)


def smoke_with(overlay: dict) -> dict:
    """What the workflow's config must be: config.yaml, smoke.yaml, the overlay, validated."""
    raw = read_yaml(ROOT / "config" / "config.yaml", ROOT / "config" / "smoke.yaml")
    return validate(merge(raw, overlay))


def test_a_list_override_plans(repo_copy):
    code, out, config = plan(repo_copy, "seeds=[0,1]")
    assert code == 0, out[-2000:]
    assert config == smoke_with({"seeds": [0, 1]})


def test_a_bad_item_is_refused_naming_its_key(repo_copy):
    code, out, config = plan(repo_copy, "seeds=[0,x]")
    assert code != 0
    assert config is None
    assert "invalid config at 'seeds/1': 'x' is not of type 'integer'" in out, out[-2000:]


def test_a_nested_override_changes_that_key_alone(repo_copy):
    """Snakemake lays a mapping given to --config over the config files' section key by key, so
    td3's other keys (the smoke overlay's steps, config.yaml's residual action) stay."""
    code, out, config = plan(repo_copy, "td3={'policy_steps':5}")
    assert code == 0, out[-2000:]
    assert config["td3"]["policy_steps"] == 5
    assert (config["td3"]["random_steps"], config["td3"]["action"]) == (100, "residual")
    assert config == smoke_with({"td3": {"policy_steps": 5}})
