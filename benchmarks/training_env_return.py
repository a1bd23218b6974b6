"""PD and a trained TD3 policy in TD3's own training env, on the same placements: whose return
is higher under the reward TD3 was trained on?

    nice -n 10 python benchmarks/training_env_return.py --variant G_moving_dense_caps_stack2 \
        [--variants benchmarks/td3_variants.yaml] [--model results/variants/NAME/seed0/model.zip]
        [--episodes 40] [--seed 0]

This separates the two ways TD3 can lose to PD. If PD's return in the training env is higher
than the policy's, TD3 did not find what its reward asks for (an optimisation failure: more
steps, other updates or another exploration could help); if the policy's is as high or higher,
the reward asks for something else than what the rollouts measure, and no training budget fixes
that. Episode k is reset with seed (seed + k) for every controller, so the placements and the
moving cars' paths are the same; the projected boxes draw their noise from the same seed.

The variant's config is the one benchmarks/td3_variant.py trains it with (its read_variants and
variant_config: config/config.yaml, the variants file's base, the variant's set). Printed per
controller: the mean undiscounted and discounted (td3.gamma) return per episode, the episodes
that lost the car, the mean of the dense reward's terms and of |s1| and |s2|.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from td3_variant import read_variants, variant_config

from vtd3.control.pd import PDController
from vtd3.control.td3 import TD3Controller
from vtd3.env import VisualTrackingEnv
from vtd3.evaluation import make_training_perception

ROOT = Path(__file__).resolve().parents[1]


def variant_of(variants: Path, name: str):
    """The config td3_variant.py trains `name` with (the perception plays no part here)."""
    by_name = {v["name"]: v["set"] for v in read_variants(variants)}
    if name not in by_name:
        raise SystemExit(f"--variant {name!r} is not in {variants}; it has {sorted(by_name)}")
    return variant_config(by_name[name], "oracle")


def action_of(command: np.ndarray, last: np.ndarray, cfg) -> np.ndarray:
    """The env action that makes it fly `command` (m/s) after `last`, in either action mode."""
    if cfg.td3.action == "increment":
        return (command - last) / (cfg.td3.max_increment * cfg.sim.max_speed)
    return command / cfg.sim.max_speed


def episodes(cfg, controller, inputs: dict, seed: int, count: int) -> dict[str, float]:
    """Fly `controller` through `count` training episodes; the means over them."""
    env = VisualTrackingEnv(cfg, make_training_perception(cfg, inputs, seed))
    gamma = cfg.td3.gamma
    returns, discounted, lost, rows = [], [], 0, []
    for k in range(count):
        state, _ = env.reset(seed=seed + k)
        controller.reset()
        last = np.zeros(2)
        total = value = 0.0
        for t in range(cfg.env.relocate_steps):
            command = controller.act(tuple(float(s) for s in state))
            state, reward, terminated, truncated, info = env.step(action_of(command, last, cfg))
            last = info["command"]
            total += reward
            value += gamma ** t * reward
            if terminated:
                lost += 1
                break
            rows.append((info["Rerror"], info["Rchange"], abs(info["s1"]), abs(info["s2"])))
            if truncated:
                break
        returns.append(total)
        discounted.append(value)
    env.close()
    Rerror, Rchange, s1, s2 = np.mean(rows, axis=0)
    return {"return": float(np.mean(returns)), "discounted": float(np.mean(discounted)),
            "lost": lost, "Rerror": Rerror, "Rchange": Rchange, "s1": s1, "s2": s2}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=Path, default=ROOT / "benchmarks/td3_variants.yaml")
    parser.add_argument("--variant", required=True)
    parser.add_argument("--model", type=Path, help="default: results/variants/VARIANT/seedN")
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--box-noise", default=str(ROOT / "results/detector/box_noise.json"))
    args = parser.parse_args()

    cfg = variant_of(args.variants, args.variant)
    if cfg.env.box != "projected":
        raise SystemExit(f"variant {args.variant} trains on rendered frames (env.box "
                         f"{cfg.env.box!r}); this check flies the fast path only")
    model = args.model or ROOT / f"results/variants/{args.variant}/seed{args.seed}/model.zip"
    inputs = {"box_noise": args.box_noise}
    controllers = {
        "pd": PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed),
        "td3": TD3Controller(model, cfg.sim.max_speed, cfg.td3),
    }
    print(f"variant {args.variant}, model {model}, {args.episodes} episodes of at most "
          f"{cfg.env.relocate_steps} steps from seed {args.seed}, reward {cfg.reward.form}")
    for name, controller in controllers.items():
        m = episodes(cfg, controller, inputs, args.seed, args.episodes)
        print(f"{name:4s} return {m['return']:9.2f}  discounted {m['discounted']:9.2f}  "
              f"lost {m['lost']:3d}  Rerror {m['Rerror']:.3f}  Rchange {m['Rchange']:.4f}  "
              f"|s1| {m['s1']:.3f}  |s2| {m['s2']:.3f}", flush=True)


if __name__ == "__main__":
    main()
