"""Type stubs of ``soar._soar``, the compiled module (crates/soar-python). Use the public API
in :mod:`soar` and :mod:`soar.envs`; these are its building blocks."""

from os import PathLike
from pathlib import Path
from typing import Dict, List, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

class SoarError(Exception):
    """Base class of soar's errors."""

class ScenarioError(SoarError):
    """Invalid input: the message names the file, the line or field, and what was expected."""

class OutputError(SoarError):
    """An output file or folder could not be written."""

class InternalError(ScenarioError):
    """A Rust panic inside soar, caught: a bug, not bad input (never a PanicException)."""

def _panic_for_test(message: str, detached: bool = False) -> None: ...

Column = Union[npt.NDArray[np.float64], List[str]]

class Scenario:
    """A loaded scenario (see :func:`soar.load`)."""

    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def path(self) -> Path: ...
    @property
    def airframe_path(self) -> Path: ...
    @property
    def overrides(self) -> List[str]: ...
    @property
    def model(self) -> str: ...
    @property
    def duration_s(self) -> float: ...

def load(path: Union[str, PathLike[str]], set: List[str] = ...) -> Scenario: ...
def check(path: Union[str, PathLike[str]]) -> Tuple[str, str]: ...
def run(scenario: Scenario, duration_s: Optional[float] = None) -> Tuple[str, Dict[str, Column]]: ...
def sweep(
    path: Union[str, PathLike[str]],
    params: List[str],
    out: Union[str, PathLike[str]],
    jobs: Optional[int] = None,
    duration_s: Optional[float] = None,
) -> Tuple[Path, Dict[str, Column]]: ...

class PointMassEnvCore:
    def __init__(
        self,
        scenario: Scenario,
        control_step_s: float = 0.1,
        substep_s: Optional[float] = None,
        time_limit_s: Optional[float] = None,
        reward: str = "energy",
        progress_bearing_deg: float = 0.0,
        energy_weight: float = 0.0,
        termination_reward: float = 0.0,
        observe_wind: bool = False,
        randomize: Tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> None: ...
    def describe(self) -> Tuple[int, int, float, float, float, float]: ...
    def observation_bounds(self) -> Tuple[List[float], List[float]]: ...
    def reset(self, seed: Optional[int] = None) -> npt.NDArray[np.float32]: ...
    def step(
        self, action: npt.NDArray[np.float64]
    ) -> Tuple[npt.NDArray[np.float32], float, bool, bool, Optional[str]]: ...
    @property
    def time_s(self) -> float: ...
    @property
    def position_ned_m(self) -> Tuple[float, float, float]: ...
    @property
    def energy_air_j(self) -> float: ...
    @property
    def airspeed_mps(self) -> float: ...
    @property
    def bank_rad(self) -> float: ...

class SixDofEnvCore:
    def __init__(
        self,
        scenario: Scenario,
        control_step_s: float = 0.1,
        substep_s: Optional[float] = None,
        time_limit_s: Optional[float] = None,
        reward: str = "energy",
        progress_bearing_deg: float = 0.0,
        energy_weight: float = 0.0,
        termination_reward: float = 0.0,
        observe_wind: bool = False,
        randomize: Tuple[float, float, float] = (0.0, 0.0, 0.0),
    ) -> None: ...
    def describe(self) -> Tuple[int, int, float, float, float, float]: ...
    def observation_bounds(self) -> Tuple[List[float], List[float]]: ...
    def reset(self, seed: Optional[int] = None) -> npt.NDArray[np.float32]: ...
    def step(
        self, action: npt.NDArray[np.float64]
    ) -> Tuple[npt.NDArray[np.float32], float, bool, bool, Optional[str]]: ...
    @property
    def time_s(self) -> float: ...
    @property
    def energy_air_j(self) -> float: ...

class VecPointMassEnvCore:
    def __init__(self, env: PointMassEnvCore, count: int) -> None: ...
    def reset(self, seed: Optional[int] = None) -> npt.NDArray[np.float32]: ...
    def step(
        self, actions: npt.NDArray[np.float64]
    ) -> Tuple[
        npt.NDArray[np.float32], npt.NDArray[np.float64], npt.NDArray[np.bool_], npt.NDArray[np.bool_]
    ]: ...
    def __len__(self) -> int: ...

class CycleExpert:
    def __init__(
        self,
        env: PointMassEnvCore,
        top_altitude_m: Optional[float] = None,
        bottom_altitude_m: Optional[float] = None,
    ) -> None: ...
    def action(self, env: PointMassEnvCore) -> npt.NDArray[np.float64]: ...
    def phase(self) -> str: ...
    def reset(self) -> None: ...
