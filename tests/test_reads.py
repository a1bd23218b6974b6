"""Each rule declares the config its job reads (workflow/reads.py), once: its params are built
from the declaration, and its job reads nothing else.

Here: the guard of a declared config (vtd3.config.declared) with numbers, the declarations
against the schema and the workflow's rules, and what a change plans on a finished smoke run:
for each section, a dry run with one value of it changed plans exactly the jobs whose declared
values change, and, for the bar of issue 40, a change of pd.kp plans the PD rollouts and the
residual TD3's trainings while a change of `report` plans no rollout. That every job of the smoke
run reads only what it declares is proved by the smoke run itself: each job builds its config
through `job_config`, which raises on an undeclared read (tests/test_workflow.py).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import pytest
import yaml
from conftest import ROOT

from vtd3.config import (
    TD3_CONTROLLERS,
    UndeclaredConfigError,
    load_config,
    merge,
    read_yaml,
    recipe_config,
)
from vtd3.config.declared import TOP_KEYS, declared
from workflow.reads import READS, config_slice, job_reads, job_slice


@pytest.fixture(scope="module")
def study():
    return load_config(ROOT / "config" / "config.yaml")


def test_a_declared_section_reads_and_an_undeclared_one_raises_naming_rule_and_key(study):
    cfg = declared(study, {"sim": None, "detector.imgsz": None, "trajectories.square": None},
                   "rollout")
    assert cfg.sim.max_speed == study.sim.max_speed
    assert cfg.physics_dt == pytest.approx(1 / study.sim.physics_hz)  # derived from sim
    assert cfg.detector.imgsz == study.detector.imgsz
    assert cfg.trajectories["square"] == study.trajectories["square"]
    assert isinstance(cfg, type(study))
    for read, key in ((lambda: cfg.pd, "pd"), (lambda: cfg.detector.epochs, "detector.epochs"),
                      (lambda: cfg.trajectories["circle"], "trajectories.circle"),
                      (lambda: list(cfg.trajectories), "trajectories.")):
        with pytest.raises(UndeclaredConfigError,
                           match=rf"rule rollout read config key '{re.escape(key)}"):
            read()


def test_the_whole_config_declared_reads_everything_and_unknown_keys_are_refused(study):
    assert declared(study, {"*": None}, "report").pd == study.pd
    with pytest.raises(ValueError, match="rule x declares unknown config key 'nope'"):
        declared(study, {"nope": None}, "x")


def test_a_recipe_config_keeps_the_jobs_declaration(study):
    cfg = declared(study, {"td3_paper": None, "td3": None, "sim": None}, "train_td3")
    paper = recipe_config(cfg, "td3_paper", ROOT)
    assert paper.td3.random_steps != study.td3.random_steps or paper.td3 != study.td3
    assert paper.sim == study.sim
    with pytest.raises(UndeclaredConfigError, match="'reward'"):
        _ = paper.reward


def test_a_rollout_through_bot_sort_reads_only_what_its_rule_declares(small_cfg):
    # The smoke run flies the oracle box; the study flies BoT-SORT, whose reads this checks
    # (a perfect detector in place of the trained one: tests/test_tracker.py).
    from test_tracker import tracked_rollout

    keys = job_reads("rollout", {"trajectory": "triangular", "controller": "pd", "seed": "0"},
                     small_cfg.evaluate, ("pd",))
    cfg = declared(small_cfg, config_slice(small_cfg.raw, keys), "rollout")
    log, _, _ = tracked_rollout(cfg, "triangular")
    assert log["detected"].mean() > 0.9


def test_every_declared_key_is_a_key_of_the_schema():
    schema = read_yaml(ROOT / "config" / "schema.yaml")["properties"]
    for rule, keys in READS.items():
        for key in keys:
            if key.startswith("<") or key == "*" or key.startswith("{"):
                continue
            section, _, sub = key.partition(".")
            assert section in TOP_KEYS, (rule, key)
            if sub and "{" not in sub:
                assert sub in schema[section]["properties"], (rule, key)


def test_every_rule_with_a_script_declares_what_it_reads_and_every_declaration_is_a_rule():
    text = "".join(p.read_text() for p in sorted((ROOT / "workflow" / "rules").glob("*.smk")))
    blocks = re.split(r"(?m)^(?=\s*(?:rule \w+:|use rule ))", text)
    with_scripts = {m.group(1) for b in blocks
                    if (m := re.match(r"\s*rule (\w+):", b)) and "script:" in b}
    assert with_scripts == set(READS), (sorted(with_scripts - set(READS)),
                                        sorted(set(READS) - with_scripts))
    # A rule's params name its own declaration; `use rule` copies keep their rule's.
    declared_in = set(re.findall(r'declared_config\("(\w+)"', text))
    assert declared_in == set(READS)


def test_tokens_resolve_to_the_jobs_wildcards_its_controller_and_the_evaluated_trajectories():
    keys = job_reads("rollout", {"trajectory": "square", "controller": "td3", "seed": "0"},
                     ["triangular", "square"], ("td3", "pd"))
    assert "trajectories.square" in keys and "td3" in keys and "pd" in keys
    assert "trajectories.triangular" not in keys
    front = job_reads("pd_front_point", {"family": "pd_front", "point": "0"},
                      ["triangular", "square"], ("pd",))
    assert {"pd_front", "pd", "trajectories.triangular", "trajectories.square"} <= set(front)


def test_the_residual_td3_declares_pd_and_the_papers_end_to_end_one_does_not(study):
    flown = {"td3": study, "td3_paper": recipe_config(study, "td3_paper", ROOT)}
    assert study.td3.action == "residual"
    for rule, wildcards in (("train_td3", {"td3": "td3", "seed": "0"}),
                            ("rollout", {"trajectory": "square", "controller": "td3",
                                         "seed": "0"})):
        assert "pd" in job_slice(rule, wildcards, study, flown.__getitem__)
    paper = job_slice("train_td3", {"td3": "td3_paper", "seed": "0"}, study, flown.__getitem__)
    assert "pd" not in paper and "td3_paper" in paper
    # td3_paper's td3 section is its recipe's, not the study's.
    assert paper["td3"] == flown["td3_paper"].raw["td3"] != study.raw["td3"]


def test_a_slice_holds_the_values_of_its_keys(study):
    raw = study.raw
    got = config_slice(raw, ["pd", "detector.imgsz", "trajectories.square"])
    assert got == {"pd": raw["pd"], "detector.imgsz": raw["detector"]["imgsz"],
                   "trajectories.square": raw["trajectories"]["square"]}
    assert config_slice(raw, ["*"]) == {"*": raw}


# ----------------------------------------------------------------------------- on a smoke run

# One changed value per top-level section (a key every config has), for the dry runs below.
CHANGES = {
    "pd": {"kp": [25.0, 25.0]},
    "sim": {"end_hold_s": 3.0},
    "reward": {"lost_target": -300.0},
    "td3": {"policy_steps": 60},
    "env": {"moving_fraction": 0.25},
    "camera": {"hfov_deg": 61.0},
    "tracker": {"track_buffer": 40},
    "pd_front": {"kp": [20.0, 45.0]},
    "pd_search": {"seed": 7},
    "report": {"bootstrap_resamples": 2000},
    "vehicle": {"pause_s": 0.5},
    "drone": {"mass": 1.6},
    "px4": {"MPC_Z_P": 1.1},
    "detector": {"lr0": 0.02},
    "dataset": {"seed": 3},
}


@dataclass(frozen=True, order=True)
class PlannedJob:
    rule: str
    wildcards: tuple[tuple[str, str], ...]
    reason: str = field(compare=False)
    output: str = field(compare=False)


def planned_jobs(text: str) -> list[PlannedJob]:
    """The jobs a dry run prints: rule, wildcards and reason of each."""
    jobs = []
    for block in re.split(r"(?m)^(?=(?:local)?rule \w+:$)", text):
        head = re.match(r"(?:local)?rule (\w+):$", block.split("\n", 1)[0])
        if not head:
            continue
        fields = dict(re.findall(r"(?m)^    (\w+): (.*)$", block))
        wildcards = tuple(tuple(w.split("=", 1)) for w in
                          filter(None, fields.get("wildcards", "").split(", ")))
        jobs.append(PlannedJob(head.group(1), wildcards, fields.get("reason", ""),
                               fields.get("output", "").split(", ")[0]))
    return jobs


def declarations() -> dict[str, tuple[str, str | None]]:
    """Each rule of the workflow and the declaration its params name: (rule, recipe) of its
    `declared_config(...)`, a `use rule` copy without params of its own keeping its rule's."""
    text = "".join(p.read_text() for p in sorted((ROOT / "workflow" / "rules").glob("*.smk")))
    found: dict[str, tuple[str, str | None]] = {}
    copies = []
    for block in re.split(r"(?m)^(?=\s*(?:rule \w+:|use rule ))", text):
        head = re.match(r"\s*(?:rule (\w+):|use rule (\w+) as (\w+))", block)
        if not head:
            continue
        call = re.search(r'declared_config\("(\w+)"(?:, recipe="(\w+)")?\)', block)
        name = head.group(1) or head.group(3)
        if call:
            found[name] = (call.group(1), call.group(2))
        elif head.group(2):
            copies.append((head.group(2), name))
    for source, name in copies:
        if source in found:
            found[name] = found[source]
    return found


def smoke_config(overlay: dict | None = None):
    raw = merge(read_yaml(ROOT / "config" / "config.yaml", ROOT / "config" / "smoke.yaml"),
                overlay or {})
    return load_config(raw)


def flown_by(cfg):
    """The config each controller flies with, as the workflow's flown_config."""
    return lambda name: recipe_config(cfg, name, ROOT) if name in TD3_CONTROLLERS else cfg


def expected_direct(jobs: list[PlannedJob], section: str) -> set[PlannedJob]:
    """The jobs whose params.config a change of `section` by CHANGES changes."""
    rules = declarations()
    # The comparison video's controllers (workflow/rules/video_common.smk, COMPARED).
    compared = ["pd", *(c for c in TD3_CONTROLLERS if c in smoke_config().controllers)]
    before, after = smoke_config(), smoke_config({section: CHANGES[section]})
    out = set()
    for job in jobs:
        if job.rule not in rules:
            continue
        rule, recipe = rules[job.rule]
        several = compared if rule == "comparison_video" else ()
        slices = [job_slice(rule, dict(job.wildcards), cfg, flown_by(cfg), recipe, several)
                  for cfg in (before, after)]
        if slices[0] != slices[1]:
            out.add(job)
    return out


@pytest.fixture(scope="module")
def every_job(smoke_run) -> list[PlannedJob]:
    """Every job of the smoke DAG, with its wildcards: a dry run forcing them all."""
    return planned_jobs(smoke_run.run("-n", "--forceall"))


# The sections issue 40 names run by default; the others (two dry runs each) under `slow`.
DEFAULT_SECTIONS = ("pd", "sim", "reward", "td3", "camera", "tracker", "pd_front", "report")


@pytest.mark.parametrize("section", [
    s if s in DEFAULT_SECTIONS else pytest.param(s, marks=pytest.mark.slow) for s in CHANGES])
def test_a_change_of_one_section_plans_exactly_the_jobs_that_declare_it(smoke_run, every_job,
                                                                      section):
    key, value = next(iter(CHANGES[section].items()))
    assert smoke_config().raw[section][key] != value, "the change must change the value"
    change = f"{section}={yaml.safe_dump(CHANGES[section], default_flow_style=True).strip()}"
    planned = set(planned_jobs(smoke_run.run("-n", "--config", change)))
    expected = expected_direct(every_job, section)
    assert expected, f"no job of the smoke DAG declares {section}"
    # What a forced rerun of exactly those jobs plans: they and every job downstream of them.
    forced = set(planned_jobs(smoke_run.run("-n", "--forcerun", *sorted(j.output
                                                                        for j in expected))))
    assert expected <= forced
    assert planned == forced, (f"planned beyond the jobs that declare {section} and their "
                               f"downstream: {sorted(planned - forced)}; not planned: "
                               f"{sorted(forced - planned)}")
    for job in planned:
        if "params have changed" in job.reason.lower():
            assert job in expected, job


def test_a_change_of_pds_gains_flies_pd_again_and_retrains_the_residual_td3(smoke_run):
    planned = planned_jobs(smoke_run.run("-n", "--config", "pd={kp: [25.0, 25.0]}"))
    flown = {(j.rule, dict(j.wildcards).get("controller") or dict(j.wildcards).get("td3"))
             for j in planned}
    rollouts = {c for r, c in flown if r == "rollout"}
    assert {"pd", "pd_tuned", "td3"} <= rollouts
    assert "td3_paper" not in rollouts  # the paper's end-to-end TD3 never reads PD
    assert ("train_td3", "td3") in flown and ("train_td3", "td3_paper") not in flown
    assert {"tables", "matched", "report", "tune_pd"} <= {r for r, _ in flown}


def test_a_change_of_the_report_section_flies_and_trains_nothing(smoke_run):
    planned = planned_jobs(smoke_run.run("-n", "--config", "report={bootstrap_resamples: 2000}"))
    assert planned, "the tables read the bootstrap"
    assert not {j.rule for j in planned} & {"rollout", "train_td3", "train_detector",
                                             "pd_front_point", "comparison_video", "tune_pd"}
