"""paper/results/: the tracked copy of the study's run, written only by `snakemake publish`.

The folder stands for the study, config/config.yaml as committed. A run with an overlay
(`--configfile my.yaml`, `--config key=value`) may build anything under results/, but its files
published would sit under the study's name; `check_study_config` refuses such a run before a
file is copied, naming every key that differs. `publish` then copies each file to the same path
below paper/results/ as below results/, so the report's links and the redraw rules
(workflow/rules/redraw.smk) find them there, and removes the files an earlier run left.
"""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from vtd3.config import validate
from vtd3.jobs import atomic_path

STUDY_CONFIG = "config/config.yaml"


class NotTheStudyError(RuntimeError):
    """The run is not the study's own: publishing it would misname its numbers."""


def differences(run: Any, study: Any, path: str = "") -> list[str]:
    """The dotted keys whose values differ between two configs (a key only one of them has
    included), sorted; a list differs as a whole and is named by its key."""
    if not (isinstance(run, Mapping) and isinstance(study, Mapping)):
        return [] if run == study else [path or "<top level>"]
    keys = sorted(set(run) | set(study), key=str)
    out = []
    for key in keys:
        name = f"{path}.{key}" if path else str(key)
        if key not in run or key not in study:
            out.append(name)
        else:
            out += differences(run[key], study[key], name)
    return out


def _git(repo: Path, *args: str) -> str:
    proc = subprocess.run(["git", *args], cwd=repo, capture_output=True, text=True)
    if proc.returncode != 0:
        raise NotTheStudyError(f"refusing to publish: `git {' '.join(args)}` failed in {repo} "
                             f"({proc.stderr.strip()}); publishing compares the run's config "
                             f"with {STUDY_CONFIG} as committed")
    return proc.stdout


def committed_study_config(repo: str | Path) -> dict[str, Any]:
    """config/config.yaml as committed at HEAD, validated (defaults filled) as a run's is.
    Refused where the file has changes not committed: then no commit names the study run."""
    import yaml

    repo = Path(repo)
    if _git(repo, "status", "--porcelain", "--", STUDY_CONFIG).strip():
        raise NotTheStudyError(f"refusing to publish: {STUDY_CONFIG} has changes not committed; "
                             "commit them (the study is the committed config) or run with an "
                             "overlay, which builds under results/ and is never published")
    return validate(yaml.safe_load(_git(repo, "show", f"HEAD:{STUDY_CONFIG}")) or {})


def check_study_config(run_config: Mapping[str, Any], repo: str | Path) -> None:
    """Raise NotTheStudyError unless the run's validated config is the committed study config."""
    # Where the run wrote (`results`) is no part of what it computed.
    keys = [k for k in differences(run_config, committed_study_config(repo)) if k != "results"]
    if keys:
        raise NotTheStudyError(
            f"refusing to publish: this run's config differs from {STUDY_CONFIG} at HEAD in "
            f"{', '.join(keys)}. paper/results/ holds the study's run only; an overlay's "
            "results stay under results/.")


def published_path(path: str | Path, results: str | Path, published: str | Path) -> Path:
    """Where a file under `results` is published: the same path below `published`."""
    return Path(published) / Path(path).relative_to(results)


def publish(sources: Sequence[str | Path], results: str | Path,
            published: str | Path) -> list[Path]:
    """Copy each file under `results` to its published_path, atomically, then remove every
    other file below `published` (returned): what a run did not build, an earlier run's Fig. 18
    say, is not this run's, and paper/results/ holds one run."""
    kept = set()
    for src in sources:
        dst = published_path(src, results, published)
        with atomic_path(dst) as tmp:
            shutil.copyfile(src, tmp)
        kept.add(dst)
    stale = [p for p in sorted(Path(published).rglob("*")) if p.is_file() and p not in kept]
    for path in stale:
        path.unlink()
    for folder in sorted(Path(published).rglob("*"), reverse=True):  # the deepest first
        if folder.is_dir() and not any(folder.iterdir()):
            folder.rmdir()
    return stale
