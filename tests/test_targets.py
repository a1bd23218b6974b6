"""One trajectory's figure needs that trajectory's jobs only: from an empty results folder,
`fig14_square` plans the dataset and detector chain, the TD3 trainings and the square's rollouts
and metrics, no other trajectory's, and as many jobs as the README's target table says."""

from __future__ import annotations

import re
import subprocess
import sys
import uuid
from pathlib import Path

from conftest import ROOT

SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))


def test_one_trajectorys_figure_plans_that_trajectorys_runs_alone():
    # A results folder no run has written: what this checkout's results/ holds does not count.
    empty = f"runs/never-written-{uuid.uuid4().hex}"
    assert not (ROOT / empty).exists()
    proc = subprocess.run([SNAKEMAKE, "-n", "fig14_square", "--config", f"results={empty}"],
                          cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    text = proc.stdout + proc.stderr
    total = int(re.search(r"(?m)^total\s+(\d+)", text).group(1))
    assert total <= 60
    rollouts = re.findall(r"(?m)^    wildcards: trajectory=(\w+), controller=\w+, seed=\d+$",
                          text)
    assert rollouts and set(rollouts) == {"square"}
    row = re.search(r"(?m)^\| `fig14_square` \|.*\| (\d+) \|$",
                    (ROOT / "README.md").read_text())
    assert row and int(row.group(1)) == total, "the README's target table says another count"
