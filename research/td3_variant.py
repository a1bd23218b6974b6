"""Train TD3 variants on several seeds and fly them against PD: the rows of docs/td3.md's table.

    nice -n 10 python -m research.td3_variant --name NAME [--set '{td3: {...}}']
    nice -n 10 python -m research.td3_variant --variants research/td3_variants.yaml
        [--only NAME ...] [--seeds 0 1 2 3 4] [--jobs 2] [--perception oracle|yolo]
        [--detector research/variants/detector/best.pt]
        [--box-noise research/variants/detector/box_noise.json]
        [--out results/variants] [--keep research/variants]

A variant is config/config.yaml with the YAML mapping of its `set` merged on top; --variants
reads {base, variants: [{name, set}]}, each set merged onto the base. Every seed trains with
that seed (on the fast path where the variant's env.box is projected) and flies the evaluation
trajectories with the same seed and the rollout perception; PD flies the same trajectories with
the same seeds once per perception (kept under KEEP/pd_<perception>). All (variant, seed)
jobs share one pool of --jobs worker processes, one thread each.

The detector is a trained best.pt, by default the one kept in the repository beside the seeds
(research/variants/detector: the weights, the box-noise fit of its validation images and
its val metrics), exported once to OUT/detector for config.yaml's detector.runtime. A detector
trained again in a new checkout is another detector (PD's means move by up to 0.6 m), so every
kept seed records the SHA-256 of the weights it flew with and a table never mixes two.

Written to OUT/NAME: seed{N}/model.zip, training.csv, metrics.csv and seed.json (the training's
summary) per seed; summary.csv, the mean over seeds beside PD's; variant.json. Printed per
variant: the training time per 1000 steps, the mean of each metric and diagnostic per
trajectory for TD3 and PD, and the issue's bar on each trajectory (TD3 Xdif below PD's, Ydif
at most 10 % above, JvX and JvY at most 25 % above).

Kept in the repository as each seed finishes, under KEEP/NAME/seed{N} (and KEEP/pd_PERCEPTION):
metrics.csv, seed.json with the variant's set, the perception and the commit that ran it, and
curve.csv, the training log's means per 1000 steps. results/ goes with the machine; these few
kB a seed are what research/variant_table.py builds docs/td3.md's table from, and a seed kept
with the variant's set, perception and detector is not run again, on any machine.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import shutil
import subprocess
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import pandas as pd
import yaml

from research.kept import means, read_variants
from vtd3.analysis.metrics import command_diagnostics, tracking_metrics
from vtd3.analysis.tables import QUALITY_BAR as BAR
from vtd3.config import load_config, merge, read_yaml

ROOT = Path(__file__).resolve().parents[1]
KEPT_DETECTOR = ROOT / "research/variants/detector"
SHOWN = ["Xdif", "Ydif", "JvX", "JvY", "JrmsX", "JrmsY", "chatter_x", "chatter_y", "flips_x",
         "flips_y", "seen_visible"]


# The frames every kept seed trained and flew with, and the kept detector
# (research/variants/detector) was trained and validated on, and the precision it flew in:
# config.yaml's camera and precision may differ (the study renders at the detector's input size
# and runs it in int8), the variants keep theirs.
CAMERA = {"width": 640, "height": 360}
DETECTOR = {"precision": "fp32"}


def variant_config(overlay: dict, perception: str):
    """config.yaml with the variants' camera and detector precision, then `overlay`, then
    `perception`."""
    return load_config(merge(read_yaml(ROOT / "config/config.yaml"),
                             {"camera": CAMERA, "detector": DETECTOR, **overlay,
                              "perception": perception}))


def detector_model(weights: Path, out: Path) -> str:
    """`weights` as config/config.yaml's detector.runtime runs it: the .pt itself for torch,
    else its export under `out` (made once, offline, in about a second)."""
    from vtd3.perception.export import export_detector, model_path

    detector = variant_config({}, "oracle").detector
    if not weights.is_file():
        raise SystemExit(f"detector weights {weights} not found: give --detector (the study "
                         "trains one at results/detector/weights/best.pt)")
    if detector.runtime == "torch":
        return str(weights)
    path = model_path(out, detector.runtime, detector.precision)
    if not path.is_file():
        export_detector(weights, path, detector.runtime, detector.precision, detector.imgsz)
    return str(path)


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def fly(cfg, controller: str, inputs: dict, seed: int) -> pd.DataFrame:
    """The metrics and diagnostics of one controller on every evaluation trajectory."""
    from vtd3.loop.evaluation import make_controller, make_perception
    from vtd3.loop.rollout import run_rollout

    perception = make_perception(cfg, cfg.perception, inputs)
    rows = []
    for trajectory in cfg.evaluate:
        log = run_rollout(cfg, trajectory, make_controller(cfg, controller, inputs), perception,
                          seed, progress=False)
        per_step = cfg.physics_steps_per_control // cfg.physics_steps_per_log
        rows.append({"trajectory": trajectory, "seed": seed,
                     **tracking_metrics(log, cfg.sim.desired_distance, cfg.px4.altitude_sp),
                     **command_diagnostics(log, per_step)})
    return pd.DataFrame(rows)


CURVE_BLOCK = 1000  # training steps per row of curve.csv


def learning_curve(log: pd.DataFrame, block: int = CURVE_BLOCK) -> pd.DataFrame:
    """The training log's means per `block` steps: the reward, each of its terms the log has
    (a log written before a term existed lacks it) and |s1|, |s2| (steps that lost the car
    excluded), and the steps that lost it, per block."""
    from vtd3.rl.reward import TERMS

    terms = [term for term in TERMS if term in log.columns]
    blocks = log.assign(abs_s1=log["s1"].abs(), abs_s2=log["s2"].abs(),
                        lost=~log["detected"].astype(bool)).groupby(log["step"] // block)
    curve = blocks[["reward", *terms, "abs_s1", "abs_s2"]].mean()
    curve.insert(0, "stage", blocks["stage"].max())
    curve.insert(0, "step_end", blocks["step"].max() + 1)
    curve["lost"] = blocks["lost"].sum()
    return curve.reset_index(drop=True)


def commit() -> str:
    """The commit of the code that runs, with '+' where the working tree differs from it."""
    head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, text=True,
                          capture_output=True).stdout.strip()
    dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--", ".",
                            ":!research/variants"],  # a rerun's kept files are no code
                           cwd=ROOT, text=True, capture_output=True).stdout.strip()
    return head + ("+" if dirty else "")


def keep(out: Path, kept: Path, record: dict, curve: bool) -> None:
    """Copy a finished seed's metrics into the repository's KEEP folder, each file atomically
    and seed.json last, so a kept seed.json means the seed's files are whole."""
    from vtd3.jobs import atomic_path, write_json

    kept.mkdir(parents=True, exist_ok=True)
    with atomic_path(kept / "metrics.csv") as tmp:
        shutil.copyfile(out / "metrics.csv", tmp)
    if curve:
        with atomic_path(kept / "curve.csv") as tmp:
            learning_curve(pd.read_csv(out / "training.csv")).to_csv(
                tmp, index=False, float_format="%.5g")
    write_json(kept / "seed.json", record)


def run_seed(overlay: dict, perception: str, inputs: dict, seed: int, out: Path,
             kept: Path, detector: str) -> dict:
    """Train and fly one seed (in a worker process, on one thread), then keep its metrics; a
    seed kept with this set, perception and detector (its weights' SHA-256), or whose
    seed.json exists in OUT, is done and is read back, so an interrupted run resumes where it
    stopped, on a new machine too."""
    flown = {"set": overlay, "perception": perception, "detector": detector}
    if record := kept_record(kept, flown):
        return record
    if (out / "seed.json").exists():
        done = {**flown, **json.loads((out / "seed.json").read_text())}
        keep(out, kept, done, curve=True)
        return done
    import torch

    from vtd3.loop.evaluation import make_training_perception, training_box_noise
    from vtd3.perception.projected import state_noise_std
    from vtd3.rl.training import train_td3

    torch.set_num_threads(1)
    cfg = variant_config(overlay, perception)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    noise = training_box_noise(cfg, inputs)
    training = train_td3(cfg, make_training_perception(cfg, inputs, seed), seed, progress=False,
                         caps_sigma=None if noise is None else state_noise_std(cfg, noise))
    seconds = time.perf_counter() - start
    training.save(out / "model.zip", out / "training.csv")
    metrics = fly(cfg, "td3", {**inputs, "model": str(out / "model.zip")}, seed)
    metrics.to_csv(out / "metrics.csv", index=False)
    done = {"seed": seed, **flown, "commit": commit(), "train_s": seconds,
            "steps": cfg.td3.total_steps, **training.summary()}
    (out / "seed.json").write_text(json.dumps(done, indent=2, default=float))
    keep(out, kept, done, curve=True)
    return done


def kept_record(kept: Path, flown: dict) -> dict | None:
    """The seed's kept record where it was flown as `flown` says (every key equal), else None."""
    if not (kept / "seed.json").exists():
        return None
    record = json.loads((kept / "seed.json").read_text())
    return record if all(record.get(k) == v for k, v in flown.items()) else None


def run_pd(perception: str, inputs: dict, seed: int, out: Path, kept: Path,
           detector: str) -> None:
    import torch

    torch.set_num_threads(1)
    cfg = variant_config({}, perception)
    out.mkdir(parents=True, exist_ok=True)
    fly(cfg, "pd", inputs, seed).to_csv(out / "metrics.csv", index=False)
    keep(out, kept, {"seed": seed, "perception": perception, "detector": detector,
                     "commit": commit()}, curve=False)


def report(name: str, overlay: dict, trainings: list[dict], seeds: list[int], out: Path,
           kept: Path, pd_kept: Path, perception: str, jobs: int) -> None:
    """Write the variant's summary to OUT and print its table and bar, from the kept seeds."""
    td3, pd_ = means(kept, seeds), means(pd_kept, seeds)
    out.mkdir(parents=True, exist_ok=True)
    pd.concat({"td3": td3, "pd": pd_}, axis=1).to_csv(out / "summary.csv")
    (out / "variant.json").write_text(json.dumps(
        {"name": name, "set": overlay, "seeds": seeds, "perception": perception,
         "trainings": trainings}, indent=2, default=float))
    steps = trainings[0]["steps"]
    per_k = [t["train_s"] / steps * 1000 for t in trainings]
    print(f"\nvariant {name} {overlay}: {steps} steps, {min(per_k):.1f}-{max(per_k):.1f} s per "
          f"1000 steps (one worker of {jobs}); rollouts with {perception}, seeds {seeds}")
    for label, table in (("TD3", td3), ("PD", pd_)):
        print(f"{label}, mean over seeds:")
        print(table[SHOWN].round(3).to_string())
    passed = 0
    for trajectory in td3.index:
        checks = {m: td3.loc[trajectory, m] / pd_.loc[trajectory, m] for m in BAR}
        ok = {m: (r < 1.0 if m == "Xdif" else r <= BAR[m]) for m, r in checks.items()}
        passed += sum(ok.values())
        print(f"bar {trajectory}: " + ", ".join(
            f"{m} {100 * (r - 1):+.0f} % {'ok' if ok[m] else 'MISS'}" for m, r in checks.items()))
    print(f"bar: {passed} of {len(BAR) * len(td3)} checks met; written to {out}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--name")
    parser.add_argument("--set", default="{}", help="YAML mapping merged onto config.yaml")
    parser.add_argument("--variants", type=Path, help="YAML {base, variants: [{name, set}]}")
    parser.add_argument("--only", nargs="+", help="with --variants: these, in this order")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--perception", choices=["oracle", "yolo"], default="oracle")
    parser.add_argument("--detector", type=Path, default=KEPT_DETECTOR / "best.pt",
                        help="the trained detector's weights (best.pt)")
    parser.add_argument("--box-noise", default=str(KEPT_DETECTOR / "box_noise.json"),
                        help="the box-noise fit of that detector (rule fit_box_noise)")
    parser.add_argument("--out", type=Path, default=ROOT / "results/variants")
    parser.add_argument("--keep", type=Path, default=ROOT / "research/variants",
                        help="where each finished seed's metrics are kept (in the repository)")
    args = parser.parse_args()
    if args.variants:
        variants = read_variants(args.variants)
        if args.only:  # in the order given
            by_name = {v["name"]: v for v in variants}
            variants = [by_name[name] for name in args.only]
    elif args.name:
        variants = [{"name": args.name, "set": yaml.safe_load(args.set) or {}}]
    else:
        parser.error("give --name (and --set) or --variants")

    inputs = {"weights": detector_model(args.detector, args.out / "detector"),
              "box_noise": args.box_noise}
    detector = sha256(args.detector)
    pd_name = f"pd_{args.perception}"
    pd_out = args.out / pd_name
    with ProcessPoolExecutor(args.jobs) as pool:
        # The first variant's trainings first: the longest jobs first leave the short PD
        # rollouts to fill the pool's tail, so two workers finish together, and PD's rows are
        # there when the first variant's are (the next variants' trainings queue behind).
        jobs, pd_jobs = {}, []
        for i, v in enumerate(variants):
            jobs[v["name"]] = [pool.submit(run_seed, v["set"] or {}, args.perception, inputs, s,
                                           args.out / v["name"] / f"seed{s}",
                                           args.keep / v["name"] / f"seed{s}", detector)
                               for s in args.seeds]
            if i == 0:
                pd_jobs = [pool.submit(run_pd, args.perception, inputs, s, pd_out / f"seed{s}",
                                       args.keep / pd_name / f"seed{s}", detector)
                           for s in args.seeds
                           if not kept_record(args.keep / pd_name / f"seed{s}",
                                              {"perception": args.perception,
                                               "detector": detector})]
        for job in pd_jobs:
            job.result()
        for v in variants:
            trainings = [job.result() for job in jobs[v["name"]]]
            report(v["name"], v["set"] or {}, trainings, args.seeds, args.out / v["name"],
                   args.keep / v["name"], args.keep / pd_name, args.perception, args.jobs)


if __name__ == "__main__":
    main()
