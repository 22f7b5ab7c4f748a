"""Hostile input (issue 32): non-finite overrides reach the scenario's validation, the
environments refuse non-finite actions, steps after the end and randomisations too wide for the
start, and a Rust panic is a soar.ScenarioError, never a PanicException."""

import math

import numpy as np
import pytest

import soar
import soar.envs
from conftest import SACHS, THESIS
from soar.envs import (
    DynamicSoaring6DoFEnv,
    DynamicSoaringEnv,
    DynamicSoaringVectorEnv,
    EpisodeEndedError,
)

NON_FINITE = [float("nan"), float("inf"), float("-inf"), np.float64("nan"), np.float32("inf")]


@pytest.mark.parametrize("value", NON_FINITE, ids=repr)
def test_a_non_finite_override_is_refused_by_the_scenario_naming_the_field(value):
    with pytest.raises(soar.ScenarioError) as caught:
        soar.load(SACHS, set={"wind.reference.speed_mps": value})
    message = str(caught.value)
    # RON read the value (no "Expected float"): the wind's own validation refused it.
    assert "Expected float" not in message, message
    assert "speed_mps" in message and "finite" in message, message


def test_non_finite_floats_are_written_as_ron_reads_them():
    assert soar._ron_value(float("nan")) == "NaN"
    assert soar._ron_value(float("inf")) == "inf"
    assert soar._ron_value(-math.inf) == "-inf"
    assert soar._ron_value(np.float32("-inf")) == "-inf"
    assert soar._ron_value(2.5) == "2.5"
    assert soar._ron_value(np.bool_(True)) == "true"
    for field in ["duration_s", "initial.airspeed_mps", "initial.altitude_m"]:
        with pytest.raises(soar.ScenarioError, match=field.replace(".", r"\.")):
            soar.load(SACHS, set={field: float("nan")})


def test_a_non_finite_sweep_range_is_a_scenario_error(tmp_path):
    with pytest.raises(soar.ScenarioError):
        soar.sweep(SACHS, {"initial.airspeed_mps": (float("nan"), 16.0, 1.0)}, out=tmp_path / "s")


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")], ids=repr)
def test_a_non_finite_action_is_refused_and_nothing_is_flown(bad):
    env = DynamicSoaringEnv(scenario=SACHS)
    env.reset(seed=0)
    env.step(np.array([0.1, 0.0], dtype=np.float32))
    time_s = env.core.time_s
    with pytest.raises(ValueError, match="finite"):
        env.step(np.array([0.1, bad]))
    assert env.core.time_s == time_s
    # A finite out-of-range action is clipped and flown, as documented.
    env.step(np.array([5.0, -5.0]))
    assert env.core.time_s > time_s


def test_a_non_finite_action_is_refused_by_the_vector_and_6dof_envs():
    vector = DynamicSoaringVectorEnv(num_envs=3, scenario=SACHS)
    vector.reset(seed=0)
    actions = np.zeros((3, 2))
    actions[1, 0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        vector.step(actions)
    six = DynamicSoaring6DoFEnv(scenario=THESIS)
    six.reset(seed=0)
    with pytest.raises(ValueError, match="finite"):
        six.step([np.inf, 0.0])
    with pytest.raises(ValueError, match="shape"):
        six.step([0.0, 0.0, 0.0])


def test_step_after_termination_is_refused_until_reset():
    env = DynamicSoaringEnv(scenario=SACHS, set={"initial.flight_path_deg": -30.0})
    env.reset(seed=0)
    dive = np.array([-1.0, 0.0], dtype=np.float32)
    for _ in range(200):
        _, _, terminated, truncated, info = env.step(dive)
        if terminated:
            break
    assert terminated and info["termination"] == "ground_contact"
    for _ in range(2):
        with pytest.raises(EpisodeEndedError, match="reset"):
            env.step(dive)
    observation, _ = env.reset(seed=1)
    assert observation[4] > 1.5  # the height: back at the start
    env.step(dive)


def test_step_after_truncation_is_refused_until_reset():
    env = DynamicSoaringEnv(scenario=SACHS, time_limit_s=0.3)
    env.reset(seed=0)
    flags = [env.step(np.zeros(2))[3] for _ in range(3)]
    assert flags == [False, False, True]
    with pytest.raises(EpisodeEndedError, match="truncated"):
        env.step(np.zeros(2))
    assert issubclass(EpisodeEndedError, RuntimeError)
    env.reset()
    env.step(np.zeros(2))


def test_a_start_randomised_below_the_ground_is_refused_at_construction():
    # Sachs' start: 20 m over a 1.5-m floor.
    with pytest.raises(soar.ScenarioError, match="randomize_height_m") as caught:
        DynamicSoaringEnv(scenario=SACHS, randomize_height_m=19.0)
    assert "stop.ground_height_m" in str(caught.value)
    env = DynamicSoaringEnv(scenario=SACHS, randomize_height_m=18.0)
    for seed in range(100):
        observation, _ = env.reset(seed=seed)
        assert observation[4] > 1.5


@pytest.mark.parametrize("width", [16.0, 30.0, 1e6])
def test_an_airspeed_randomisation_too_wide_is_refused_at_construction(width):
    with pytest.raises(soar.ScenarioError, match="randomize_airspeed_mps") as caught:
        DynamicSoaringEnv(scenario=SACHS, randomize_airspeed_mps=width)
    assert "field `initial`" not in str(caught.value)


def test_randomisation_errors_name_the_arguments():
    with pytest.raises(soar.ScenarioError, match="randomize_heading_deg"):
        DynamicSoaringEnv(scenario=SACHS, randomize_heading_deg=-5.0)
    with pytest.raises(soar.ScenarioError, match="randomize_height_m"):
        DynamicSoaringEnv(scenario=SACHS, randomize_height_m=float("nan"))


def test_a_6dof_randomisation_that_cannot_trim_is_refused_at_construction():
    # The thesis' UAV starts at 20 m/s: a start 19 m/s slower cannot trim in a glide.
    with pytest.raises(soar.ScenarioError, match="randomize_airspeed_mps"):
        DynamicSoaring6DoFEnv(scenario=THESIS, randomize_airspeed_mps=19.0)
    env = DynamicSoaring6DoFEnv(scenario=THESIS, randomize_airspeed_mps=2.0, randomize_height_m=3.0)
    for seed in range(10):
        env.reset(seed=seed)


def test_a_rust_panic_is_a_scenario_error_not_a_panic_exception():
    assert issubclass(soar.InternalError, soar.ScenarioError)
    for detached in [False, True]:
        with pytest.raises(soar.ScenarioError) as caught:
            soar._soar._panic_for_test("boom", detached=detached)
        assert isinstance(caught.value, soar.InternalError)
        assert "boom" in str(caught.value) and "bug" in str(caught.value)
    # Still usable after the panic.
    assert soar.check(SACHS)[0] == "scenario"


def test_a_sub_step_that_would_never_return_is_refused():
    for kwargs in [{"substep_s": 1e-12}, {"control_step_s": 1e9}]:
        with pytest.raises(soar.ScenarioError, match="substep_s"):
            DynamicSoaringEnv(scenario=SACHS, **kwargs)
    with pytest.raises(soar.ScenarioError, match="substep_s"):
        DynamicSoaring6DoFEnv(scenario=THESIS, substep_s=1e-12)


def test_a_vector_env_too_large_to_allocate_is_refused():
    for count in [0, 10**9]:
        with pytest.raises(ValueError, match="num_envs"):
            DynamicSoaringVectorEnv(num_envs=count, scenario=SACHS)
