"""Outside learners train one policy shared by the fleet's agents: PettingZoo's
parallel env through SuperSuit's parameter-sharing wrappers into
stable-baselines3's PPO."""

import numpy as np
import pytest

import ris_uav

sb3 = pytest.importorskip("stable_baselines3")
ss = pytest.importorskip("supersuit")

SMALL_FLEET = {"devices": {"count": 20}, "time": {"horizon_slots": 30}}


def test_sb3_ppo_trains_a_shared_policy_through_supersuit():
    import torch

    torch.set_num_threads(1)
    env = ris_uav.parallel_env(config=SMALL_FLEET, uavs=3)
    # SB3's PPO does not mask: it reads the observation part (under the
    # default shield, a move the mask forbids keeps the UAV in place).
    env = ss.observation_lambda_v0(
        env, lambda obs, space: obs["observation"], lambda space: space["observation"]
    )
    vec = ss.pettingzoo_env_to_vec_env_v1(env)
    assert vec.num_envs == 3, "one vector slot per agent"
    vec = ss.concat_vec_envs_v1(vec, 1, num_cpus=0, base_class="stable_baselines3")
    # No `seed=` for PPO: it would call the vector env's `seed()`, which
    # SuperSuit's ConcatVecEnv (3.11) does not have; torch is seeded instead.
    torch.manual_seed(0)
    model = sb3.PPO("MlpPolicy", vec, n_steps=30, batch_size=45, n_epochs=1, device="cpu")
    model.learn(total_timesteps=180)
    assert model.num_timesteps >= 180
    obs = vec.reset()
    row = ris_uav.parallel_env(config=SMALL_FLEET).observation_space("uav_0")["observation"]
    assert obs.shape == (3, row.shape[0])
    actions, _ = model.predict(obs, deterministic=True)
    assert actions.shape == (3,) and all(0 <= a < 5 for a in actions)
    _, rewards, _, _ = vec.step(actions)
    assert len(set(np.round(rewards, 9))) == 1, "the reward is shared"
