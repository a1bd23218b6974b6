"""The config examples of the docs are configs the workflow accepts.

Every YAML overlay of README.md and config/README.md (an indented or fenced block, or an inline
`section: {...}`) and every `snakemake` command line's `--configfile` files and `--config` values
(in a block) are merged on config/config.yaml as the workflow merges
them (files in order, then `--config` read by Snakemake's own parser and `coerce`) and loaded
with the schema and every check, the TD3 recipes included. One overlay is also planned by
`snakemake -n --configfile`. The numbers the docs and the schema give for the ground are
ground.py's.
"""

from __future__ import annotations

import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml
from conftest import ROOT, copy_repo

from vtd3.config import ConfigError, load_config, merge, read_yaml, recipe_config
from vtd3.config import checks as config_checks
from vtd3.config.model import SCHEMA
from vtd3.config.overrides import coerce
from vtd3.config.recipes import TD3_CONTROLLERS
from vtd3.ground import GROUND_CENTRE, GROUND_HALF_SIZE

DOCS = ("README.md", "config/README.md")
SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
# The first word of a line of a shell example, not of a YAML one.
SHELL = ("snakemake", "python", "python3", "pip")
# An overlay's own name, from its first line: `# my.yaml: two seeds, ...`.
NAMED = re.compile(r"^#\s*([\w.-]+\.ya?ml)\b")


@dataclass(frozen=True)
class Snippet:
    doc: str
    line: int
    text: str

    @property
    def where(self) -> str:
        return f"{self.doc}:{self.line}"


def code_blocks(doc: str, text: str) -> list[Snippet]:
    """Markdown's code blocks: fenced (``` or ~~~), and indented by four spaces after a blank
    line, blank lines within them kept; each with the line it starts on."""
    blocks: list[Snippet] = []
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        fence = re.match(r"^\s*(```|~~~)", lines[i])
        if fence:
            end = next((j for j in range(i + 1, len(lines))
                        if lines[j].strip().startswith(fence.group(1))), len(lines))
            blocks.append(Snippet(doc, i + 2, "\n".join(lines[i + 1:end])))
            i = end + 1
        elif lines[i].startswith("    ") and (i == 0 or not lines[i - 1].strip()):
            end = i
            while end < len(lines) and (lines[end].startswith("    ") or not lines[end].strip()):
                end += 1
            while not lines[end - 1].strip():
                end -= 1
            blocks.append(Snippet(doc, i + 1, "\n".join(line[4:] for line in lines[i:end])))
            i = end
        else:
            i += 1
    return blocks


def paragraphs(block: Snippet) -> list[Snippet]:
    """A block's parts between blank lines: an overlay and the command that runs it."""
    parts, start, current = [], block.line, []
    for offset, line in enumerate([*block.text.splitlines(), ""]):
        if line.strip():
            current.append(line)
            continue
        if current:
            parts.append(Snippet(block.doc, start, "\n".join(current)))
        current, start = [], block.line + offset + 1
    return parts


def is_shell(part: Snippet) -> bool:
    first = next((line for line in part.text.splitlines() if not line.lstrip().startswith("#")),
                 "")
    return first.split(" ", 1)[0] in SHELL


def read_docs() -> dict[str, str]:
    return {doc: (ROOT / doc).read_text() for doc in DOCS}


def overlays(docs: dict[str, str]) -> list[Snippet]:
    """Every YAML mapping among the docs' code blocks and inline `section: {...}` spans."""
    found = []
    for doc, text in docs.items():
        for part in (p for block in code_blocks(doc, text) for p in paragraphs(block)):
            if not is_shell(part) and isinstance(_yaml(part.text), dict):
                found.append(part)
        for match in re.finditer(r"`([a-z_0-9]+: \{[^`]*\})`", text):
            found.append(Snippet(doc, text.count("\n", 0, match.start()) + 1, match.group(1)))
    return found


def commands(docs: dict[str, str]) -> list[tuple[Snippet, list[str]]]:
    """Every `snakemake` command line of the docs' code blocks (its continued lines joined), as
    arguments. An inline `--config ...` is left out: it is a part of the command its sentence
    tells."""
    found = []
    for doc, text in docs.items():
        for part in (p for block in code_blocks(doc, text) for p in paragraphs(block)):
            for offset, line in enumerate(re.sub(r"\\\n", " ", part.text).splitlines()):
                argv = shlex.split(line, comments=True)
                if argv and argv[0] == "snakemake":
                    found.append((Snippet(doc, part.line + offset, line), argv))
    return found


def _yaml(text: str) -> Any:
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return None


def option_values(argv: list[str], *names: str) -> list[str]:
    """The values after each of the options `names` (up to the next option)."""
    values, taking = [], False
    for arg in argv[1:]:
        if arg.startswith("-"):
            taking = arg in names
        elif taking:
            values.append(arg)
    return values


def check(raw: dict[str, Any]) -> None:
    """Load as the workflow does before any job: the schema, the checks, each TD3's recipe."""
    cfg = load_config(raw)
    for controller in cfg.controllers:
        if controller in TD3_CONTROLLERS:
            recipe_config(cfg, controller, ROOT)


def refusal(raw: dict[str, Any]) -> str | None:
    """Why the workflow would refuse `raw`; None where it accepts it."""
    try:
        check(raw)
    except ConfigError as err:
        return str(err)
    return None


def study() -> dict[str, Any]:
    return read_yaml(ROOT / "config" / "config.yaml")


def named_overlays(docs: dict[str, str]) -> dict[str, Snippet]:
    named = {}
    for snippet in overlays(docs):
        found = NAMED.match(snippet.text)
        if found:
            named[found.group(1)] = snippet
    return named


DOCS_TEXT = read_docs()
OVERLAYS = overlays(DOCS_TEXT)
COMMANDS = commands(DOCS_TEXT)


def test_the_docs_have_overlays_and_commands():
    # The parse found what the docs hold, not nothing.
    assert len(OVERLAYS) >= 3, OVERLAYS
    assert {"my.yaml"} <= set(named_overlays(DOCS_TEXT))
    assert any("zigzag" in s.text for s in OVERLAYS)
    with_config = [argv for _, argv in COMMANDS if "--config" in argv]
    assert len(with_config) >= 3, COMMANDS
    assert any("--configfile" in argv for _, argv in COMMANDS)


@pytest.mark.parametrize("snippet", OVERLAYS, ids=[s.where for s in OVERLAYS])
def test_each_overlay_is_a_valid_config(snippet, monkeypatch):
    monkeypatch.chdir(ROOT)  # the files a config names are relative to the repository
    overlay = yaml.safe_load(snippet.text)
    assert set(overlay) <= set(SCHEMA["properties"]), f"{snippet.where}: not a config overlay"
    message = refusal(merge(study(), overlay))
    assert message is None, f"{snippet.where}: {message}"


@pytest.mark.parametrize(("snippet", "argv"), COMMANDS, ids=[s.where for s, _ in COMMANDS])
def test_each_command_line_config_is_valid(snippet, argv, monkeypatch, tmp_path):
    from snakemake.cli import parse_config

    monkeypatch.chdir(ROOT)
    named = named_overlays(DOCS_TEXT)
    files = []
    for name in option_values(argv, "--configfile", "--configfiles"):
        if name in named:
            path = tmp_path / name
            path.write_text(named[name].text + "\n")
            files.append(path)
        else:
            assert (ROOT / name).is_file(), f"{snippet.where}: {name} is neither a file of the " \
                                            "repository nor an overlay of the docs"
            files.append(ROOT / name)
    values = parse_config(option_values(argv, "--config", "-C"))
    raw = merge(read_yaml(ROOT / "config" / "config.yaml", *files), coerce(values))
    message = refusal(raw)
    assert message is None, f"{snippet.where}: {message}"


# ----------------------------------------------------------------------------- a dry run


@pytest.fixture(scope="module")
def repo_copy(tmp_path_factory) -> Path:
    """The working tree as git sees it (conftest.copy_repo), without paper/results or any
    results: the dry run plans from a fresh clone's state."""
    work = copy_repo(tmp_path_factory.mktemp("docs"))
    return work


@pytest.mark.parametrize("snippet", OVERLAYS, ids=[s.where for s in OVERLAYS])
def test_each_overlay_dry_runs_against_the_study(snippet, repo_copy, tmp_path):
    """Each overlay through the workflow itself, on config/config.yaml; README's trajectory of
    one's own, with its wall, plans its rollouts and its bar figure."""
    overlay = tmp_path / "overlay.yaml"
    overlay.write_text(snippet.text + "\n")
    run = subprocess.run([SNAKEMAKE, "-n", "--configfile", "config/config.yaml", str(overlay)],
                         cwd=repo_copy, capture_output=True, text=True, timeout=180)
    out = run.stdout + run.stderr
    assert run.returncode == 0, f"{snippet.where}: {out[-3000:]}"
    if "zigzag" in snippet.text:
        assert "results/rollouts/zigzag/td3/seed0.csv" in out
        assert "results/figures/bars_zigzag.png" in out


# ----------------------------------------------------------------------------- the ground


def ground_numbers() -> dict[str, float]:
    (cx, cy), half = GROUND_CENTRE, GROUND_HALF_SIZE
    return {"x_low": cx - half, "x_high": cx + half, "y_low": cy - half, "y_high": cy + half,
            "cx": cx, "cy": cy, "size": 2 * half}


def test_the_schema_gives_the_ground_of_ground_py():
    text = SCHEMA["definitions"]["trajectory"]["properties"]["waypoints"]["description"]
    found = re.search(r"x in \[(\S+), (\S+)\], y in \[(\S+), (\S+)\] m \(src/vtd3/ground\.py: "
                      r"a (\S+) m x (\S+) m plane centred on \((\S+), (\S+)\)\)", text)
    assert found, text
    ground = ground_numbers()
    assert [float(v) for v in found.groups()] == [
        ground["x_low"], ground["x_high"], ground["y_low"], ground["y_high"], ground["size"],
        ground["size"], ground["cx"], ground["cy"]]
    speed = re.search(r"above (\S+) % of sim\.max_speed", text)
    assert speed and float(speed.group(1)) / 100 == config_checks.CAR_SPEED_FRACTION, text


def test_the_readme_gives_the_ground_of_ground_py():
    text = " ".join(DOCS_TEXT["README.md"].split())
    found = re.search(r"the (\S+) m x (\S+) m ground, x and y in \[(\S+), (\S+)\] m", text)
    assert found, "README.md no longer gives the ground's extent"
    ground = ground_numbers()
    assert ground["x_low"] == ground["y_low"] and ground["x_high"] == ground["y_high"]
    assert [float(v) for v in found.groups()] == [ground["size"], ground["size"],
                                                  ground["x_low"], ground["x_high"]]
