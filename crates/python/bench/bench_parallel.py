"""Throughput of the fleet as a PettingZoo ParallelEnv from Python
(docs/python.md, "Speed").

    ./scripts/python.sh python crates/python/bench/bench_parallel.py [--uavs 4]

Plays whole episodes of ``ris_uav.parallel_env`` on the ``multi-uav`` preset
(100 devices, M = 100, C = 3 per UAV) with ``--uavs`` UAVs, every agent
moving at random among the moves its mask allows, and prints agent-steps per
second (one agent's move in one slot) and env steps per second, each the
median of ``--repeats`` runs of ``--episodes`` episodes. The actions are
drawn while playing, from the observations' masks, as a learner would.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

import ris_uav


def run(uavs: int, episodes: int, seed: int) -> tuple:
    env = ris_uav.parallel_env("multi-uav", uavs=uavs)
    rng = np.random.default_rng(seed)
    steps = 0
    start = time.perf_counter()
    for k in range(episodes):
        obs, _ = env.reset(seed=seed + k)
        while env.agents:
            actions = {}
            for agent in env.agents:
                mask = obs[agent]["action_mask"]
                allowed = np.flatnonzero(mask)
                actions[agent] = int(allowed[rng.integers(len(allowed))])
            obs, *_ = env.step(actions)
            steps += 1
    elapsed = time.perf_counter() - start
    return steps * uavs / elapsed, steps / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--uavs", type=int, default=4)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    runs = [run(args.uavs, args.episodes, 1000 * r) for r in range(args.repeats)]
    agent_steps = statistics.median(r[0] for r in runs)
    env_steps = statistics.median(r[1] for r in runs)
    print(
        f"parallel_env multi-uav, U = {args.uavs}: {agent_steps:,.0f} agent-steps/s "
        f"({env_steps:,.0f} env steps/s), median of {args.repeats} x {args.episodes} episodes"
    )


if __name__ == "__main__":
    main()
