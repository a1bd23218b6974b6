"""What every pipeline job does around its real work: log to its file, write outputs atomically,
and record provenance (git commit, config hash, seed, package versions, wall time)."""

from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import os
import platform
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

PACKAGES = ("vtd3", "torch", "ultralytics", "pybullet", "stable-baselines3", "gymnasium",
            "snakemake", "numpy", "pandas", "matplotlib", "opencv-python-headless", "optuna")


@contextlib.contextmanager
def job_log(path: str | os.PathLike[str]) -> Iterator[logging.Logger]:
    """Send everything the job writes to its Snakemake log file: Python logging, uncaught
    tracebacks, and its standard output and error, where tqdm draws its progress bars.

    Snakemake passes a job's own streams to its terminal, so the bars of two parallel jobs would
    interleave with each other and with Snakemake's job progress. In the log a bar refreshes in
    place (`tail -f` shows it live). The streams are redirected at the file descriptor level, so
    what C libraries print (PyBullet, OpenMP) and what a library's handler bound to the original
    sys.stdout writes (ultralytics) land there too; they are restored when the block ends."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    handler = logging.FileHandler(path, mode="w")
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
    root = logging.getLogger()
    root.addHandler(handler)
    root.setLevel(logging.INFO)
    try:
        with _streams_to(handler.stream):
            try:
                yield logging.getLogger("vtd3")
            except Exception:
                logging.getLogger("vtd3").exception("job failed")
                raise
    finally:
        root.removeHandler(handler)
        handler.close()


@contextlib.contextmanager
def _streams_to(stream: Any) -> Iterator[None]:
    """Point file descriptors 1 and 2 at `stream`'s file for the block. They share its open file
    (one offset), so the log handler's lines and the streams' bytes never overwrite each other."""
    for out in (sys.stdout, sys.stderr):
        with contextlib.suppress(AttributeError, ValueError, OSError):
            out.flush()
    saved = [os.dup(fd) for fd in (1, 2)]
    try:
        for fd in (1, 2):
            os.dup2(stream.fileno(), fd)
        yield
    finally:
        for out in (sys.stdout, sys.stderr):
            with contextlib.suppress(AttributeError, ValueError, OSError):
                out.flush()
        for fd, copy in zip((1, 2), saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary sibling of `path`, renamed onto it only when the block succeeds, so
    an interrupted job never leaves a half-written file that looks finished."""
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = final.with_name(f".{final.name}.tmp{os.getpid()}{final.suffix}")
    try:
        yield tmp
        os.replace(tmp, final)
    finally:
        tmp.unlink(missing_ok=True)


def write_json(path: str | os.PathLike[str], data: Any) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")


def config_hash(config: Mapping[str, Any]) -> str:
    blob = json.dumps(config, sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def _git_commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True,
                             check=True, cwd=Path(__file__).parent)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, cwd=Path(__file__).parent)
        return out.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _versions() -> dict[str, str]:
    found = {}
    for name in PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            continue
    return found


class Provenance:
    """Times a job and writes its provenance.json: `with Provenance(path, config, seed): ...`."""

    def __init__(self, path: str | os.PathLike[str], config: Mapping[str, Any],
                 seed: int | None = None, **extra: Any) -> None:
        self.path, self.config, self.seed, self.extra = path, config, seed, extra

    def __enter__(self) -> Provenance:
        self._start = time.perf_counter()
        return self

    def __exit__(self, exc_type: object, *_: object) -> None:
        if exc_type is not None:
            return
        write_json(self.path, {
            "git_commit": _git_commit(),
            "config_hash": config_hash(self.config),
            "seed": self.seed,
            "python": sys.version.split()[0],
            "platform": platform.platform(),
            "packages": _versions(),
            "wall_time_s": round(time.perf_counter() - self._start, 3),
            **self.extra,
        })


def read_checked_csv(path: str | os.PathLike[str], kind: str, columns: Sequence[str],
                     error: type[Exception]) -> Any:
    """Read an output table of a finished job, raising `error` naming the `kind` of file and
    its path when it is missing, empty, not CSV, or lacks one of `columns`: the checks every
    reader of a job's CSV starts with (the readers add what their file must also hold)."""
    import pandas as pd

    path = Path(path)
    if not path.is_file():
        raise error(f"{kind} {path} does not exist")
    if path.stat().st_size == 0:
        raise error(f"{kind} {path} is empty (0 bytes)")
    try:
        table = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as err:
        raise error(
            f"{kind} {path} is not a readable CSV: {' '.join(str(err).split())}") from err
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise error(f"{kind} {path} lacks the column(s) {', '.join(missing)}")
    return table
