"""Throughput of ris_uav from Python (docs/python.md, "Speed").

    ./scripts/python.sh python crates/python/bench/bench_env.py [--quick]

Prints steps per second of: RisUav-v0 (a single env, directly and through
gymnasium.make's wrappers), the numpy + Gymnasium implementation of the same
MDP in numpy_env.py (after checking that it plays the same slots), the vector
env with 16 envs, and SB3 PPO (MlpPolicy) training on RisUav-v0. Each number
is the median of `--repeats` runs.

Actions: "random" is `action_space.sample()` each step (most scheduled devices
are asleep, so most slots solve no phase problem), "pre-sampled" the same drawn
before the clock starts (the environment's own cost), "masked" a random move
and up to C random devices among those that can send (a phase problem of up to
3 devices almost every slot, as a learner that follows the mask makes).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import gymnasium as gym
import numpy as np

import ris_uav

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from numpy_env import NumpyRisUavEnv  # noqa: E402


def rate(run, repeats):
    """Median of `repeats` runs of `run()` -> (steps, seconds), in steps/s."""
    rates = []
    for _ in range(repeats):
        steps, seconds = run()
        rates.append(steps / seconds)
    return statistics.median(rates), min(rates), max(rates)


def masked(rng, mask, channels):
    """A random move and up to C random devices among those that can send."""
    devices = len(mask)
    chosen = rng.permutation(np.flatnonzero(mask))[:channels]
    action = np.full(1 + channels, devices, dtype=np.int64)
    action[0] = rng.integers(5)
    action[1:1 + len(chosen)] = chosen
    return action


def single(env, steps, actions):
    """`actions`: "random" (action_space.sample()), "pre-sampled" (the same,
    drawn before the clock starts) or "masked" (random awake devices)."""
    env.action_space.seed(0)
    rng = np.random.default_rng(0)
    _, info = env.reset(seed=0)
    channels = len(env.action_space.nvec) - 1 if actions == "masked" else 0
    drawn = [env.action_space.sample() for _ in range(steps)] if actions == "pre-sampled" else None
    start = time.perf_counter()
    for k in range(steps):
        if actions == "masked":
            action = masked(rng, info["action_mask"], channels)
        elif drawn is not None:
            action = drawn[k]
        else:
            action = env.action_space.sample()
        _, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            _, info = env.reset()
    return steps, time.perf_counter() - start


def vector(vec, steps, actions):
    """As `single`, for all environments at once (masked: vectorised)."""
    vec.action_space.seed(0)
    rng = np.random.default_rng(0)
    _, info = vec.reset(seed=0)
    n = vec.num_envs
    devices = vec.single_action_space.nvec[1] - 1
    channels = len(vec.single_action_space.nvec) - 1
    drawn = [vec.action_space.sample() for _ in range(steps)] if actions == "pre-sampled" else None
    start = time.perf_counter()
    for k in range(steps):
        if actions == "masked":
            mask = info["action_mask"]
            scores = np.where(mask, rng.random(mask.shape), -1.0)
            top = np.argsort(-scores, axis=1)[:, :channels]
            schedule = np.where(np.take_along_axis(mask, top, 1), top, devices)
            action = np.column_stack([rng.integers(0, 5, n), schedule])
        elif drawn is not None:
            action = drawn[k]
        else:
            action = vec.action_space.sample()
        *_, info = vec.step(action)
    return steps * n, time.perf_counter() - start


def same_mdp(episodes=2):
    """Max differences between numpy_env and RisUavEnv on the same worlds
    and masked random actions (a phase problem almost every slot):
    (relative bits, observation, slots whose rewards differ, slots with bits)."""
    bits_diff = obs_diff = 0.0
    reward_slots = sending = 0
    rng = np.random.default_rng(1)
    for seed in range(episodes):
        ours = ris_uav.RisUavEnv("paper")
        _, info = ours.reset(seed=seed)
        theirs = NumpyRisUavEnv(scenario=ours.scenario())
        theirs.reset(seed=seed)
        for _ in range(100):
            a = masked(rng, info["action_mask"], 3)
            o1, r1, _, _, info = ours.step(a)
            o2, r2, _, _, i2 = theirs.step(a)
            bits_diff = max(bits_diff, abs(info["bits"] - i2["bits"]) / max(1.0, info["bits"]))
            obs_diff = max(obs_diff, float(np.max(np.abs(o1 - o2))))
            reward_slots += int(r1 != r2)
            sending += int(info["bits"] > 0)
    return bits_diff, obs_diff, reward_slots, sending


def sb3_ppo(steps, schedule):
    """SB3 PPO (MlpPolicy, one torch thread) learning on RisUav-v0 (paper):
    "defaults" is SB3's (one env, 2048-step rollouts, minibatches of 64, 10
    epochs); "ours" is the schedule of the Rust PPO's `PpoConfig::ris_uav()`
    (8 envs x 100 steps, minibatches of 400, 4 epochs: 8 updates per 800
    steps)."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.env_util import make_vec_env

    torch.set_num_threads(1)
    if schedule == "defaults":
        env = gym.make("RisUav-v0", preset="paper")
        model = PPO("MlpPolicy", env, seed=0, device="cpu")
    else:
        env = make_vec_env("RisUav-v0", n_envs=8, seed=0, env_kwargs={"preset": "paper"})
        model = PPO("MlpPolicy", env, n_steps=100, batch_size=400, n_epochs=4, gamma=0.9,
                    gae_lambda=0.9, ent_coef=0.0, max_grad_norm=5.0, seed=0, device="cpu")
    start = time.perf_counter()
    model.learn(total_timesteps=steps)
    return steps, time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer steps (a smoke run)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--skip-sb3", action="store_true")
    args = parser.parse_args()
    scale = 0.1 if args.quick else 1.0
    n = lambda k: max(1, int(k * scale))  # noqa: E731
    r = args.repeats

    def show(name, result, extra=""):
        median, lo, hi = result
        print(f"{name:<58} {median:>10,.0f} steps/s  ({lo:,.0f}-{hi:,.0f}){extra}", flush=True)

    print(f"ris_uav {ris_uav.__version__}, BCD kernel: {ris_uav.simd_kernel()}, "
          f"{os.cpu_count()} cores, median of {r} runs (min-max)")
    env = ris_uav.RisUavEnv("paper")
    for actions in ("random", "pre-sampled", "masked"):
        show(f"RisUavEnv (paper), {actions} actions", rate(lambda: single(env, n(20000), actions), r))
    made = gym.make("RisUav-v0", preset="paper")
    show('gymnasium.make("RisUav-v0"), random actions', rate(lambda: single(made, n(20000), "random"), r))
    traj = ris_uav.RisUavEnv("paper", action_space="trajectory")
    show('RisUavEnv (paper, "trajectory"), random moves', rate(lambda: single(traj, n(20000), "random"), r))

    bits, obs, rewards, sending = same_mdp()
    print(f"numpy env vs RisUavEnv, 2 shared worlds x 100 slots of masked actions ({sending} "
          f"slots with senders): max relative bits difference {bits:.1e}, max observation "
          f"difference {obs:.1e}, rewards differ in {rewards} slots")
    numpy_env = NumpyRisUavEnv()
    show("numpy + Gymnasium env (paper), random actions", rate(lambda: single(numpy_env, n(2000), "random"), r))
    show("numpy + Gymnasium env (paper), masked actions", rate(lambda: single(numpy_env, n(300), "masked"), r))

    for threads in (1, 2):
        vec = ris_uav.VecRisUavEnv(16, "paper", threads=threads)
        for actions in ("random", "pre-sampled", "masked"):
            show(f"VecRisUavEnv(16, threads={threads}), {actions} actions",
                 rate(lambda: vector(vec, n(4000), actions), r))
        vec.close()

    if not args.skip_sb3:
        for schedule in ("defaults", "ours"):
            show(f"SB3 PPO MlpPolicy learn() on RisUav-v0, {schedule} schedule",
                 rate(lambda: sb3_ppo(n(20480) if schedule == "defaults" else n(24000), schedule), r))


if __name__ == "__main__":
    main()
