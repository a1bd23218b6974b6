"""Shared fixtures: the validated default config and a small-camera variant for fast tests, and
the session's one smoke run of the whole DAG (`smoke_run`) with what runs Snakemake in a copy of
the repository (`copy_repo`, `run`, the offline guard)."""

from __future__ import annotations

import base64
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from vtd3.config import Config, load_config, merge, read_yaml

ROOT = Path(__file__).resolve().parents[1]


def config_with(**overlay: object) -> Config:
    """The default study config with `overlay` merged on top (as `--configfile` would)."""
    return load_config(merge(read_yaml(ROOT / "config" / "config.yaml"), overlay))


# The training recipe the env and TD3 unit tests are about: boxes from the perception each test
# passes (rendered frames), parked cars, the paper's reward form, one observation, the command
# itself as the action, no CAPS. The study's config/config.yaml trains otherwise (variant P of
# research/td3_variants.yaml); the fast path, moving cars, the dense reward, stacking, the
# residual on PD and CAPS each have tests of their own.
RENDERED_TRAINING = {
    "env": {"box": "perception", "box_noise": "none", "moving_fraction": 0.0},
    "reward": {"form": "paper", "lost_target": -150.0},
    "td3": {"frame_stack": 1, "caps_temporal": 0.0, "caps_spatial": 0.0, "action": "absolute"},
}


# Exact boxes (env.box_noise: none) leave CAPS' spatial noise to td3.caps_sigma, which the config
# check then asks for: the smoke config's value, for every test that trains on exact boxes.
EXACT_BOXES_CAPS_SIGMA = read_yaml(ROOT / "config" / "smoke.yaml")["td3"]["caps_sigma"]


def rendered_config_with(**overlay: object) -> Config:
    """The study config with RENDERED_TRAINING, then `overlay`, merged on top."""
    return config_with(**merge(RENDERED_TRAINING, overlay))


@pytest.fixture(scope="session")
def cfg() -> Config:
    return load_config(ROOT / "config" / "config.yaml")


@pytest.fixture(scope="session")
def small_cfg() -> Config:
    return config_with(camera={"width": 320, "height": 180})


@pytest.fixture(scope="module")
def tiny_cfg() -> Config:
    """A 16-image dataset at 320 x 180 and a one-epoch detector at 160 px: the detector and
    export tests train on it in seconds."""
    return config_with(
        camera={"width": 320, "height": 180},
        dataset={"images": 16, "empty_fraction": 0.0, "val_fraction": 0.2, "seed": 1},
        detector={"epochs": 1, "batch": 8, "imgsz": 160, "warmup_epochs": 0, "threads": 2},
    )


# --- Snakemake in a copy of the repository, offline; the smoke run ------------------------------

SNAKEMAKE = str(Path(sys.executable).with_name("snakemake"))
SMOKE = ("--configfile", "config/smoke.yaml")
# Everything a job writes that a rerun must leave alone when the job had finished.
OUTPUT_DIRS = ("rollouts", "metrics", "controller", "detector", "dataset", "tables", "figures",
               "report")
# The long jobs (simulation, training): the interruptions wait for one of them to be running.
LONG_JOBS = ("results/rollouts/", "results/controller/", "results/detector/", "results/dataset/")
START_TIMEOUT_S = 300
# A guard against a hung run, not a speed check (speed lives in benchmarks/): the smoke run takes
# a few minutes on an idle 2-core host and ran past 480 s beside a detector training.
RUN_TIMEOUT_S = 1200


def copy_repo(dst: Path) -> Path:
    """The working tree as git sees it (tracked and untracked, not ignored): no results, no
    .snakemake, no published paper/results, so the copy starts from a fresh clone's state."""
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT,
                           capture_output=True, check=True).stdout.decode().split("\0")
    for name in filter(None, files):
        if name.startswith("paper/results/") or not (ROOT / name).is_file():
            continue
        (dst / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / name, dst / name)
    return dst


# Offline (issue 14): every Python process of the run (snakemake, each job's script) loads this
# sitecustomize from the copy's .offline/ on PYTHONPATH. It refuses every connection, datagram
# and name lookup on an internet socket, records each refusal, and records that it was loaded,
# so a test can tell that each job ran under it. Unix sockets (multiprocessing) stay allowed.
# Where the kernel allows it (root, or user namespaces), the run is also started in a network
# namespace of its own (`unshare --net`), which has no interface but a downed loopback.
OFFLINE_GUARD = '''"""Written by tests/conftest.py: refuse the network in this process."""
import os
import socket
import sys

_LOG = os.environ.get("VTD3_OFFLINE_LOG")
_INET = (socket.AF_INET, socket.AF_INET6)


def _record(what):
    if _LOG:
        with open(_LOG, "a") as fh:
            fh.write(f"{what}\\t{os.getpid()}\\t{' '.join(sys.argv)[:300]}\\n")


def _refuse(what):
    _record(f"refused {what}")
    raise OSError(f"network access refused by the offline test guard: {what}")


def _guard(name):
    original = getattr(socket.socket, name)

    def guarded(self, *args):
        if self.family in _INET:
            _refuse(f"socket.{name}{args!r}")
        return original(self, *args)
    return guarded


for _name in ("connect", "connect_ex", "sendto", "sendmsg"):
    setattr(socket.socket, _name, _guard(_name))


def _lookup(name):
    def guarded(host, *args, **kwargs):
        _refuse(f"socket.{name}({host!r})")
    return guarded


for _name in ("getaddrinfo", "gethostbyname", "gethostbyname_ex", "gethostbyaddr"):
    setattr(socket, _name, _lookup(_name))
_record("guarded")
'''
OFFLINE_DIR = ".offline"  # in the copy: the guard and its log
OFFLINE_LOG = "offline.log"


def network_namespace_works() -> bool:
    try:
        return subprocess.run(["unshare", "--net", "true"], capture_output=True,
                              timeout=10).returncode == 0
    except (OSError, subprocess.TimeoutExpired):
        return False


NETNS = ["unshare", "--net", "--"] if network_namespace_works() else []


def make_offline(repo: Path) -> Path:
    """Put the guard in the copy; every command of `snakemake()` with `environment()` runs
    under it. Returns the log of the guarded processes and of every refusal."""
    guard = repo / OFFLINE_DIR
    guard.mkdir(exist_ok=True)
    (guard / "sitecustomize.py").write_text(OFFLINE_GUARD)
    return guard / OFFLINE_LOG


def snakemake(repo: Path, *args: str) -> list[str]:
    return [*NETNS, SNAKEMAKE, "--cores", "2", *args, *SMOKE]


def environment(repo: Path) -> dict[str, str]:
    # The jobs import the copy's src/, not the editable install's, and the offline guard.
    return {**os.environ, "PYTHONPATH": f"{repo / 'src'}{os.pathsep}{repo / OFFLINE_DIR}",
            "VTD3_OFFLINE_LOG": str(repo / OFFLINE_DIR / OFFLINE_LOG)}


def run(repo: Path, *args: str, timeout: float = RUN_TIMEOUT_S) -> str:
    proc = subprocess.run(snakemake(repo, *args), cwd=repo, env=environment(repo),
                          capture_output=True, text=True, timeout=timeout)
    if proc.returncode != 0:
        raise AssertionError(f"snakemake {' '.join(args)} failed:\n{proc.stdout[-3000:]}"
                             f"\n{proc.stderr[-6000:]}")
    return proc.stdout + proc.stderr


def finished_outputs(repo: Path) -> dict[str, int]:
    """Output files of finished jobs (no longer marked incomplete, nor inside an output folder
    that is) and their mtimes."""
    running = in_progress(repo)
    out = {}
    for sub in OUTPUT_DIRS:
        for path in (repo / "results" / sub).rglob("*"):
            rel = path.relative_to(repo).as_posix()
            if path.is_file() and not any(rel == r or rel.startswith(r + "/") for r in running):
                out[rel] = path.stat().st_mtime_ns
    return out


def in_progress(repo: Path) -> set[str]:
    """Outputs of the jobs running now: Snakemake's markers in .snakemake/incomplete."""
    markers = repo / ".snakemake" / "incomplete"
    if not markers.is_dir():
        return set()
    return {base64.b64decode(m.name).decode() for m in markers.iterdir()}


def total_jobs(text: str) -> int:
    found = re.search(r"^total\s+(\d+)", text, flags=re.MULTILINE)
    return int(found.group(1)) if found else 0


def interrupt(repo: Path, sig: signal.Signals, finished_rollouts: int) -> set[str]:
    """Start the default target and send `sig` to snakemake and its jobs (as Ctrl-C does) once
    `finished_rollouts` rollouts are written and a long job is running; return the outputs of
    the jobs that were running."""
    proc = subprocess.Popen(snakemake(repo), cwd=repo, env=environment(repo),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    deadline = time.monotonic() + START_TIMEOUT_S
    try:
        while time.monotonic() < deadline:
            running = in_progress(repo)
            done = [p for p in (repo / "results" / "rollouts").rglob("seed*.csv")
                    if p.relative_to(repo).as_posix() not in running]
            if len(done) >= finished_rollouts and any(r.startswith(LONG_JOBS) for r in running):
                os.killpg(proc.pid, sig)
                proc.wait(timeout=120)
                return running
            if proc.poll() is not None:
                raise AssertionError(f"snakemake ended (rc {proc.returncode}) before it could "
                                     f"be interrupted")
            time.sleep(0.2)
        raise AssertionError(f"no job to interrupt within {START_TIMEOUT_S} s")
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


@dataclass
class SmokeRun:
    """A copy of the repository whose smoke run (`config/smoke.yaml`, rule all) has finished
    offline, and how it got there: Ctrl-C, then a SIGKILL and `--unlock`, then the same command
    to the end.

    Read-only: every test of the session shares it. A dry run (`run("-n", ...)`) is fine; a test
    that writes in it (runs a job, deletes or edits a file, builds a report) takes its own copy
    with `copy()` first."""

    repo: Path
    planned_jobs: int  # the jobs of a fresh copy's rule all
    killed: list[set[str]] = field(default_factory=list)  # per interruption: the jobs running
    kept: list[dict[str, int]] = field(default_factory=list)  # per interruption: what had finished
    resumed_jobs: int = 0  # the jobs the finishing run ran
    resumed_output: str = ""  # its terminal
    locked_message: str = ""  # what snakemake said after the SIGKILL, before --unlock

    def run(self, *args: str, timeout: float = RUN_TIMEOUT_S) -> str:
        """`snakemake --cores 2 ARGS --configfile config/smoke.yaml` in the copy, offline; its
        terminal, or AssertionError where it fails."""
        return run(self.repo, *args, timeout=timeout)

    def copy(self, dst: Path) -> Path:
        """A copy of the finished run at `dst` (a new folder), files, times and Snakemake's
        records as they are, with the guard writing to the copy's own log: for a test that
        writes in it."""
        subprocess.run(["cp", "-a", str(self.repo), str(dst)], check=True)
        return dst


@pytest.fixture(scope="session")
def smoke_run(tmp_path_factory) -> SmokeRun:
    """The session's one smoke run of the whole DAG (tests/test_workflow.py checks it): in a copy
    of the repository, offline, interrupted twice and resumed. Read-only (see SmokeRun): a test
    that writes in it takes `smoke_run.copy(tmp_path / "repo")`."""
    repo = copy_repo(tmp_path_factory.mktemp("smoke_run"))
    make_offline(repo)  # every run below is offline
    result = SmokeRun(repo, total_jobs(run(repo, "-n", timeout=120)))
    # 1. Ctrl-C: Snakemake stops its jobs, removes their outputs and releases its lock.
    result.killed.append(interrupt(repo, signal.SIGINT, finished_rollouts=1))
    result.kept.append(finished_outputs(repo))
    # 2. SIGKILL of everything: no clean-up at all, the lock stays.
    result.killed.append(interrupt(repo, signal.SIGKILL, finished_rollouts=2))
    result.kept.append(finished_outputs(repo))
    locked = subprocess.run(snakemake(repo), cwd=repo, env=environment(repo),
                            capture_output=True, text=True, timeout=120)
    result.locked_message = locked.stdout + locked.stderr if locked.returncode else ""
    run(repo, "--unlock", timeout=120)
    # 3. The same command again finishes the run.
    result.resumed_output = run(repo)
    result.resumed_jobs = total_jobs(result.resumed_output)
    return result
