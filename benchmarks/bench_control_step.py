"""Median cost of one closed-loop control step: 72 physics steps, one render, one control.

    python benchmarks/bench_control_step.py [--steps 200] [--config config/config.yaml]

Runs PD with oracle boxes on the square trajectory (no walls, so one render a step) and prints
the median of each part and of the whole step, in milliseconds.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from vtd3.config import load_config
from vtd3.control.pd import PDController
from vtd3.control.state import StateReference
from vtd3.perception.oracle import OraclePerception
from vtd3.sim.flight import Flight
from vtd3.sim.trajectories import CarPath


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--config", default="config/config.yaml")
    args = parser.parse_args()
    cfg = load_config(args.config)
    path = CarPath(cfg.trajectories["square"], cfg.vehicle)
    flight = Flight(cfg)
    flight.reset(path.pose, np.random.default_rng(0))
    ref = StateReference(cfg.camera.width / 2, flight.reference_area(path.pose(0.0), 40.0))
    perception = OraclePerception(flight.uid)
    pd = PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed)
    parts: dict[str, list[float]] = {"render": [], "perceive+act": [], "physics": [], "step": []}
    for _ in range(args.steps):
        t0 = time.perf_counter()
        frame = flight.render()
        t1 = time.perf_counter()
        det = perception.observe(frame)
        vx, vy = pd.act(None if det is None else ref.state(det.box))
        t2 = time.perf_counter()
        flight.fly(vx, vy)
        t3 = time.perf_counter()
        for key, dt in zip(parts, (t1 - t0, t2 - t1, t3 - t2, t3 - t0), strict=True):
            parts[key].append(1000 * dt)
    flight.close()
    print(f"control step at {cfg.camera.width}x{cfg.camera.height}, "
          f"{cfg.physics_steps_per_control} physics steps, median of {args.steps}:")
    for key, values in parts.items():
        print(f"  {key:13s} {statistics.median(values):7.2f} ms")


if __name__ == "__main__":
    main()
