# Reference for docs/ppo.md: stable-baselines3 on CartPole-v1 with the rl-zoo
# hyperparameters that `PpoConfig::cartpole_zoo()` mirrors. Run with a Python that has
# torch, stable-baselines3 and gymnasium, e.g. the venv scripts/libtorch.sh made:
#   ~/.cache/ris-uav/torch-2.13.0/venv/bin/pip install stable-baselines3 gymnasium
#   ~/.cache/ris-uav/torch-2.13.0/venv/bin/python crates/ppo/scripts/sb3_cartpole.py SEED
#
# SB3 PPO on CartPole-v1 with rl-zoo hyperparameters; reports the first env step at
# which the rolling mean of the last 20 episode returns reaches 475, and throughput.
import sys, time, collections
import torch
torch.set_num_threads(1)
import gymnasium as gym
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.callbacks import BaseCallback

def lin(v):
    return lambda f: f * v

class Goal(BaseCallback):
    def __init__(self):
        super().__init__()
        self.recent = collections.deque(maxlen=20)
        self.reached = None
        self.t0 = time.time()
    def _on_step(self):
        for info in self.locals["infos"]:
            if "episode" in info:
                self.recent.append(info["episode"]["r"])
        if self.reached is None and len(self.recent) == 20 and sum(self.recent) / 20 >= 475:
            self.reached = (self.num_timesteps, time.time() - self.t0)
            return False
        return True

seed = int(sys.argv[1])
env = make_vec_env("CartPole-v1", n_envs=8, seed=seed)
model = PPO("MlpPolicy", env, n_steps=32, batch_size=256, gae_lambda=0.8, gamma=0.98,
            n_epochs=20, ent_coef=0.0, learning_rate=lin(1e-3), clip_range=lin(0.2),
            seed=seed, device="cpu", verbose=0)
cb = Goal()
t0 = time.time()
model.learn(total_timesteps=100_000, callback=cb)
wall = time.time() - t0
print(f"seed {seed}: reached {cb.reached}, {model.num_timesteps} steps in {wall:.1f} s = {model.num_timesteps / wall:.0f} steps/s")
