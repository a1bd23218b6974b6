"""PD and a trained TD3 policy in TD3's own training env, on the same placements: whose return
is higher under the reward TD3 was trained on?

    nice -n 10 python -m research.training_env_return --variant G_moving_dense_caps_stack2 \
        [--variants research/td3_variants.yaml] [--model results/variants/NAME/seed0/model.zip]
        [--episodes 40] [--seed 0]
    nice -n 10 python -m research.training_env_return --config config/config.yaml OVERLAY.yaml \
        [--controller td3|td3_paper] --model results/controller/td3/seed0/model.zip

This separates the two ways TD3 can lose to PD. If PD's return in the training env is higher
than the policy's, TD3 did not find what its reward asks for (an optimisation failure: more
steps, other updates or another exploration could help); if the policy's is as high or higher,
the reward asks for something else than what the rollouts measure, and no training budget fixes
that. Episode k is reset with seed (seed + k) for every controller, so the placements and the
moving cars' paths are the same; the projected boxes draw their noise from the same seed.

The variant's config is the one research/td3_variant.py trains it with (research.kept's
read_variants and its variant_config: config/config.yaml, the variants file's base, the
variant's set), or, with --config, the workflow's: the files merged in order as Snakemake's
--configfile merges them, and the recipe `--controller` trains with (`recipe_config`). For a
residual policy (td3.action residual) PD's action is the zero correction, which flies PD's own
command; a td3.privileged_critic's critics are read with the env's truth appended, as they were
trained. Printed per controller: the mean undiscounted and discounted (td3.gamma) return
per episode, the episodes that lost the car, the mean of the dense reward's terms and of |s1|
and |s2|.

Then, on the states the policy visits (PD shadowing it on the same boxes), where the
optimisation fails: its critic's value of the policy's own action against the discounted
return that followed (the critic's bias; the tail after a truncation bootstrapped with the
critic, as TD3 does), and the critic's value of PD's action there against the policy's. A
critic that prefers PD's action on many states has an actor that does not climb it; a critic
that prefers the policy's action while PD returns more is wrong about PD's actions, which
training never tried. With --branches N, that is checked on N states without the critic: at a
random step of an episode, the policy's action or PD's is flown, then the policy to the end
(a fresh env of the same seed for each branch, so both see the same placement and box noise up
to that step), and the discounted returns are compared with the critic's guess of their
difference; once with the policy flying the steps before (its own states: could TD3's greedy
step gain there?), once with PD flying them (PD's states: by the performance difference lemma,
J(PD) - J(policy) is the discounted sum of exactly this advantage along PD's flights, so it is
where PD's better return comes from, and where the critic has to see it).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import torch

from research.kept import read_variants
from research.td3_variant import variant_config
from vtd3.config import TD3_CONTROLLERS, load_config, merge, read_yaml, recipe_config
from vtd3.control.pd import PDController
from vtd3.control.td3 import TD3Controller, action_for_command, residual_base
from vtd3.loop.evaluation import make_training_perception
from vtd3.rl.env import VisualTrackingEnv

ROOT = Path(__file__).resolve().parents[1]


def variant_of(variants: Path, name: str):
    """The config research.td3_variant trains `name` with (the perception plays no part here)."""
    by_name = {v["name"]: v["set"] for v in read_variants(variants)}
    if name not in by_name:
        raise SystemExit(f"--variant {name!r} is not in {variants}; it has {sorted(by_name)}")
    return variant_config(by_name[name], "oracle")


def workflow_config(files: list[Path], controller: str):
    """The config the workflow trains `controller` with from `files` merged in order."""
    raw: dict = {}
    for path in files:
        raw = merge(raw, read_yaml(path))
    return recipe_config(load_config(raw), controller, ROOT)


def add_config_source(parser: argparse.ArgumentParser) -> None:
    """--variant (of --variants) or --config (the workflow's files) with --controller: where a
    diagnosis takes the config the model was trained with."""
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument("--variant", help="a variant of --variants")
    source.add_argument("--config", type=Path, nargs="+",
                        help="the workflow's config files, merged in order")
    parser.add_argument("--controller", choices=TD3_CONTROLLERS, default="td3",
                        help="with --config: whose recipe the model was trained with")


def action_of(command: np.ndarray, last: np.ndarray, cfg, base: np.ndarray) -> np.ndarray:
    """The env action that makes it fly `command` (m/s) after `last`, in any action mode;
    `base` is PD's command for the state, which a residual action corrects."""
    return action_for_command(command, last, cfg.sim.max_speed, cfg.td3, base)


def critic_input(cfg, observation: np.ndarray, info: dict) -> np.ndarray:
    """What the policy's critics read for `observation`: with td3.privileged_critic the env's
    truth (`info`'s) after it."""
    if not cfg.td3.privileged_critic:
        return observation
    return np.concatenate([observation, info["privileged"]]).astype(np.float32)


def episodes(cfg, controller, inputs: dict, seed: int, count: int) -> dict[str, float]:
    """Fly `controller` through `count` training episodes; the means over them."""
    env = VisualTrackingEnv(cfg, make_training_perception(cfg, inputs, seed))
    base = PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed)
    gamma = cfg.td3.gamma
    returns, discounted, lost, rows = [], [], 0, []
    for k in range(count):
        state, _ = env.reset(seed=seed + k)
        controller.reset()
        base.reset()
        last = np.zeros(2)
        total = value = 0.0
        for t in range(cfg.env.relocate_steps):
            seen = tuple(float(s) for s in state)
            command = controller.act(seen)
            state, reward, terminated, truncated, info = env.step(
                action_of(command, last, cfg, base.act(seen)))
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


def q_value(td3: TD3Controller, observations, actions=None) -> np.ndarray:
    """The policy's first critic at (observation, action) rows; with no actions, at the
    actor's own: the state's value under the policy, as TD3 bootstraps a truncation."""
    obs = torch.as_tensor(np.asarray(observations), dtype=torch.float32)
    with torch.no_grad():
        act = td3.model.actor(obs) if actions is None else torch.as_tensor(
            np.asarray(actions), dtype=torch.float32)
        return td3.model.critic(obs, act)[0].squeeze(1).numpy()


def critic_check(cfg, td3: TD3Controller, pd: PDController, inputs: dict, seed: int,
                 count: int) -> dict[str, float]:
    """The policy's critic on the policy's own states (module docstring), over `count`
    episodes with the same placements as `episodes`."""
    env = VisualTrackingEnv(cfg, make_training_perception(cfg, inputs, seed))
    gamma = cfg.td3.gamma
    observations, own, pds, to_go = [], [], [], []
    tails = []  # (first index of the episode, its length, the observation after its last step)
    for k in range(count):
        state, info = env.reset(seed=seed + k)
        td3.reset()
        pd.reset()
        last = np.zeros(2)
        rewards, start, tail = [], len(observations), None
        for _ in range(cfg.env.relocate_steps):
            seen = tuple(float(s) for s in state)
            command, pd_command = td3.act(seen), pd.act(seen)
            observations.append(critic_input(cfg, td3.observation, info))
            own.append(action_of(command, last, cfg, pd_command))
            pds.append(action_of(pd_command, last, cfg, pd_command))
            state, reward, terminated, truncated, info = env.step(own[-1])
            last = info["command"]
            rewards.append(reward)
            if terminated:
                break
            if truncated:
                td3.act(tuple(float(s) for s in state))
                tail = critic_input(cfg, td3.observation, info)
                break
        returns = np.zeros(len(rewards))
        running = 0.0
        for t in reversed(range(len(rewards))):
            running = rewards[t] + gamma * running
            returns[t] = running
        to_go.extend(returns)
        tails.append((start, len(rewards), tail))
    env.close()
    q_own, q_pd = q_value(td3, observations, own), q_value(td3, observations, pds)
    target = np.array(to_go)
    for start, length, tail in tails:  # a truncated episode's value goes on past its end
        if tail is not None:
            tail_q = float(q_value(td3, tail[None])[0])
            target[start:start + length] += gamma ** np.arange(length, 0, -1) * tail_q
    return {"states": len(target), "q_own": float(q_own.mean()),
            "returned": float(target.mean()), "prefers_pd": float((q_pd > q_own).mean()),
            "pd_minus_own": float((q_pd - q_own).mean())}


def branch_return(cfg, td3: TD3Controller, pd: PDController, inputs: dict, seed: int,
                  lead: str, deviate_at: int, take_pd: bool
                  ) -> tuple[float, np.ndarray, np.ndarray] | None:
    """The discounted return from step `deviate_at` of the episode of `seed`: `lead` ("pd" or
    "policy") flies the steps before it, PD's command (`take_pd`) or the policy's that step,
    the policy the rest; with the policy's observation and both actions (policy's, PD's) at
    that step. A truncated episode's tail is the critic's value. None where the car is lost
    before that step."""
    env = VisualTrackingEnv(cfg, make_training_perception(cfg, inputs, seed))
    state, info = env.reset(seed=seed)
    td3.reset()
    pd.reset()
    last = np.zeros(2)
    gamma, value, at = cfg.td3.gamma, 0.0, None
    for t in range(cfg.env.relocate_steps):
        seen = tuple(float(s) for s in state)
        command, pd_command = td3.act(seen), pd.act(seen)
        if t == deviate_at:
            at = (critic_input(cfg, td3.observation, info),
                  action_of(command, last, cfg, pd_command),
                  action_of(pd_command, last, cfg, pd_command))
        if (t < deviate_at and lead == "pd") or (t == deviate_at and take_pd):
            command = pd_command
            td3.flew(command)
        state, reward, terminated, truncated, info = env.step(
            action_of(command, last, cfg, pd_command))
        last = info["command"]
        if t >= deviate_at:
            value += gamma ** (t - deviate_at) * reward
        if terminated:
            break
        if truncated:
            td3.act(tuple(float(s) for s in state))
            tail = critic_input(cfg, td3.observation, info)
            value += gamma ** (t + 1 - deviate_at) * float(q_value(td3, tail[None])[0])
            break
    env.close()
    if at is None:
        return None
    return value, at[0], np.stack(at[1:])


def one_step_deviations(cfg, td3: TD3Controller, pd: PDController, inputs: dict, seed: int,
                        count: int, lead: str) -> dict[str, float]:
    """PD's action at one step against the policy's, by rollouts and by the critic, on `count`
    episodes (seed + k) at a step drawn uniformly from the first half of each, `lead` flying
    the steps before it."""
    steps = np.random.default_rng(seed).integers(0, cfg.env.relocate_steps // 2, count)
    true, guessed = [], []
    for k, deviate_at in enumerate(steps):
        own = branch_return(cfg, td3, pd, inputs, seed + k, lead, int(deviate_at), False)
        if own is None:
            continue
        own, obs, actions = own
        with_pd = branch_return(cfg, td3, pd, inputs, seed + k, lead, int(deviate_at), True)[0]
        q = q_value(td3, np.stack([obs, obs]), actions)
        true.append(with_pd - own)
        guessed.append(float(q[1] - q[0]))
    true, guessed = np.array(true), np.array(guessed)
    return {"count": len(true), "mean": float(true.mean()),
            "sem": float(true.std(ddof=1) / np.sqrt(len(true))),
            "better": float((true > 0).mean()), "guessed": float(np.mean(guessed)),
            "agree": float((np.sign(true) == np.sign(guessed)).mean())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--variants", type=Path, default=ROOT / "research/td3_variants.yaml")
    add_config_source(parser)
    parser.add_argument("--model", type=Path, help="default: results/variants/VARIANT/seedN")
    parser.add_argument("--episodes", type=int, default=40)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--branches", type=int, default=0,
                        help="states on which to fly PD's action once, then the policy")
    parser.add_argument("--box-noise", default=str(ROOT / "results/detector/box_noise.json"))
    args = parser.parse_args()

    if args.config:
        if args.model is None:
            raise SystemExit("--config needs --model, the trained model.zip")
        cfg, label = workflow_config(args.config, args.controller), args.controller
    else:
        cfg, label = variant_of(args.variants, args.variant), args.variant
    if cfg.env.box != "projected":
        raise SystemExit(f"{label} trains on rendered frames (env.box {cfg.env.box!r}); this "
                         "check flies the fast path only")
    model = args.model or ROOT / f"results/variants/{args.variant}/seed{args.seed}/model.zip"
    inputs = {"box_noise": args.box_noise}
    controllers = {
        "pd": PDController(cfg.pd, cfg.sim.control_period_s, cfg.sim.max_speed),
        "td3": TD3Controller(model, cfg.sim.max_speed, cfg.td3, residual_base(cfg),
                             period_s=cfg.sim.control_period_s),
    }
    print(f"{label} (td3.action {cfg.td3.action}), model {model}, {args.episodes} episodes of "
          f"at most {cfg.env.relocate_steps} steps from seed {args.seed}, reward "
          f"{cfg.reward.form}")
    for name, controller in controllers.items():
        m = episodes(cfg, controller, inputs, args.seed, args.episodes)
        print(f"{name:4s} return {m['return']:9.2f}  discounted {m['discounted']:9.2f}  "
              f"lost {m['lost']:3d}  Rerror {m['Rerror']:.3f}  Rchange {m['Rchange']:.4f}  "
              f"|s1| {m['s1']:.3f}  |s2| {m['s2']:.3f}", flush=True)
    c = critic_check(cfg, controllers["td3"], controllers["pd"], inputs, args.seed,
                     args.episodes)
    print(f"critic on the policy's {c['states']} states: Q(s, policy) {c['q_own']:.2f} against "
          f"the discounted return that followed {c['returned']:.2f}; Q(s, PD's action) above "
          f"Q(s, policy) on {100 * c['prefers_pd']:.0f} % of them, by {c['pd_minus_own']:+.3f} "
          "on average", flush=True)
    for lead in ("policy", "pd") if args.branches else ():
        d = one_step_deviations(cfg, controllers["td3"], controllers["pd"], inputs, args.seed,
                                args.branches, lead)
        print(f"PD's action once, then the policy, on {d['count']} states {lead} flew to: the "
              f"discounted return changes by {d['mean']:+.3f} +- {d['sem']:.3f} (s.e.), up on "
              f"{100 * d['better']:.0f} % of them; the critic guessed {d['guessed']:+.3f}, with "
              f"the sign right on {100 * d['agree']:.0f} %", flush=True)


if __name__ == "__main__":
    main()
