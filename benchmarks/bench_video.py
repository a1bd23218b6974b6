"""What a rollout video costs beyond its rollout, and why the frames are drawn with OpenCV.

    nice -n 10 python benchmarks/bench_video.py [--configfile config/smoke.yaml]
        [--trajectory triangular] [--out DIR]

In one run, on one trajectory with PD and the oracle box: the rollout (the baseline: what the
replay costs by itself), then the single-run video job (replay, draw, encode); then, per frame
of that run, drawing with OpenCV against the same panels drawn with matplotlib (Agg), and the
x264 encoding at the preset used (veryfast) against the default (medium), both at crf 28.
Prints wall and CPU seconds (this process and its finished children: ffmpeg) and milliseconds;
on a loaded machine the CPU times are the ones to compare, within one run only.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

import imageio.v2 as imageio
import numpy as np

from vtd3.config import load_config, read_yaml
from vtd3.loop.evaluation import make_controller, make_perception
from vtd3.loop.rollout import control_steps, run_rollout
from vtd3.loop.video import CRF, PRESET, PlanView, Run, camera_panel, read_log, write_video

ROOT = Path(__file__).resolve().parents[1]


def matplotlib_panel(step, plan_rows, upto, size):
    """The same content as camera_panel + PlanView.draw, drawn by matplotlib's Agg canvas."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    w, h = size
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(w / 100, 2 * h / 100), dpi=100)
    top.imshow(step.frame.rgb)
    if step.detection is not None:
        b = step.detection.box
        top.add_patch(plt.Rectangle((b.x1, b.y1), b.x2 - b.x1, b.y2 - b.y1, fill=False,
                                    color="magenta"))
        top.text(b.x1, b.y2 + 10, f"id {step.detection.track_id}", color="magenta", fontsize=6)
    top.text(4, 10, f"cmd {step.command[0]:+.2f} {step.command[1]:+.2f}", color="w", fontsize=6)
    rows = np.asarray(plan_rows[: upto + 1])
    bottom.plot(rows[:, 1], rows[:, 2], "r-", rows[:, 5], rows[:, 6], "b-")
    bottom.set_aspect("equal")
    for ax in (top, bottom):
        ax.set_axis_off()
    fig.canvas.draw()
    img = np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    plt.close(fig)
    return img


def cpu_s() -> float:
    """CPU seconds of this process and of its children that ended (the encoder's ffmpeg)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def encode(frames, path: Path, preset: str) -> float:
    start = time.perf_counter()
    with imageio.get_writer(path, format="FFMPEG", mode="I", fps=10 / 3, codec="libx264",
                            pixelformat="yuv420p", quality=None, macro_block_size=1,
                            ffmpeg_log_level="error",
                            output_params=["-crf", str(CRF), "-preset", preset, "-threads",
                                           "1"]) as writer:
        for frame in frames:
            writer.append_data(frame)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configfile", default="config/smoke.yaml")
    parser.add_argument("--trajectory", default="triangular")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    cfg = load_config(read_yaml(ROOT / "config" / "config.yaml", ROOT / args.configfile))
    out = args.out or Path(tempfile.mkdtemp(prefix="bench_video_"))
    out.mkdir(parents=True, exist_ok=True)
    oracle = make_perception(cfg, "oracle", {})
    size = (cfg.camera.width, cfg.camera.height)
    print(f"{args.configfile}: camera {size[0]} x {size[1]}, {args.trajectory}, PD, oracle, "
          f"{os.cpu_count()} CPUs")

    start, cpu = time.perf_counter(), cpu_s()
    log = run_rollout(cfg, args.trajectory, make_controller(cfg, "pd", {}), oracle, 0,
                      progress=False)
    rollout_s, rollout_cpu = time.perf_counter() - start, cpu_s() - cpu
    csv = out / "pd.csv"
    log.to_csv(csv, index=False)
    start, cpu = time.perf_counter(), cpu_s()
    mp4 = out / "pd.mp4"
    frames = write_video(cfg, args.trajectory,
                         [Run("PD", make_controller(cfg, "pd", {}), csv)], oracle, 0, mp4)
    video_s, video_cpu = time.perf_counter() - start, cpu_s() - cpu
    print(f"rollout (baseline)   {rollout_s:6.1f} s wall, {rollout_cpu:6.1f} s CPU")
    print(f"video of that run    {video_s:6.1f} s wall, {video_cpu:6.1f} s CPU ({frames} frames, "
          f"{mp4.stat().st_size / 1e6:.2f} MB, {mp4.stat().st_size / frames / 1e3:.1f} kB a "
          f"frame): {(video_cpu - rollout_cpu) / frames * 1e3:.1f} ms of CPU a frame beyond "
          "the replay")

    # Drawing and encoding alone, on that run's frames (every 4th step for matplotlib).
    rows: list[list[float]] = []
    steps = list(control_steps(cfg, args.trajectory, make_controller(cfg, "pd", {}), oracle, 0,
                               rows, progress=False))
    plan = PlanView(cfg, args.trajectory, [read_log(csv)], size)
    cv_ms, drawn = [], []
    for step in steps:
        start = time.perf_counter()
        panel = np.vstack([camera_panel(step, "PD", rows[step.row][0]),
                           plan.draw(rows, step.row)])
        cv_ms.append((time.perf_counter() - start) * 1e3)
        drawn.append(panel)
    mpl_ms = []
    for step in steps[::4]:
        start = time.perf_counter()
        matplotlib_panel(step, rows, step.row, size)
        mpl_ms.append((time.perf_counter() - start) * 1e3)
    print(f"draw, OpenCV         {statistics.median(cv_ms):6.1f} ms a frame (median)")
    print(f"draw, matplotlib Agg {statistics.median(mpl_ms):6.1f} ms a frame (median)")
    for preset in (PRESET, "medium"):
        seconds = encode(drawn, out / f"{preset}.mp4", preset)
        print(f"encode, {preset:<12} {seconds / len(drawn) * 1e3:6.1f} ms a frame, "
              f"{(out / f'{preset}.mp4').stat().st_size / len(drawn) / 1e3:.1f} kB a frame")


if __name__ == "__main__":
    main()
