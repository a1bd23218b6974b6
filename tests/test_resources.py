"""Resources: 200 create/close cycles of the training env and of a rollout's world leave the
process's memory, PyBullet clients and file descriptors where they were (issue 14).

A TD3 training makes one env, a rollout one `Flight`, but a benchmark or a test makes hundreds in
one process (research/td3_variant.py trains and flies every variant in two workers), so a
client that is never disconnected or a buffer that outlives its world would add up there.

How memory is read. VmRSS of /proc/self/status, after `gc.collect()` and glibc's `malloc_trim(0)`.
Untrimmed, VmRSS flips between two levels 29.4 MB apart from one cycle to the next (124.8 and
154.2 MB, measured over 200 cycles of each kind): glibc keeps a freed block of about that size in
its heap some of the time and hands it back at others, so an untrimmed bound would have to allow
30 MB of noise and would miss a slow leak. Trimmed, the reading is what the process holds.

Measured on the 2-core reference machine (other jobs busy on both cores; 56 s for the four
tests): after the 20 warm-up cycles (RSS 129.2-129.5 MB), the growth to every later checkpoint
(each 20 cycles up to 200) was 0.0 MB (under 0.05 MB) for each of the three kinds, the probe
client's id stayed 0 and no client was left connected. The bound, 8 MB, is 44 kB a cycle over
the 180 measured; a world left open holds about 30 MB (40 unclosed rollout worlds held 1191 MB
and moved the probe id from 0 to 40), so leaking even one world fails here.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import gc
import os
from collections.abc import Callable

import numpy as np
import pybullet as p
import pytest
from conftest import EXACT_BOXES_CAPS_SIGMA, config_with

from vtd3.config import Config
from vtd3.loop.evaluation import make_training_perception
from vtd3.rl.env import VisualTrackingEnv
from vtd3.sim.flight import Flight
from vtd3.sim.trajectories import CarPath

CYCLES = 200
WARM_UP = 20  # the first cycles fill caches (imports, PyBullet's data path, the texture file)
CHECK_EVERY = 20
RSS_GROWTH_MB = 8.0
MAX_CLIENTS = 1024  # PyBullet's MAX_PHYSICS_CLIENTS: ids are handed out lowest free first
SMALL_CAMERA = {"width": 320, "height": 180}

_libc_name = ctypes.util.find_library("c")
_malloc_trim = getattr(ctypes.CDLL(_libc_name), "malloc_trim", None) if _libc_name else None


def rss_mb() -> float:
    """Resident memory in MB, with freed heap handed back first (see the module docstring)."""
    gc.collect()
    if _malloc_trim is not None:
        _malloc_trim(0)
    with open("/proc/self/status") as fh:
        for line in fh:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise RuntimeError("/proc/self/status has no VmRSS line")


def probe_client() -> int:
    """The id PyBullet gives a new client: the lowest free one, so it grows with every client
    left connected."""
    client = p.connect(p.DIRECT)
    p.disconnect(client)
    return client


def connected_clients() -> int:
    return sum(p.getConnectionInfo(i)["isConnected"] for i in range(MAX_CLIENTS))


def open_fds() -> int:
    return len(os.listdir("/proc/self/fd"))


def env_cycle(cfg: Config) -> Callable[[int], None]:
    """One training env as train_td3 makes it: perception of the config, reset, a step, close."""
    def cycle(i: int) -> None:
        env = VisualTrackingEnv(cfg, make_training_perception(cfg, {}, i))
        try:
            env.reset(seed=i)
            env.step(np.array([0.1, -0.1], np.float32))
        finally:
            env.close()
    return cycle


def world_cycle(cfg: Config) -> Callable[[int], None]:
    """One rollout's world, as run_rollout makes it, on the trajectory with walls: reset,
    render, fly one control period, close."""
    trajectory = cfg.trajectories["square_wave"]
    path = CarPath(trajectory, cfg.vehicle)

    def cycle(i: int) -> None:
        flight = Flight(cfg, trajectory.walls)
        try:
            flight.reset(path.pose, np.random.default_rng(i))
            flight.render()
            flight.fly(0.5, 0.2)
        finally:
            flight.close()
    return cycle


EXACT_BOXES_CAPS = {"caps_sigma": EXACT_BOXES_CAPS_SIGMA}
KINDS = {
    "training env, projected box": lambda: env_cycle(config_with(
        camera=SMALL_CAMERA, env={"box": "projected", "box_noise": "none"},
        td3=EXACT_BOXES_CAPS)),
    "training env, rendered oracle": lambda: env_cycle(config_with(
        camera=SMALL_CAMERA, env={"box": "perception"}, perception="oracle",
        td3=EXACT_BOXES_CAPS)),
    "rollout world": lambda: world_cycle(config_with(camera=SMALL_CAMERA)),
}


def test_probe_sees_a_client_left_connected():
    # The check below would pass vacuously if the probe did not move; here it must.
    before = probe_client()
    leaked = p.connect(p.DIRECT)
    try:
        assert probe_client() == before + 1 and connected_clients() >= 1
    finally:
        p.disconnect(leaked)
    assert probe_client() == before


@pytest.mark.parametrize("kind", list(KINDS))
def test_create_close_cycles_hold_memory_and_clients(kind):
    cycle = KINDS[kind]()
    for i in range(WARM_UP):
        cycle(i)
    base_rss, base_probe, base_fds = rss_mb(), probe_client(), open_fds()
    base_clients = connected_clients()  # other tests' clients, if any, are not this one's
    growth = []
    for i in range(WARM_UP, CYCLES):
        cycle(i)
        if (i + 1) % CHECK_EVERY == 0:
            growth.append(rss_mb() - base_rss)
            assert probe_client() == base_probe, f"{kind}: a client is left after cycle {i + 1}"
    print(f"{kind}: RSS {base_rss:.1f} MB after {WARM_UP} cycles, growth at every "
          f"{CHECK_EVERY}: {', '.join(f'{g:.1f}' for g in growth)} MB; probe id {base_probe}")
    assert max(growth) < RSS_GROWTH_MB, f"{kind}: RSS grew by {max(growth):.1f} MB"
    assert connected_clients() == base_clients
    assert open_fds() <= base_fds
