"""Gymnasium environments for learning to soar, stepped in Rust.

``soar/DynamicSoaring-v0`` flies soar's point-mass model (wind axes: airspeed, air-relative
flight-path angle and heading, position) in the atmosphere, wind and gravity of any scenario file;
only the scenario's airframe (its drag polar), air and start are used, not its model or controller::

    import gymnasium as gym
    import soar.envs  # registers the ids; or gym.make("soar.envs:soar/DynamicSoaring-v0", ...)
    env = gym.make("soar/DynamicSoaring-v0", scenario="scenarios/sachs-albatross-log-shear.ron")
    obs, info = env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

    envs = gym.make_vec("soar/DynamicSoaring-v0", num_envs=64, vectorization_mode="vector_entry_point")

``soar/DynamicSoaring6DoF-v0`` (:class:`DynamicSoaring6DoFEnv`) flies the 6-DoF rigid body
through the autopilot instead; what follows describes the point mass.

**Action** (float32, in [-1, 1]², held for one control step, 0.1 s by default, integrated in
fixed RK4 sub-steps, 0.05 s by default): ``a[0]`` maps linearly onto the polar's lift
coefficient range ``[CL_min, CL_max]``; ``a[1]`` is the bank rate as a fraction of 90°/s (the bank is limited to
±80°). The aircraft glides (no thrust).

**Observation** (float32): airspeed (m/s), air-relative flight-path angle γ (rad), cos and sin
of the heading relative to upwind (heading − the direction the wind comes from; relative to north
in calm air), height (m), bank (rad), load factor (lift/weight); with ``observe_wind=True`` also
the local wind (north, east, down, m/s) and the gradient of the horizontal wind speed with height
(1/s), what an onboard estimator would report.

**Reward** (``reward=``): ``"energy"`` (default), the gain of air-relative specific energy
``ΔE_air/(m·g₀)`` over the step, m (``E_air = m·g·h + ½·m·V²``: the soaring objective); or
``"progress"``, the ground distance made good along ``progress_bearing_deg`` over the step, m,
plus ``energy_weight`` × the energy term. ``termination_reward`` is added on the terminating step.

**Termination**: the height at the scenario's ``stop.ground_height_m``, a wingtip there
(``stop.wingtip_contact``), airspeed below ``stop.stall_speed_factor`` × the 1-g stall speed for
longer than ``stop.stall_duration_s``, load factor above ``stop.max_load_factor``, airspeed above
``stop.max_airspeed_mps`` or a non-finite state; ``info["termination"]`` names it.
**Truncation** at ``time_limit_s`` (default: the scenario's ``duration_s``). Once an episode
has terminated or been truncated, ``step`` raises :class:`EpisodeEndedError` (a ``RuntimeError``)
until ``reset``: the aircraft is not flown on underground or past its limit.

**Actions** must be finite: a NaN or infinite entry raises ``ValueError`` (nothing is flown);
finite values outside [-1, 1] are clipped to it.

**Randomness**: ``reset(seed=...)`` restarts the Rust random stream that draws the randomised
start (``randomize_height_m``, ``randomize_airspeed_mps``, ``randomize_heading_deg``: uniform
half-widths) and reseeds a scenario's ``Dryden`` turbulence; the same seed and actions give the
same observations bit for bit. The half-widths are checked when the environment is built,
against the scenario's start: the lowest start must be above the floor
(``stop.ground_height_m``), the slowest above 0 m/s and the fastest at most
``stop.max_airspeed_mps``, and every extreme start must be flyable (trim, for the 6-DoF model);
otherwise the constructor raises ``soar.ScenarioError`` naming the argument, so that no seed's
``reset`` fails.

Every observation entry is clipped to the bounds of ``observation_space`` (airspeed 0 to the
scenario's ``stop.max_airspeed_mps``, angles ±π, height −1 km to 20 km, load factor ±100, wind
±200 m/s, gradient ±100 1/s).

:class:`CycleExpert` is soar's own dynamic-soaring cycle controller (soar-guidance's
``DsCycleController`` through the point-mass autopilot) as a policy of this environment.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Dict, Optional, Tuple

import numpy as np

import soar
from soar import _soar

try:
    import gymnasium as gym
    from gymnasium import spaces
    from gymnasium.vector import VectorEnv
    from gymnasium.vector.utils import batch_space
except ImportError as error:  # pragma: no cover - the message is the point
    raise ImportError("soar.envs needs gymnasium>=1.0: pip install gymnasium") from error

__all__ = [
    "CycleExpert",
    "EpisodeEndedError",
    "DynamicSoaring6DoFEnv",
    "DynamicSoaringEnv",
    "DynamicSoaringVectorEnv",
    "default_scenario",
    "register_envs",
]

POINT_MASS_ID = "soar/DynamicSoaring-v0"
"""The point-mass environment's id."""

SIX_DOF_ID = "soar/DynamicSoaring6DoF-v0"
"""The 6-DoF environment's id."""

_DEFAULT_POINT_MASS = "sachs-albatross-log-shear.ron"
_DEFAULT_SIX_DOF = "thesis-albatross-uav-log-shear.ron"


def default_scenario(name: str = _DEFAULT_POINT_MASS) -> str:
    """A scenario shipped in the repository's ``scenarios/`` folder: found from the current
    folder upwards, then beside this package's source (an editable or in-tree install).
    ``SOAR_SCENARIOS`` names the folder explicitly."""
    candidates = []
    if "SOAR_SCENARIOS" in os.environ:
        candidates.append(Path(os.environ["SOAR_SCENARIOS"]))
    for base in (Path.cwd(), Path(__file__).resolve().parent):
        candidates.extend(folder / "scenarios" for folder in (base, *base.parents))
    for folder in candidates:
        if (folder / name).is_file():
            return str(folder / name)
    raise FileNotFoundError(
        f"scenario {name!r} not found in ./scenarios or a parent's; pass scenario=PATH "
        "or set SOAR_SCENARIOS to the repository's scenarios/ folder"
    )


def _core(
    kind: Any,
    scenario: Any,
    set: Any,
    control_step_s: float,
    substep_s: Optional[float],
    time_limit_s: Optional[float],
    reward: str,
    progress_bearing_deg: float,
    energy_weight: float,
    termination_reward: float,
    observe_wind: bool,
    randomize: Tuple[float, float, float],
) -> "_soar.PointMassEnvCore":
    if not isinstance(scenario, soar.Scenario):
        default = _DEFAULT_SIX_DOF if kind is _soar.SixDofEnvCore else _DEFAULT_POINT_MASS
        scenario = soar.load(scenario if scenario is not None else default_scenario(default), set)
    elif set:
        scenario = soar.load(scenario.path, list(scenario.overrides) + soar._overrides(set))
    return kind(
        scenario,
        control_step_s=control_step_s,
        substep_s=substep_s,
        time_limit_s=time_limit_s,
        reward=reward,
        progress_bearing_deg=progress_bearing_deg,
        energy_weight=energy_weight,
        termination_reward=termination_reward,
        observe_wind=observe_wind,
        randomize=randomize,
    )


class EpisodeEndedError(RuntimeError):
    """``step`` was called after the episode terminated or was truncated: call ``reset``."""


def _finite_action(action: Any, shape: Tuple[int, ...]) -> np.ndarray:
    """The action as contiguous float64 of ``shape``, refusing NaN and infinities (ValueError
    naming the entries); finite values are clipped to [-1, 1] by the core."""
    array = np.ascontiguousarray(action, dtype=np.float64)
    try:
        array = array.reshape(shape)
    except ValueError as error:
        raise ValueError(
            f"expected an action of shape {shape}, found one of shape {array.shape}"
        ) from error
    bad = ~np.isfinite(array)
    if bad.any():
        where = [tuple(int(i) for i in index) for index in np.argwhere(bad)]
        raise ValueError(
            f"expected finite action values in [-1, 1] (out-of-range finite values are "
            f"clipped), found {array[bad].tolist()} at {where if len(shape) > 1 else [w[0] for w in where]}"
        )
    return array


def _spaces(core: "_soar.PointMassEnvCore") -> Tuple[spaces.Box, spaces.Box]:
    _, action_len, *_ = core.describe()
    low, high = core.observation_bounds()
    observation = spaces.Box(
        np.array(low, dtype=np.float32), np.array(high, dtype=np.float32), dtype=np.float32
    )
    action = spaces.Box(-1.0, 1.0, shape=(action_len,), dtype=np.float32)
    return observation, action


class DynamicSoaringEnv(gym.Env):
    """One point-mass aircraft in a scenario's wind (see the module docs).

    Args:
        scenario: A scenario file or :class:`soar.Scenario` (default: Sachs' albatross in a
            logarithmic shear, scenarios/sachs-albatross-log-shear.ron).
        set: Overrides of the scenario, as for :func:`soar.load`.
        control_step_s: Duration an action is held, s.
        substep_s: RK4 sub-step, s (default 0.05: two per 0.1-s control step; at most 10^5
            sub-steps per control step).
        time_limit_s: Truncation time, s (default: the scenario's ``duration_s``).
        reward: ``"energy"`` or ``"progress"``.
        progress_bearing_deg: Direction of progress for ``"progress"``, degrees from north.
        energy_weight: Weight of the energy gain in ``"progress"``.
        termination_reward: Added to the reward of a terminating step.
        observe_wind: Append the local wind and its gradient to the observation.
        randomize_height_m, randomize_airspeed_mps, randomize_heading_deg: Half-widths of a
            uniform randomisation of the start on each reset.
    """

    metadata: Dict[str, Any] = {"render_modes": []}
    _core_class = _soar.PointMassEnvCore

    def __init__(
        self,
        scenario: Any = None,
        set: Any = None,
        control_step_s: float = 0.1,
        substep_s: Optional[float] = None,
        time_limit_s: Optional[float] = None,
        reward: str = "energy",
        progress_bearing_deg: float = 0.0,
        energy_weight: float = 0.0,
        termination_reward: float = 0.0,
        observe_wind: bool = False,
        randomize_height_m: float = 0.0,
        randomize_airspeed_mps: float = 0.0,
        randomize_heading_deg: float = 0.0,
        render_mode: Optional[str] = None,
    ):
        self.core = _core(
            self._core_class,
            scenario,
            set,
            control_step_s,
            substep_s,
            time_limit_s,
            reward,
            progress_bearing_deg,
            energy_weight,
            termination_reward,
            observe_wind,
            (randomize_height_m, randomize_airspeed_mps, randomize_heading_deg),
        )
        self.observation_space, self.action_space = _spaces(self.core)
        self.render_mode = render_mode
        self._seeded = False
        self._ended: Optional[str] = None

    def _info(self, termination: Optional[str]) -> Dict[str, Any]:
        return {
            "time_s": self.core.time_s,
            "energy_air_j": self.core.energy_air_j,
            "termination": termination or "",
        }

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            # Gymnasium's own generator (seeded from the OS) picks the first stream.
            seed = int(self.np_random.integers(0, 2**63))
        self._seeded = True
        observation = self.core.reset(None if seed is None else int(seed) % 2**64)
        self._ended = None
        return observation, self._info(None)

    def step(self, action: Any) -> Tuple[np.ndarray, float, bool, bool, Dict[str, Any]]:
        """One control step (see the module docs).

        Raises:
            ValueError: An action entry is NaN or infinite, or the action has the wrong size.
            EpisodeEndedError: The episode has ended (terminated or truncated); call ``reset``.
        """
        if self._ended is not None:
            raise EpisodeEndedError(
                f"the episode ended ({self._ended}) at t = {self.core.time_s:g} s: "
                "call reset() before step()"
            )
        action = _finite_action(action, (self.action_space.shape[0],))
        observation, reward, terminated, truncated, termination = self.core.step(action)
        if terminated:
            self._ended = f"terminated: {termination}"
        elif truncated:
            self._ended = "truncated at the time limit"
        return observation, reward, terminated, truncated, self._info(termination)


class DynamicSoaring6DoFEnv(DynamicSoaringEnv):
    """One rigid-body aircraft (soar's 6-DoF model with the scenario airframe's aerodynamic
    tables; default: the thesis' Albatross UAV, scenarios/thesis-albatross-uav-log-shear.ron),
    flown through soar-guidance's autopilot inner loops (the thesis' cascade).

    The action, in [-1, 1]², is the commanded air-relative flight-path angle (``a[0]`` × 30°) and
    bank (``a[1]`` × 80°, limited by the autopilot to 73.5°), held for a control step; the
    autopilot turns them into elevator, aileron and rudder every RK4 sub-step (0.01 s by
    default); the throttle is closed. Each episode starts trimmed in a glide at the scenario's
    start (randomised as for the point mass). Observation, reward, termination (the stall also
    counts α above the airframe's stall angle) and truncation are the point mass's, with the roll
    angle as the bank. Takes the arguments of :class:`DynamicSoaringEnv`.
    """

    _core_class = _soar.SixDofEnvCore


class DynamicSoaringVectorEnv(VectorEnv):
    """``num_envs`` point-mass aircraft stepped together in Rust (parallel with rayon, the GIL
    released), with Gymnasium's next-step autoreset: the step after a sub-environment's episode
    ended resets it, ignores its action and returns its reset observation with reward 0 and both
    flags False. Sub-environment ``i`` is seeded with ``seed + i``. ``num_envs`` is 1 to 16384
    (``ValueError`` otherwise). Takes the arguments of :class:`DynamicSoaringEnv`."""

    metadata: Dict[str, Any] = {"render_modes": [], "autoreset_mode": None}

    def __init__(self, num_envs: int = 1, **kwargs: Any):
        kwargs.pop("render_mode", None)
        single = DynamicSoaringEnv(**kwargs)
        self.core = _soar.VecPointMassEnvCore(single.core, num_envs)
        self.num_envs = num_envs
        self.single_observation_space = single.observation_space
        self.single_action_space = single.action_space
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self.render_mode = None
        self._seeded = False
        try:
            from gymnasium.vector import AutoresetMode

            self.metadata = {**self.metadata, "autoreset_mode": AutoresetMode.NEXT_STEP}
        except ImportError:  # gymnasium 1.0 has next-step autoreset without naming it
            self.metadata = {**self.metadata, "autoreset_mode": "NextStep"}

    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[np.ndarray, Dict[str, Any]]:
        super().reset(seed=seed)
        if seed is None and not self._seeded:
            seed = int(self.np_random.integers(0, 2**63))
        self._seeded = True
        return self.core.reset(None if seed is None else int(seed) % 2**64), {}

    def step(
        self, actions: Any
    ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, Dict[str, Any]]:
        actions = _finite_action(actions, (self.num_envs, self.single_action_space.shape[0]))
        observations, rewards, terminated, truncated = self.core.step(actions)
        return observations, rewards, terminated, truncated, {}


class CycleExpert:
    """soar's four-phase dynamic-soaring cycle (climb into the wind, upper turn, dive downwind,
    lower turn; soar-guidance's ``DsCycleController`` through the point-mass autopilot) as a
    policy of a :class:`DynamicSoaringEnv`. Its cycle is the scenario's own ``DynamicSoaring``
    controller's when it has one (the thesis' scenarios), else the thesis' defaults; the powered
    phase is skipped, since the environment glides. ``top_altitude_m`` and
    ``bottom_altitude_m`` replace the cycle's heights.

    Usage: ``expert = CycleExpert(env)``; after each ``env.reset``, ``expert.reset()``; then
    ``env.step(expert(obs))`` (the observation is ignored: the expert reads the full state).
    """

    def __init__(
        self,
        env: Any,
        top_altitude_m: Optional[float] = None,
        bottom_altitude_m: Optional[float] = None,
    ):
        self._env = env.unwrapped
        self._expert = _soar.CycleExpert(self._env.core, top_altitude_m, bottom_altitude_m)

    def __call__(self, observation: Any = None) -> np.ndarray:
        return self._expert.action(self._env.core).astype(np.float32)

    @property
    def phase(self) -> str:
        """The cycle's phase now."""
        return self._expert.phase()

    def reset(self) -> None:
        """Back to the start of the cycle."""
        self._expert.reset()


def register_envs() -> None:
    """Register the environments with Gymnasium (done when this module is imported)."""
    if POINT_MASS_ID not in gym.registry:
        gym.register(
            id=POINT_MASS_ID,
            entry_point="soar.envs:DynamicSoaringEnv",
            vector_entry_point="soar.envs:DynamicSoaringVectorEnv",
        )
    if SIX_DOF_ID not in gym.registry:
        gym.register(id=SIX_DOF_ID, entry_point="soar.envs:DynamicSoaring6DoFEnv")


register_envs()
