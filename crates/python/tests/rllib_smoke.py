"""RLlib trains one policy shared by the fleet's agents: ``ris_uav.parallel_env``
through RLlib's PettingZoo wrapper, PPO for two iterations on the local
machine (no remote workers). Run by ``scripts/rllib-smoke.sh`` in a venv of
its own (RLlib pins another gymnasium than the test venv)."""

import ray
import supersuit as ss
from ray.rllib.algorithms.ppo import PPOConfig
from ray.rllib.env.wrappers.pettingzoo_env import ParallelPettingZooEnv
from ray.tune.registry import register_env

import ris_uav

SMALL_FLEET = {"devices": {"count": 20}, "time": {"horizon_slots": 30}}


def fleet(_config):
    env = ris_uav.parallel_env(config=SMALL_FLEET, uavs=3)
    # RLlib's default model reads a Box: the observation part (under the
    # default shield, a move the mask forbids keeps the UAV in place).
    env = ss.observation_lambda_v0(
        env, lambda obs, space: obs["observation"], lambda space: space["observation"]
    )
    return ParallelPettingZooEnv(env)


def main():
    register_env("ris_uav_fleet", fleet)
    ray.init(num_cpus=1, include_dashboard=False, log_to_driver=False)
    try:
        config = (
            PPOConfig()
            .environment("ris_uav_fleet")
            .multi_agent(policies={"shared"}, policy_mapping_fn=lambda agent, *a, **k: "shared")
            .env_runners(num_env_runners=0)
            .training(train_batch_size=180, minibatch_size=60, num_epochs=1)
            .debugging(seed=0)
        )
        algo = config.build_algo()
        sampled = []
        for _ in range(2):
            result = algo.train()
            sampled.append(result["env_runners"]["num_env_steps_sampled_lifetime"])
        assert sampled[0] >= 180 and sampled[1] >= sampled[0] + 180, sampled
        assert algo.get_module("shared") is not None
        print(f"rllib: 2 PPO iterations of one shared policy, {sampled[-1]:.0f} env steps")
        algo.stop()
    finally:
        ray.shutdown()


if __name__ == "__main__":
    main()
