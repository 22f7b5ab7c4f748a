"""Steps per second of the point-mass environments from Python, numpy transfer included:
the single env (through gymnasium.make's wrappers) and the vector env (64 aircraft, one Rust
call per step). Build in release (`pip install ./python`) before measuring.

    python examples/python/bench_env.py [--seconds 5] [--envs 64] [--json target/python-bench/results.json]

With --json the figures are also written to a file, which the validation report's performance
section reads (`cargo xtask validate`).
"""

import argparse
import json
import os
import pathlib
import time

import gymnasium as gym
import numpy as np

import soar.envs

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--scenario", default=None, help="default: Sachs' albatross")
parser.add_argument("--seconds", type=float, default=5.0)
parser.add_argument("--envs", type=int, default=64)
parser.add_argument("--json", default=None, help="also write the figures to this JSON file")
args = parser.parse_args()
kwargs = {} if args.scenario is None else {"scenario": args.scenario}
# Long episodes, so that resets (a few per second) do not dominate; random actions in [-0.3, 0.3].
kwargs.update(set={"initial.altitude_m": 2000.0}, time_limit_s=1e6)
rng = np.random.default_rng(0)


def rate(step, reset):
    reset()
    count, start = 0, time.perf_counter()
    while time.perf_counter() - start < args.seconds:
        count += step()
    return count / (time.perf_counter() - start)


env = gym.make("soar/DynamicSoaring-v0", **kwargs)
single_actions = rng.uniform(-0.3, 0.3, size=(1000, 2)).astype(np.float32)


def single_step():
    for action in single_actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return len(single_actions)


single = rate(single_step, lambda: env.reset(seed=0))

vector = gym.make_vec("soar/DynamicSoaring-v0", num_envs=args.envs, vectorization_mode="vector_entry_point", **kwargs)
batch_actions = rng.uniform(-0.3, 0.3, size=(100, args.envs, 2)).astype(np.float32)


def vector_step():
    for actions in batch_actions:
        vector.step(actions)
    return len(batch_actions) * args.envs


batched = rate(vector_step, lambda: vector.reset(seed=0))
print(f"single env:            {single:10.0f} env-steps/s (target >= 20000)")
print(f"vector env, {args.envs:3d} aircraft: {batched:10.0f} env-steps/s (target >= 200000)")
if args.json:
    path = pathlib.Path(args.json)
    path.parent.mkdir(parents=True, exist_ok=True)
    load = os.getloadavg()[0]
    path.write_text(
        json.dumps(
            {
                "single_steps_per_s": single,
                "vector_steps_per_s": batched,
                "envs": args.envs,
                "seconds": args.seconds,
                "load_average": load,
            },
            indent=2,
        )
        + "\n"
    )
