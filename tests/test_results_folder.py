"""Two runs side by side: the config's `results` folder is where every rule writes (outputs,
logs, benchmarks), `publish` and `redraw` follow it, and the published run's folder is refused."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT

from vtd3.config import ConfigError, load_config, merge, read_yaml

SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def dry_run(*args: str) -> str:
    proc = subprocess.run([SNAKEMAKE, "-n", *args], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc.stdout + proc.stderr


def written(text: str) -> list[str]:
    """Every output, log and benchmark path a dry run plans."""
    return [p.strip() for line in re.findall(r"(?m)^    (?:output|log|benchmark): (.*)$", text)
            for p in line.split(",")]


def test_a_second_run_writes_every_file_under_its_own_folder():
    paths = written(dry_run("--configfile", "config/smoke.yaml", "--config", "results=runs/b"))
    assert len(paths) > 200
    assert all(p.startswith("runs/b/") for p in paths), [p for p in paths
                                                          if not p.startswith("runs/b/")][:5]


def test_redraw_and_publish_follow_the_results_folder():
    redrawn = written(dry_run("redraw", "--config", "results=runs/b"))
    assert redrawn and all(p.startswith("runs/b/redraw/") for p in redrawn)
    published = dry_run("publish", "--config", "results=runs/b")
    assert "rule publish:" in published
    assert "runs/b/tables/summary.md" in published  # publish copies this run's files


@pytest.mark.parametrize("folder", ["paper/results", "paper", "paper/results/x", "."])
def test_the_published_runs_folder_is_no_runs_folder(folder):
    raw = merge(read_yaml(ROOT / "config" / "config.yaml"), {"results": folder})
    with pytest.raises(ConfigError, match=r"invalid config at 'results'"):
        load_config(raw)
