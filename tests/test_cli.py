"""What a user reads from the command line: every rule described by `snakemake --list-rules`, every
figure a target by its name, and a dry run without a `Shell command: None` line under each job.

The dry runs plan in a copy of the repository, with no results/, so that what they plan does not
depend on what the user's results/ already holds.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, copy_repo

SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
SMOKE = ("--configfile", "config/smoke.yaml")
TIMEOUT_S = 120
DESCRIBED_FRACTION = 0.8
# A line of `snakemake --list-rules`: the rule's name, then its docstring in parentheses.
LISTED = re.compile(r"^(?P<name>\w+)(?: \((?P<doc>.*)\))?$")


def snakemake(cwd: Path, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([SNAKEMAKE, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=TIMEOUT_S)


def listed_rules(*args: str) -> dict[str, str | None]:
    """Rule name -> its description (None where it has none), as `snakemake` lists them."""
    run = snakemake(ROOT, *args)
    assert run.returncode == 0, run.stderr[-2000:]
    rules = {}
    for line in run.stdout.splitlines():
        found = LISTED.match(line)
        assert found, f"not a rule line of {' '.join(args)}: {line!r}"
        rules[found["name"]] = found["doc"]
    return rules


@pytest.fixture(scope="module")
def rules() -> dict[str, str | None]:
    return listed_rules("--list-rules")


@pytest.fixture(scope="module")
def target_rules() -> dict[str, str | None]:
    return listed_rules("--list-target-rules")


def test_most_rules_have_a_description(rules):
    assert len(rules) >= 40, rules  # the parse found the list, not a line or two
    described = [name for name, doc in rules.items() if doc]
    fraction = len(described) / len(rules)
    missing = sorted(set(rules) - set(described))
    assert fraction >= DESCRIBED_FRACTION, f"{fraction:.0%} described; none: {missing}"


def test_each_description_is_one_short_line(rules):
    for name, doc in rules.items():
        if doc:
            assert "\n" not in doc and len(doc) <= 120, (name, doc)


def test_the_rules_that_use_another_rule_have_their_own_description(rules):
    # `use rule X as Y with:` takes a docstring of its own (Snakemake's parser, UseRule).
    assert rules["fig10_td3_paper_training"] != rules["fig10_td3_training"]
    assert rules["redraw_fig_bars"] and rules["redraw_fig_bars"] != rules["fig_bars"]


@pytest.fixture(scope="module")
def repo_copy(tmp_path_factory) -> Path:
    """The working tree as git sees it (conftest.copy_repo), without paper/results or any
    results: a fresh clone's state, which a dry run plans from scratch."""
    work = copy_repo(tmp_path_factory.mktemp("cli"))
    return work


def planned_jobs(text: str) -> dict[str, list[str]]:
    """Each output of every job a dry run plans -> its rule."""
    jobs: dict[str, list[str]] = {}
    for block in re.finditer(r"^(?:local)?rule (\w+):\n((?:    .*\n)*)", text, re.MULTILINE):
        outputs = re.search(r"^    output: (.*)$", block.group(2), re.MULTILINE)
        for path in outputs.group(1).split(", ") if outputs else ():
            jobs.setdefault(block.group(1), []).append(path)
    return jobs


@pytest.fixture(scope="module")
def smoke_dry_run(repo_copy) -> str:
    run = snakemake(repo_copy, "-n", *SMOKE)
    assert run.returncode == 0, run.stderr[-3000:]
    return run.stdout + run.stderr


def test_the_dry_run_prints_no_shell_command_of_a_script_rule(smoke_dry_run):
    assert re.search(r"^rule rollout:$", smoke_dry_run, re.MULTILINE), smoke_dry_run[-2000:]
    assert "Shell command: None" not in smoke_dry_run


def test_every_figure_is_a_target_by_its_name(smoke_dry_run, target_rules):
    figures = {Path(path).stem for outputs in planned_jobs(smoke_dry_run).values()
               for path in outputs if re.fullmatch(r"results/figures/[^/]+\.png", path)}
    assert {"fig07_dataset", "fig12_tracking", "fig14_square", "fig16_square_wave",
            "fig18_pd_front", "fig10_td3_paper_training"} <= figures
    assert figures <= set(target_rules), sorted(figures - set(target_rules))
    for name in figures:
        assert target_rules[name], f"{name} has no description"


@pytest.mark.parametrize("figure", ["fig14_square", "fig07_dataset"])
def test_a_figure_by_its_name_plans_its_png_and_pdf(repo_copy, figure):
    run = snakemake(repo_copy, "-n", figure, *SMOKE)
    assert run.returncode == 0, run.stderr[-3000:]
    outputs = {path for paths in planned_jobs(run.stdout + run.stderr).values() for path in paths}
    assert {f"results/figures/{figure}.png", f"results/figures/{figure}.pdf"} <= outputs
    # The figure and what it is drawn from, not the whole study.
    assert "rule report:" not in run.stdout + run.stderr
