"""soar's own dynamic-soaring cycle controller flying the Gymnasium environment through its
actions: a scripted expert that soars (and a baseline for learned policies).

    pip install ./python gymnasium
    python examples/python/expert_policy.py [--seconds 300]
"""

import argparse

import gymnasium as gym
import numpy as np

import soar.envs  # registers soar/DynamicSoaring-v0
from soar.envs import CycleExpert

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--scenario", default="scenarios/thesis-albatross-uav-log-shear.ron")
parser.add_argument("--seconds", type=float, default=300.0)
parser.add_argument("--bottom", type=float, default=6.0, help="bottom of the cycle, m")
args = parser.parse_args()

env = gym.make("soar/DynamicSoaring-v0", scenario=args.scenario, time_limit_s=args.seconds)
expert = CycleExpert(env, bottom_altitude_m=args.bottom)
observation, info = env.reset(seed=0)
expert.reset()
start_j, total, phase, cycle = info["energy_air_j"], 0.0, expert.phase, 0
while True:
    observation, reward, terminated, truncated, info = env.step(expert(observation))
    total += reward
    if expert.phase == "climb" and phase != "climb":
        cycle += 1
        print(f"cycle {cycle:3d} at t = {info['time_s']:6.1f} s: height {observation[4]:5.1f} m, "
              f"airspeed {observation[0]:5.1f} m/s, energy {info['energy_air_j']:7.0f} J")
    phase = expert.phase
    if terminated or truncated:
        break
print(f"{'terminated: ' + info['termination'] if terminated else 'time limit'} after "
      f"{info['time_s']:.1f} s; energy {start_j:.0f} J -> {info['energy_air_j']:.0f} J "
      f"(return {total:+.2f} m of energy height)")
