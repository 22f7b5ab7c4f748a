"""soar: dynamic soaring simulation with a Rust core.

Scenario files (RON, see docs/scenario-format.md) are loaded, checked, run and swept by the same
Rust functions as the ``soar`` command line::

    import soar
    result = soar.run("scenarios/sachs-albatross-log-shear.ron", set={"duration_s": 5.0})
    result.summary["end_reason"]          # summary.json, as a dict
    result.trajectory["airspeed_mps"]     # trajectory.csv's columns, as numpy arrays

Errors are Python exceptions carrying the command line's message (file, line, field and what
was expected): :class:`ScenarioError` for invalid input, :class:`OutputError` for a file that
could not be written, both :class:`SoarError`. A failure inside soar itself (a Rust panic, a
bug) is caught and raised as :class:`InternalError`, a subclass of :class:`ScenarioError`:
no call ends in pyo3's ``PanicException``.

The Gymnasium environments (``soar/DynamicSoaring-v0``) are in :mod:`soar.envs`.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from typing import Any, Dict, Iterable, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from soar import _soar
from soar._soar import InternalError, OutputError, Scenario, ScenarioError, SoarError

__all__ = [
    "InternalError",
    "OutputError",
    "RunResult",
    "Scenario",
    "ScenarioError",
    "SoarError",
    "SweepResult",
    "check",
    "load",
    "run",
    "sweep",
]

__version__ = "0.1.0"

PathLike = Union[str, "os.PathLike[str]"]
Overrides = Union[Mapping[str, Any], Iterable[str], None]


def _ron_float(value: float) -> str:
    """A float as RON writes it: ``NaN``, ``inf`` and ``-inf`` for the non-finite values (Python's
    ``repr`` gives ``nan``, which RON does not read), else Python's shortest round-trip repr."""
    if math.isnan(value):
        return "NaN"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return repr(value)


def _ron_value(value: Any) -> str:
    """A Python value as the RON text of a ``--set`` override (a non-finite float is written as
    RON's ``NaN``/``inf``, so the scenario's validation names the field it reaches)."""
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, (int, float, np.integer, np.floating)):
        if isinstance(value, (float, np.floating)):
            return _ron_float(float(value))
        return str(int(value))
    if value is None:
        return "None"
    # A string is RON text written by the caller (`"Some(2.0)"`, `"Isa1976(...)"`).
    return str(value)


def _overrides(set: Overrides) -> List[str]:
    """``{"wind.reference.speed_mps": 12}`` or ``["wind.reference.speed_mps=12"]`` as the
    command line's ``--set PATH=VALUE`` arguments."""
    if set is None:
        return []
    if isinstance(set, Mapping):
        return [f"{path}={_ron_value(value)}" for path, value in set.items()]
    if isinstance(set, str):
        return [set]
    return [str(item) for item in set]


def load(path: PathLike, set: Overrides = None) -> Scenario:
    """Read a scenario file, apply ``set`` overrides to its text (as ``soar run --set``), parse
    and validate it and load its airframe.

    Args:
        path: The scenario file (RON).
        set: Overrides, ``{"dotted.path": value}`` or ``["dotted.path=RON"]``. A Python number
            or bool is written as RON; a string is taken as RON text.

    Raises:
        ScenarioError: The file cannot be read, an override does not apply, or the scenario is
            invalid; the message names the file, line and field.
    """
    return _soar.load(os.fspath(path), _overrides(set))


def check(path: PathLike) -> Tuple[str, str]:
    """Validate a scenario (with its airframe) or an airframe file without running it, as
    ``soar check``.

    Returns:
        ``("scenario", name)`` or ``("airframe", name)``.

    Raises:
        ScenarioError: The file is invalid; the message is the command line's.
    """
    return _soar.check(os.fspath(path))


class RunResult:
    """The outcome of :func:`run`.

    Attributes:
        summary: summary.json as a dict (the same keys and numbers as ``soar run`` writes).
        trajectory: trajectory.csv's columns, name → numpy array (text columns such as
            ``phase`` as lists of str). Numbers are those of the CSV file.
        scenario: The :class:`Scenario` that was flown.
    """

    def __init__(self, summary: Dict[str, Any], trajectory: Dict[str, Any], scenario: Scenario):
        self.summary = summary
        self.trajectory = trajectory
        self.scenario = scenario

    def to_pandas(self) -> "Any":
        """The trajectory as a ``pandas.DataFrame`` (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.trajectory)

    def __repr__(self) -> str:
        return (
            f"RunResult(scenario={self.summary.get('scenario')!r}, "
            f"end_reason={self.summary.get('end_reason')!r}, "
            f"samples={len(next(iter(self.trajectory.values()), []))})"
        )


def run(
    scenario: Union[PathLike, Scenario],
    set: Overrides = None,
    duration_s: Optional[float] = None,
) -> RunResult:
    """Fly a scenario, as ``soar run`` does (without writing files); the GIL is released while
    Rust flies.

    Args:
        scenario: A scenario file, or a :class:`Scenario` from :func:`load`.
        set: Overrides (see :func:`load`); applied after those of a loaded scenario.
        duration_s: Override the scenario's duration, s.

    Raises:
        ScenarioError: Invalid input, as for :func:`load`, or a model that cannot be built.
    """
    if isinstance(scenario, Scenario):
        extra = _overrides(set)
        if extra:
            scenario = _soar.load(os.fspath(scenario.path), scenario.overrides + extra)
    else:
        scenario = load(scenario, set)
    summary_json, trajectory = _soar.run(scenario, duration_s)
    return RunResult(json.loads(summary_json), trajectory, scenario)


ParamSpec = Union[str, Tuple[float, float, float], Sequence[float]]


class SweepResult:
    """The outcome of :func:`sweep`.

    Attributes:
        results: results.csv's columns, name → numpy array (text columns as lists of str).
        path: The results.csv file.
    """

    def __init__(self, path: str, results: Dict[str, Any]):
        self.path = path
        self.results = results

    def to_pandas(self) -> "Any":
        """results.csv as a ``pandas.DataFrame`` (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.results)

    def __len__(self) -> int:
        return len(next(iter(self.results.values()), []))

    def __repr__(self) -> str:
        return f"SweepResult(cases={len(self)}, path={self.path!r})"


def _param(path: str, spec: ParamSpec) -> str:
    if isinstance(spec, str):
        return f"{path}={spec}"
    start, end, step = (float(x) for x in spec)
    return f"{path}={_ron_float(start)}..{_ron_float(end)}:{_ron_float(step)}"


def sweep(
    scenario: PathLike,
    params: Mapping[str, ParamSpec],
    out: Optional[PathLike] = None,
    jobs: Optional[int] = None,
    duration_s: Optional[float] = None,
) -> SweepResult:
    """Run a scenario over the cross product of parameter ranges, in parallel in Rust with the
    GIL released: ``soar sweep FILE --param PATH=START..END:STEP ... --out DIR``.

    Args:
        scenario: The scenario file.
        params: ``{"dotted.path": (start, end, step)}`` (or ``"START..END:STEP"``), in order.
        out: The output folder (case files, sweep.json, results.csv); a new temporary folder
            when omitted. A folder of an unfinished identical sweep is resumed.
        jobs: Worker threads (default: one per core).
        duration_s: Override the scenario's duration, s.

    Raises:
        ScenarioError: The scenario or a parameter is invalid (a case that fails records its
            error in its row instead).
        OutputError: The folder cannot be written.
    """
    folder = os.fspath(out) if out is not None else tempfile.mkdtemp(prefix="soar-sweep-")
    arguments = [_param(path, spec) for path, spec in params.items()]
    path, results = _soar.sweep(os.fspath(scenario), arguments, folder, jobs, duration_s)
    return SweepResult(os.fspath(path), results)
