"""stable-baselines3 trains on RisUav-v0."""

import gymnasium as gym
import numpy as np
import pytest

import ris_uav  # noqa: F401  (registers RisUav-v0)

sb3 = pytest.importorskip("stable_baselines3")


def test_sb3_env_checker_passes():
    from stable_baselines3.common.env_checker import check_env

    check_env(gym.make("RisUav-v0", preset="paper").unwrapped)


def test_ppo_runs_2048_steps_on_risuav_v0():
    import torch

    torch.set_num_threads(1)
    env = gym.make("RisUav-v0", preset="paper")
    model = sb3.PPO("MlpPolicy", env, n_steps=2048, batch_size=256, n_epochs=2, seed=0, device="cpu")
    model.learn(total_timesteps=2048)
    assert model.num_timesteps == 2048
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(action)
    assert np.isfinite(env.step(action)[1])
