"""Snakemake's between-workflow output cache for the work done once per config: the rendered
dataset, the detector's training, its export and its box-noise fit, and the TD3 trainings.

`snakemake --cache` with `SNAKEMAKE_OUTPUT_CACHE` set stores the outputs of these rules' jobs in
that folder under a key, and a later run (another clone, the same host or one sharing the folder)
whose job has the same key takes the outputs from there instead of running the job. These rules
are the ones worth it: together 44 of the 109 min of job time of the published run (its report's
cost table), the detector's 18 of them at the start, where every later job waits; they are the
same for every run of a config, and later jobs only read their outputs. The dataset and the
box-noise fit take seconds, but each is the input of a cached job, which is taken from the cache
only once its inputs exist: uncached, a clone would render the dataset before taking the
detector from the cache. The rollouts and what follows them are left to run: they are what the
study measures, and the report's cost table and timeline are drawn from their benchmark files,
which Snakemake allows no cached rule.

Snakemake's key hashes a job's script, its params, the content of its inputs that no job makes
and, recursively, the keys of the jobs upstream; not the library the script imports, nor the
installed packages (the project uses no conda environment). So a cached rule's params carry
`code_fingerprint`: the source of the vtd3 package and the schema its config is built from, every
installed distribution's version, Python's version and the platform. A clone with other library
code or other packages never takes another's entry. The fingerprint is added only where the
cache is on: without `--cache` the params are what they always were, and a library edit reruns
nothing.

The key does not cover the host's CPU, the cores a job was given or the device `auto` resolves to:
a folder shared by unlike hosts hands each the first host's results.
"""

from __future__ import annotations

import hashlib
import platform
from collections.abc import Iterable, Mapping
from importlib import metadata
from pathlib import Path

# Snakemake's variable naming the cache folder (snakemake.caching.LOCATION_ENVVAR).
LOCATION = "SNAKEMAKE_OUTPUT_CACHE"

CACHED_RULES = ("render_dataset", "train_detector", "export_detector", "fit_box_noise",
                "train_td3")

# What a job reads beside its script and params, relative to the repository: the library and the
# schema (vtd3.config.model.SCHEMA_PATH), whose defaults and types make every job's config.
SOURCES = ("src/vtd3/**/*.py", "config/schema.yaml")


def cached_rules(setting: Iterable[str] | None, environ: Mapping[str, str]) -> frozenset[str]:
    """The rules of CACHED_RULES this run caches. `setting` is Snakemake's
    `workflow_settings.cache`: None without `--cache`, empty with `--cache` alone (every rule
    eligible), else the rules it names. None either where `environ` names no cache folder:
    Snakemake then warns that it does not cache, and the rules keep their benchmarks."""
    if setting is None or not environ.get(LOCATION):
        return frozenset()
    named = set(setting)
    return frozenset(r for r in CACHED_RULES if not named or r in named)


def source_digest(root: str | Path, patterns: Iterable[str] = SOURCES) -> str:
    """sha256 over the files under `root` matching `patterns`: each one's path relative to
    `root` and its bytes, in path order."""
    root = Path(root)
    files = sorted({p for pattern in patterns for p in root.glob(pattern) if p.is_file()})
    digest = hashlib.sha256()
    for path in files:
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(hashlib.sha256(path.read_bytes()).digest())
    return digest.hexdigest()


def installed_packages() -> list[str]:
    """`name==version` of every installed distribution, the one Python imports first where a
    name is found twice. All of them, not a list of the ones that compute: a job's result
    depends on what its libraries import (nncf under OpenVINO's int8 export, scipy under the
    tracker), and a hand-kept list would miss one."""
    found: dict[str, str] = {}
    for dist in metadata.distributions():
        name = (dist.metadata["Name"] or "").lower().replace("_", "-")
        if name:
            found.setdefault(name, dist.version)
    return sorted(f"{name}=={version}" for name, version in found.items())


def code_fingerprint(root: str | Path) -> dict[str, str]:
    """What a cached job's result depends on beyond its script, params and inputs, for its
    params: the source of the repository at `root` (`source_digest`), the installed
    packages' versions (a digest of `installed_packages`), Python's version and the
    platform. JSON-serialisable, as Snakemake's key needs a job's params to be."""
    packages = hashlib.sha256("\n".join(installed_packages()).encode()).hexdigest()
    return {"source": source_digest(root), "packages": packages,
            "python": platform.python_version(),
            "platform": f"{platform.system()}-{platform.machine()}"}
