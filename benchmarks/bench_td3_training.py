"""What 1000 TD3 training steps cost on one thread: the fast path beside the rendered paths.

    python benchmarks/bench_td3_training.py [--steps 1000] [--random-steps 500]
        [--recipe td3|td3_paper] [--paths projected oracle yolo yolo_torch]
        [--weights results/detector/weights/best.pt] [--export results/detector/export]
        [--box-noise results/detector/box_noise.json]

Each path trains a TD3 controller's recipe (--recipe: the study's `td3`, config/config.yaml's
updates, observation and reward; or the paper's `td3_paper`, vtd3.config.recipes) for --steps
steps from scratch with seed 0, the first --random-steps (default half) random and every later
step updated as the recipe updates, and prints the wall time per 1000 steps:

    projected   env.box: projected with the fitted detector box noise (the study's fast path)
    oracle      rendered frames, the mask box (ground truth)
    yolo        rendered frames, YOLOv8 + BoT-SORT on the configured detector.runtime: the
                model export_detector wrote under --export (the study's training)
    yolo_torch  the same on best.pt in PyTorch (detector.runtime: torch, the loop before the
                export), the baseline of the same run

All run in this process, one after the other, so they share the machine's state.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import torch

from vtd3.config import TD3_CONTROLLERS, load_config, merge, recipe_config
from vtd3.loop.evaluation import make_training_perception, training_box_noise
from vtd3.perception.export import model_path
from vtd3.perception.projected import state_noise_std
from vtd3.rl.training import train_td3

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--random-steps", type=int, default=None,
                        help="random steps before the updates start (default: half of --steps)")
    parser.add_argument("--recipe", choices=TD3_CONTROLLERS, default="td3")
    parser.add_argument("--weights", default=str(ROOT / "results/detector/weights/best.pt"))
    parser.add_argument("--export", default=str(ROOT / "results/detector/export"))
    parser.add_argument("--box-noise", default=str(ROOT / "results/detector/box_noise.json"))
    parser.add_argument("--paths", nargs="+", choices=["projected", "oracle", "yolo", "yolo_torch"],
                        default=["projected", "oracle", "yolo", "yolo_torch"])
    args = parser.parse_args()
    torch.set_num_threads(1)
    half = args.steps // 2 if args.random_steps is None else args.random_steps
    if not 0 < half < args.steps:
        parser.error(f"--random-steps must lie in (0, --steps), got {half}")
    # The study's spatial CAPS noise, the fitted box noise's std at the following distance: the
    # fast path derives it itself; a rendered path is given it (the config check asks for it).
    study = load_config(ROOT / "config/config.yaml")
    recipe = recipe_config(study, args.recipe, ROOT)
    study_noise = training_box_noise(study, {"box_noise": args.box_noise})
    study_sigma = None if study_noise is None else state_noise_std(study, study_noise)
    for path in args.paths:
        env = ({"box": "projected"} if path == "projected"
               else {"box": "perception"})
        overlay = {"env": env, "perception": "oracle" if path == "oracle" else "yolo",
                   "td3": {"random_steps": half, "noise_steps": args.steps - half,
                           "policy_steps": 0}}
        if path == "yolo_torch":
            overlay["detector"] = {"runtime": "torch", "precision": "fp32"}
        if path != "projected" and study_sigma is not None and recipe.td3.caps_sigma is None:
            overlay["td3"]["caps_sigma"] = [float(v) for v in study_sigma]
        cfg = load_config(merge(recipe.raw, overlay))
        det = cfg.detector
        weights = (args.weights if det.runtime == "torch"
                   else model_path(args.export, det.runtime, det.precision))
        inputs = {"weights": weights, "box_noise": args.box_noise}
        noise = training_box_noise(cfg, inputs)
        sigma = None if noise is None else state_noise_std(cfg, noise)
        start = time.perf_counter()
        train_td3(cfg, make_training_perception(cfg, inputs, 0), 0, progress=False,
                  caps_sigma=sigma)
        seconds = time.perf_counter() - start
        print(f"{args.recipe} {path:>10}: {1000 * seconds / args.steps:6.1f} s per 1000 steps "
              f"({args.steps} steps, updates of {cfg.td3.gradient_steps} gradient steps every "
              f"{cfg.td3.train_freq} from step {half})", flush=True)


if __name__ == "__main__":
    main()
