"""What one SB3 TD3 gradient step costs on two cores: batch size, threads and each recipe's model.

    nice -n 0 python benchmarks/bench_td3_update.py [--rounds 5] [--steps 200] [--fill 5000]
        [--variants td3 td3:b128 td3:t2 td3_paper ...] [--no-pin] [--clock wall|cpu]

A fast-path training step is mostly SB3's updates (docs/performance.md, "Physics and updates"),
so this times the update alone: `model.train(gradient_steps, batch_size)` on a replay buffer
filled with --fill random transitions of the training env's observation and action shapes. The
models come from the project's own builder (`vtd3.rl.training.build_model` on
`make_training_env`), so each is exactly what its recipe trains: the study's `td3` (CAPS'
actor loss, the previous command observed) or `td3_paper` (config/paper.yaml: plain TD3 on
(s1, s2)). Both have Table 2's 2 x 64 networks.

A variant is RECIPE[:bB][:tT][:nocaps]: batch B (default the recipe's), T torch threads
(default 1), CAPS' terms off. Every variant sees the same samples per round, --steps gradient
steps of the baseline's batch: a batch of 2B takes half the steps, so "fewer, larger batches
for the same samples" is read straight off the per-sample column. With --pin (default) a
1-thread variant runs on the first allowed CPU alone, as `taskset -c 0` would, and a
2-thread one on all of them; the thread pool is started on all CPUs first, so its worker is
not pinned with the main thread.

The variants take turns in each round, in reversed order every other round, so a shared host
whose load drifts slows them alike: the ratios are medians of each round's ratio to the
baseline (the first variant) in that round, and hold under load where the milliseconds do
not. `--clock cpu` takes the ratios on the process's CPU time instead (every thread's, so a
2-thread variant counts both cores' time, spinning included): on a host shared with other jobs
it leaves out the time spent waiting for a core. Then, from each recipe's schedule (SB3
updates `gradient_steps` times after every `train_freq` steps once `random_steps` have
passed), the update part of the cost per 1000 environment steps, at today's setting and at the
cheapest measured ones.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch
from stable_baselines3.common.logger import Logger

from vtd3.config import Config, load_config, merge, recipe_config
from vtd3.rl.training import build_model, make_training_env

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_VARIANTS = ["td3", "td3:b128", "td3:b256", "td3:b512", "td3:t2", "td3:b512:t2",
                    "td3:nocaps", "td3_paper", "td3_paper:b128", "td3_paper:b256",
                    "td3_paper:b512", "td3_paper:t2"]


@dataclass(frozen=True)
class Variant:
    name: str
    recipe: str
    batch: int
    threads: int
    caps: bool


def parse_variant(spec: str, recipes: dict[str, Config]) -> Variant:
    recipe, *opts = spec.split(":")
    if recipe not in recipes:
        raise ValueError(f"{spec}: recipe must be one of {', '.join(recipes)}")
    batch, threads, caps = recipes[recipe].td3.batch_size, 1, True
    for opt in opts:
        if opt.startswith("b") and opt[1:].isdigit():
            batch = int(opt[1:])
        elif opt.startswith("t") and opt[1:].isdigit():
            threads = int(opt[1:])
        elif opt == "nocaps":
            caps = False
        else:
            raise ValueError(f"{spec}: unknown option {opt!r} (bB, tT, nocaps)")
    return Variant(spec, recipe, batch, threads, caps)


def filled_model(cfg: Config, fill: int, seed: int = 0):
    """The recipe's model from the project's builder, its replay buffer holding `fill` random
    transitions in [-1, 1] (about one in a hundred ending its episode, so CAPS' mask has work) and a
    logger that keeps nothing, as SB3's train() records its losses."""
    env = make_training_env(cfg, lambda flight: None)  # perception is only asked at reset
    model = build_model(cfg, env, seed, caps_sigma=(0.05, 0.05))
    model.set_logger(Logger(folder=None, output_formats=[]))
    rng = np.random.default_rng(seed)
    obs_space, act_shape = env.observation_space, env.action_space.shape
    # s2 is unbounded above; the values' size does not change the cost, only their shape does.
    low, high = np.maximum(obs_space.low, -1.0), np.minimum(obs_space.high, 1.0)
    obs = rng.uniform(low, high, (fill + 1, *obs_space.shape)).astype(np.float32)
    for i in range(fill):
        model.replay_buffer.add(obs[i:i + 1], obs[i + 1:i + 2],
                                rng.uniform(-1, 1, (1, *act_shape)).astype(np.float32),
                                rng.normal(size=1).astype(np.float32),
                                np.array([rng.random() < 0.01]), [{}])
    env.close()
    return model


def recipe_updates(p, total: int | None = None, random: int | None = None) -> tuple[int, int]:
    """(env steps, gradient steps) of a TD3 schedule: SB3 trains after every `train_freq`
    steps collected once more than learning_starts (= random_steps) have been."""
    total = p.random_steps + p.noise_steps + p.policy_steps if total is None else total
    random = p.random_steps if random is None else random
    rounds = total // p.train_freq - random // p.train_freq
    return total, rounds * p.gradient_steps


def set_cpus(threads: int, cpus: set[int], pin: bool) -> None:
    torch.set_num_threads(threads)
    if pin:
        os.sched_setaffinity(0, {min(cpus)} if threads == 1 else cpus)


def thread_cpus() -> list[str]:
    """Each of this process's threads' allowed CPUs (/proc), to show what the pinning did."""
    out = []
    for task in sorted(Path("/proc/self/task").iterdir()):
        for line in (task / "status").read_text().splitlines():
            if line.startswith("Cpus_allowed_list"):
                out.append(line.split()[1])
    return out


def cpu_line() -> str:
    info = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").exists() else ""
    name = next((ln.split(":", 1)[1].strip() for ln in info.splitlines()
                 if ln.startswith("model name")), platform.processor())
    flags = next((ln.split(":", 1)[1].split() for ln in info.splitlines()
                  if ln.startswith("flags")), [])
    simd = [f for f in flags if f in ("avx2", "avx512f", "avx512_vnni", "avx512_bf16", "amx_tile")]
    return f"{name}, {os.cpu_count()} CPUs, {' '.join(simd) or 'no avx2'}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--steps", type=int, default=200,
                        help="gradient steps per round at the baseline's batch (the study's 200)")
    parser.add_argument("--fill", type=int, default=5000, help="transitions in the replay buffer")
    parser.add_argument("--variants", nargs="+", default=DEFAULT_VARIANTS)
    parser.add_argument("--pin", action=argparse.BooleanOptionalAction, default=True)
    parser.add_argument("--clock", choices=["wall", "cpu"], default="wall",
                        help="the clock of the ratios and costs; the table shows both")
    args = parser.parse_args()

    study = load_config(ROOT / "config/config.yaml")
    recipes = {name: recipe_config(study, name, ROOT) for name in ("td3", "td3_paper")}
    try:
        variants = [parse_variant(spec, recipes) for spec in args.variants]
    except ValueError as err:
        parser.error(str(err))
    base = variants[0]
    samples = args.steps * base.batch
    for v in variants:
        if samples % v.batch:
            parser.error(f"{v.name}: batch {v.batch} does not divide {samples} samples a round")

    cpus = os.sched_getaffinity(0)
    # Start torch's pool on every CPU before any pinning, so its workers are not pinned.
    torch.set_num_threads(max(v.threads for v in variants))
    torch.ones(512, 512) @ torch.ones(512, 512)
    models = {}
    for v in variants:
        key = (v.recipe, v.caps)
        if key not in models:
            cfg = recipes[v.recipe]
            if not v.caps:
                cfg = load_config(merge(cfg.raw, {"td3": {"caps_temporal": 0.0,
                                                          "caps_spatial": 0.0}}))
            models[key] = filled_model(cfg, args.fill)

    def run(v: Variant) -> tuple[float, float]:
        """(wall, CPU) seconds of one round's update: CPU is the process's, every thread's."""
        set_cpus(v.threads, cpus, args.pin)
        model, steps = models[(v.recipe, v.caps)], samples // v.batch
        wall, cpu = time.perf_counter(), time.process_time()
        model.train(gradient_steps=steps, batch_size=v.batch)
        return time.perf_counter() - wall, time.process_time() - cpu

    for v in variants:  # warm-up round, untimed: first calls allocate and compile
        run(v)
    clocked: dict[str, list[tuple[float, float]]] = {v.name: [] for v in variants}
    for r in range(args.rounds):
        for v in (variants if r % 2 == 0 else variants[::-1]):
            clocked[v.name].append(run(v))
    wall = {name: [w for w, _ in rounds] for name, rounds in clocked.items()}
    cpu = {name: [c for _, c in rounds] for name, rounds in clocked.items()}
    times = wall if args.clock == "wall" else cpu
    set_cpus(1, cpus, args.pin)  # as a 1-thread variant runs: the main thread's CPUs first
    affinity = ", ".join(thread_cpus())
    set_cpus(1, cpus, False)

    print(f"CPU: {cpu_line()}; torch {torch.__version__}, "
          f"OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY', 'unset')}, "
          f"load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}; pin {args.pin} "
          f"(each thread's CPUs in a 1-thread variant: {affinity})")
    print(f"{args.rounds} rounds of {samples} samples per variant ({args.steps} gradient steps "
          f"of batch {base.batch}), replay buffer of {args.fill}; ratios and costs on the "
          f"{args.clock} clock")
    print()
    print("| variant | model | batch | threads | wall ms per gradient step, median (min-max) "
          "| CPU ms per gradient step (min-max) | us per sample | ratio per step "
          "| ratio per sample |")
    print("|---|---|---|---|---|---|---|---|---|")
    per_step, per_sample = {}, {}  # median ms; median of the rounds' ratios to the baseline
    for v in variants:
        steps = samples // v.batch
        ms = [1000 * t / steps for t in times[v.name]]
        spans = {clock: [1000 * t / steps for t in rounds[v.name]]
                 for clock, rounds in (("wall", wall), ("cpu", cpu))}
        cells = " | ".join(f"{statistics.median(x):.2f} ({min(x):.2f}-{max(x):.2f})"
                           for x in spans.values())
        pairs = list(zip(times[v.name], times[base.name], strict=True))
        step_ratio = statistics.median(t / b * args.steps / steps for t, b in pairs)
        sample_ratio = statistics.median(t / b for t, b in pairs)
        per_step[v.name] = statistics.median(ms)
        per_sample[v.name] = sample_ratio
        model = f"{v.recipe}{'' if v.caps else ', CAPS off'}"
        print(f"| {v.name} | {model} | {v.batch} | {v.threads} | {cells} "
              f"| {1000 * per_step[v.name] / v.batch:.1f} | {step_ratio:.2f} "
              f"| {sample_ratio:.2f} |")

    print()
    print("The update part of each recipe's cost, per 1000 env steps (averaged over the whole "
          "training) and per seed: the baseline's median round times each variant's ratio per "
          "sample; a larger batch takes proportionally fewer gradient steps, so the samples "
          "seen stay the recipe's:")
    print()
    base_round = statistics.median(times[base.name])
    print("| recipe | env steps | gradient steps | setting | update s per 1000 env steps "
          "| update min per seed |")
    print("|---|---|---|---|---|---|")
    # Table 2's 2000 read as episodes of env.relocate_steps steps (Fig. 10's axis, its stages
    # at episodes 1000 and 1500), and as docs/performance.md's 86-min estimate read it: that
    # many steps with RANDOM_STEPS still 1000 steps, so nearly every step updates.
    episode = study.env.relocate_steps
    paper = recipes["td3_paper"].td3
    episodes = paper.total_steps
    schedules = [
        ("td3 (the study)", "td3", *recipe_updates(recipes["td3"].td3)),
        (f"td3_paper, {paper.total_steps} steps", "td3_paper", *recipe_updates(paper)),
        (f"td3_paper, {episodes} episodes of {episode} steps, stages at episodes "
         f"{paper.random_steps} and {paper.random_steps + paper.noise_steps}", "td3_paper",
         *recipe_updates(paper, episodes * episode, paper.random_steps * episode)),
        (f"td3_paper, {episodes * episode} steps, {paper.random_steps} random", "td3_paper",
         *recipe_updates(paper, episodes * episode)),
    ]
    for label, recipe, env_steps, grad_steps in schedules:
        mine = [v for v in variants if v.recipe == recipe and v.caps]
        if not mine:
            continue
        today = next((v for v in mine if v.batch == recipes[recipe].td3.batch_size
                      and v.threads == 1), None)
        same_batch = [v for v in mine if v.batch == recipes[recipe].td3.batch_size]
        rows = [("today", today),
                ("cheapest, same updates", min(same_batch, key=lambda v: per_sample[v.name],
                                               default=None)),
                ("cheapest per sample", min(mine, key=lambda v: per_sample[v.name]))]
        for setting, v in rows:
            if v is None:
                continue
            recipe_samples = grad_steps * recipes[recipe].td3.batch_size
            steps = recipe_samples / v.batch
            seconds = recipe_samples / samples * base_round * per_sample[v.name]
            print(f"| {label} | {env_steps} | {steps:.0f} | {setting}: {v.name} "
                  f"| {1000 * seconds / env_steps:.1f} | {seconds / 60:.1f} |")


if __name__ == "__main__":
    main()
