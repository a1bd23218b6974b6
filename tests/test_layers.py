"""The import contracts of pyproject.toml ([tool.importlinter]): vtd3's pipeline stages import
only downward, benchmarks/ never imports research/, and neither holds an import cycle. This
runs `lint-imports` as CI does, so `pytest` alone enforces them."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_the_import_contracts_are_kept():
    lint = Path(sys.executable).parent / "lint-imports"  # installed by the test extra
    run = subprocess.run([str(lint), "--no-cache", "--no-logo"], cwd=ROOT, text=True,
                         capture_output=True)
    assert run.returncode == 0, run.stdout + run.stderr
