"""Train a PPO policy on the vectorized point-mass environment with stable-baselines3 (a sketch
to start from; not run in CI).

    pip install ./python gymnasium stable-baselines3
    python examples/python/train_ppo.py --steps 2000000
"""

import argparse

import gymnasium as gym
import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor

import soar.envs

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--scenario", default="scenarios/thesis-albatross-uav-log-shear.ron")
parser.add_argument("--steps", type=int, default=2_000_000)
parser.add_argument("--envs", type=int, default=16)
args = parser.parse_args()

settings = dict(
    scenario=args.scenario,
    time_limit_s=120.0,
    observe_wind=True,
    termination_reward=-50.0,  # a crash costs more than any glide loses
    randomize_height_m=5.0,
    randomize_airspeed_mps=2.0,
    randomize_heading_deg=30.0,
)
# stable-baselines3 has its own vector API; its DummyVecEnv over gymnasium envs is simplest. For
# throughput, soar.envs.DynamicSoaringVectorEnv steps all aircraft in one Rust call.
venv = VecMonitor(DummyVecEnv([lambda: gym.make("soar/DynamicSoaring-v0", **settings)] * args.envs))
model = PPO("MlpPolicy", venv, n_steps=512, batch_size=2048, gamma=0.995, verbose=1)
model.learn(total_timesteps=args.steps)
model.save("ppo-dynamic-soaring")

env = gym.make("soar/DynamicSoaring-v0", **settings)
observation, info = env.reset(seed=0)
start_j, done = info["energy_air_j"], False
while not done:
    action, _ = model.predict(observation, deterministic=True)
    observation, _, terminated, truncated, info = env.step(action)
    done = terminated or truncated
print(f"PPO flew {info['time_s']:.1f} s ({info['termination'] or 'time limit'}), "
      f"energy {start_j:.0f} J -> {info['energy_air_j']:.0f} J")
