"""The Gymnasium environments: the checker, determinism, the vector env, the expert."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import soar
import soar.envs
from conftest import SACHS, THESIS
from soar.envs import CycleExpert, DynamicSoaringEnv, DynamicSoaringVectorEnv


def rollout(env, seed, actions):
    observations = [env.reset(seed=seed)[0]]
    for action in actions:
        observation, reward, terminated, truncated, _ = env.step(action)
        observations.append(observation)
        if terminated or truncated:
            break
    return np.array(observations)


def actions(count, seed=123):
    return np.random.default_rng(seed).uniform(-0.4, 0.4, size=(count, 2)).astype(np.float32)


@pytest.mark.parametrize("kwargs", [{}, {"observe_wind": True, "reward": "progress", "energy_weight": 0.5}])
def test_check_env_passes_without_warnings(kwargs):
    env = gym.make("soar/DynamicSoaring-v0", scenario=str(SACHS), **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)


def test_make_defaults_to_sachs_and_registers_the_vector_env():
    env = gym.make("soar/DynamicSoaring-v0")
    observation, info = env.reset(seed=0)
    assert observation.shape == (7,) and observation.dtype == np.float32
    assert observation[0] == 16.0 and observation[4] == 20.0  # Sachs' start: 16 m/s at 20 m
    envs = gym.make_vec("soar/DynamicSoaring-v0", num_envs=4, vectorization_mode="vector_entry_point")
    observations, _ = envs.reset(seed=0)
    assert observations.shape == (4, 7)


def test_same_seed_and_actions_give_the_same_observations_bit_for_bit():
    kwargs = dict(scenario=SACHS, randomize_height_m=3.0, randomize_airspeed_mps=1.0, randomize_heading_deg=20.0)
    a, b = DynamicSoaringEnv(**kwargs), DynamicSoaringEnv(**kwargs)
    plan = actions(60)
    first, second = rollout(a, 42, plan), rollout(b, 42, plan)
    assert first.tobytes() == second.tobytes()
    assert rollout(a, 43, plan)[0].tobytes() != first[0].tobytes()


def test_dryden_turbulence_is_reseeded_by_reset():
    wind = (
        "Dryden(mean: LogarithmicShear(reference: (speed_mps: 10.0, height_m: 10.0), "
        "roughness: Explicit(z0_m: 0.03), from_deg: 270.0), seed: 1, "
        "intensity: W20(w20_mps: 8.0), airspeed_mps: 16.0, reference_height_m: 10.0, "
        "axes_from_deg: 270.0, duration_s: 20.0, dt_s: 0.05)"
    )
    env = DynamicSoaringEnv(scenario=SACHS, set={"wind": wind}, observe_wind=True)
    plan = np.zeros((20, 2), dtype=np.float32)
    a, b, c = rollout(env, 5, plan), rollout(env, 5, plan), rollout(env, 6, plan)
    assert a.tobytes() == b.tobytes()
    assert not np.array_equal(a[:, 7:10], c[:, 7:10])  # the wind differs between seeds


def test_vector_env_steps_each_aircraft_like_the_single_env():
    count, seed = 3, 11
    kwargs = dict(
        scenario=SACHS, set={"initial.altitude_m": 60.0}, randomize_height_m=2.0, randomize_airspeed_mps=1.0
    )
    vector = DynamicSoaringVectorEnv(num_envs=count, **kwargs)
    plan = actions(40)
    batch = [vector.reset(seed=seed)[0]]
    for action in plan:
        batch.append(vector.step(np.repeat(action[None, :], count, axis=0))[0])
    batch = np.array(batch)
    for i in range(count):
        single = rollout(DynamicSoaringEnv(**kwargs), seed + i, plan)
        assert single.shape[0] == batch.shape[0], "no episode ends within the plan"
        assert single.tobytes() == np.ascontiguousarray(batch[:, i]).tobytes()


def test_vector_env_autoresets_on_the_next_step():
    vector = DynamicSoaringVectorEnv(num_envs=2, scenario=SACHS, set={"initial.flight_path_deg": -30.0})
    start, _ = vector.reset(seed=0)
    dive = np.array([[-1.0, 0.0], [-1.0, 0.0]], dtype=np.float32)
    for _ in range(200):
        observations, rewards, terminated, truncated, _ = vector.step(dive)
        if terminated.any():
            break
    assert terminated.all(), "both aircraft dive into the 1.5-m floor together"
    assert (observations[:, 4] <= 1.6).all()
    observations, rewards, terminated, truncated, _ = vector.step(dive)
    assert not terminated.any() and not truncated.any()
    np.testing.assert_array_equal(rewards, [0.0, 0.0])
    np.testing.assert_array_equal(observations, start)


def test_truncation_at_the_time_limit():
    env = DynamicSoaringEnv(scenario=SACHS, time_limit_s=1.0)
    env.reset(seed=0)
    flags = [env.step(np.zeros(2, dtype=np.float32))[3] for _ in range(10)]
    assert flags == [False] * 9 + [True]


def test_the_energy_reward_is_the_energy_height_gain():
    env = DynamicSoaringEnv(scenario=SACHS)
    _, info = env.reset(seed=0)
    weight_n = 8.5 * 9.80665  # the wandering albatross, aircraft-data/wandering-albatross.ron
    energy_j, total_m = info["energy_air_j"], 0.0
    for action in actions(30):
        _, reward, _, _, info = env.step(action)
        total_m += reward
    assert total_m == pytest.approx((info["energy_air_j"] - energy_j) / weight_n, abs=1e-9)


def test_the_cycle_expert_sustains_soaring_where_a_glide_does_not():
    """soar's dynamic-soaring cycle, driven through the env's actions in the thesis' wind
    (9.1 m/s at 76 m, Category C shear), flies 300 s and, once settled from the start (20 m/s at
    15 m, more energy than its cycle keeps), holds its energy: the end within 5 % of the energy at
    150 s (measured: 4093 J at the start, 2863 J at 180 s, 2862 J at 300 s); the same aircraft
    gliding straight hits the ground."""
    env = gym.make("soar/DynamicSoaring-v0", scenario=THESIS, time_limit_s=300.0)
    # The cycle's own 10-ft bottom: its lower turn starts where the point-mass autopilot predicts
    # its pull-out ends there (the former fixed lead undershot a 6-m bottom by about 3 m; with
    # the prediction a 6-m bottom flies too high in the shear to pay for the cycle).
    expert = CycleExpert(env)
    observation, info = env.reset(seed=0)
    expert.reset()
    climbs, phase, settled_j = 0, expert.phase, None
    for _ in range(3000):
        observation, _, terminated, truncated, info = env.step(expert(observation))
        climbs += expert.phase == "climb" and phase != "climb"
        phase = expert.phase
        assert not terminated, info
        if settled_j is None and info["time_s"] >= 150.0:
            settled_j = info["energy_air_j"]
        if truncated:
            break
    assert truncated and info["time_s"] == pytest.approx(300.0)
    assert climbs >= 30  # cycles of about 8 s
    assert info["energy_air_j"] > 0.95 * settled_j

    glide = env.unwrapped
    glide.reset(seed=0)
    for _ in range(1200):
        _, _, terminated, _, info = glide.step(np.array([-0.3, 0.0], dtype=np.float32))
        if terminated:
            break
    assert terminated and info["termination"] == "ground_contact" and info["time_s"] < 60.0


def test_bad_settings_are_scenario_errors():
    with pytest.raises(soar.ScenarioError, match="reward"):
        DynamicSoaringEnv(scenario=SACHS, reward="altitude")
    with pytest.raises(soar.ScenarioError, match="control_step_s"):
        DynamicSoaringEnv(scenario=SACHS, control_step_s=0.0)


def test_six_dof_env_passes_check_env_and_repeats_with_a_seed():
    env = gym.make("soar/DynamicSoaring6DoF-v0", scenario=THESIS)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    plan = actions(40)
    first, second = rollout(env, 9, plan), rollout(env, 9, plan)
    assert first.shape[0] == 41 and first.tobytes() == second.tobytes()


def test_six_dof_env_flies_the_commanded_bank_and_glides_down():
    """The autopilot's bank hold: 3 s after a 30° bank command the roll is within 5° of it; a
    glide in the thesis' shear without soaring loses energy."""
    env = soar.envs.DynamicSoaring6DoFEnv(scenario=THESIS)
    observation, info = env.reset(seed=0)
    start_j = info["energy_air_j"]
    for _ in range(30):
        observation, _, terminated, _, info = env.step(np.array([0.0, 30.0 / 80.0], dtype=np.float32))
        assert not terminated
    assert abs(np.degrees(observation[5]) - 30.0) < 5.0
    assert info["energy_air_j"] < start_j
