"""soar.load / check / run / sweep against the command line's own outputs."""

import json
import subprocess

import numpy as np
import pytest

import soar
from conftest import SACHS, THESIS

# summary.json's timings describe the machine, not the flight.
WALL_CLOCK_KEYS = {"wall_time_s", "steps_per_second", "realtime_factor"}


def cli_run(soar_bin, scenario, out, *sets):
    args = [soar_bin, "run", str(scenario), "--quiet", "--out", str(out)]
    for item in sets:
        args += ["--set", item]
    subprocess.run(args, check=True, capture_output=True)
    summary = json.loads((out / "summary.json").read_text())
    lines = (out / "trajectory.csv").read_text().splitlines()
    return summary, lines


@pytest.mark.parametrize(
    "scenario, sets",
    [
        (SACHS, []),
        (SACHS, ["wind.reference.speed_mps=12.5", "duration_s=4.0"]),
        (THESIS, ["duration_s=20.0"]),
    ],
)
def test_run_gives_the_cli_summary_and_trajectory_to_the_last_digit(soar_bin, tmp_path, scenario, sets):
    cli_summary, cli_lines = cli_run(soar_bin, scenario, tmp_path, *sets)
    result = soar.run(scenario, set=sets)
    assert set(result.summary) == set(cli_summary)
    for key in set(cli_summary) - WALL_CLOCK_KEYS:
        assert result.summary[key] == cli_summary[key], key
    header = cli_lines[0].split(",")
    assert list(result.trajectory) == header
    rows = [line.split(",") for line in cli_lines[1:]]
    for j, name in enumerate(header):
        column = [row[j] for row in rows]
        ours = result.trajectory[name]
        if isinstance(ours, np.ndarray):
            assert ours.dtype == np.float64
            np.testing.assert_array_equal(ours, np.array(column, dtype=np.float64), err_msg=name)
        else:
            assert ours == column, name


def test_dict_overrides_match_string_overrides():
    a = soar.run(SACHS, set={"wind.reference.speed_mps": 11, "duration_s": 3.0})
    b = soar.run(SACHS, set=["wind.reference.speed_mps=11", "duration_s=3.0"])
    assert a.summary["energy_air_final_j"] == b.summary["energy_air_final_j"]


def test_a_loaded_scenario_runs_and_takes_further_overrides():
    scenario = soar.load(SACHS, set={"duration_s": 2.0})
    assert scenario.name == "sachs-albatross-log-shear"
    assert scenario.model == "point_mass"
    assert scenario.duration_s == 2.0
    assert soar.run(scenario).summary["sim_time_s"] == pytest.approx(2.0)
    assert soar.run(scenario, set={"duration_s": 1.0}).summary["sim_time_s"] == pytest.approx(1.0)
    assert soar.run(scenario, duration_s=0.5).summary["sim_time_s"] == pytest.approx(0.5)


def test_check_names_the_kind_and_name():
    assert soar.check(SACHS) == ("scenario", "sachs-albatross-log-shear")


def test_errors_are_python_exceptions_with_the_cli_message(soar_bin, tmp_path):
    bad = tmp_path / "bad.ron"
    bad.write_text(SACHS.read_text().replace("duration_s: 10.0", "duration_s: -1.0"))
    with pytest.raises(soar.ScenarioError) as error:
        soar.load(bad)
    message = str(error.value)
    assert str(bad) in message and "duration_s" in message
    cli = subprocess.run([soar_bin, "check", str(bad)], capture_output=True, text=True)
    assert cli.returncode == 3  # a configuration error (soar --help: exit codes)
    assert cli.stderr.strip() == f"soar: {message}"

    with pytest.raises(soar.ScenarioError, match=r"field `wind\.LogarithmicShear\.nope`"):
        soar.run(SACHS, set={"wind.nope": 1.0})
    with pytest.raises(soar.ScenarioError, match="cannot read the file"):
        soar.check(tmp_path / "missing.ron")
    with pytest.raises(soar.ScenarioError):
        soar.load(SACHS, set=["no-equals-sign"])
    assert issubclass(soar.ScenarioError, soar.SoarError)


def test_a_syntax_error_names_the_line():
    with pytest.raises(soar.ScenarioError, match=r"bad\.ron:\d+:\d+: "):
        import tempfile, os

        folder = tempfile.mkdtemp()
        path = os.path.join(folder, "bad.ron")
        with open(path, "w") as f:
            f.write(SACHS.read_text().replace("duration_s: 10.0,", "duration_s: 10.0,,"))
        soar.load(path)


def test_sweep_runs_every_case_in_order_like_single_runs(tmp_path):
    result = soar.sweep(
        SACHS, {"wind.reference.speed_mps": (8.0, 10.0, 1.0)}, out=tmp_path / "s", duration_s=2.0
    )
    assert len(result) == 3
    np.testing.assert_array_equal(result.results["case"], [0, 1, 2])
    np.testing.assert_array_equal(result.results["wind.reference.speed_mps"], [8.0, 9.0, 10.0])
    single = soar.run(SACHS, set={"wind.reference.speed_mps": 9.0}, duration_s=2.0)
    assert result.results["end_reason"][1] == single.summary["end_reason"]["kind"]
    assert (tmp_path / "s" / "results.csv").is_file()


def test_sweep_rejects_a_parameter_the_scenario_lacks(tmp_path):
    with pytest.raises(soar.ScenarioError, match="cannot be swept"):
        soar.sweep(SACHS, {"wind.nope": (1, 2, 1)}, out=tmp_path / "s")


def test_to_pandas_when_installed():
    pd = pytest.importorskip("pandas")
    frame = soar.run(SACHS, duration_s=1.0).to_pandas()
    assert isinstance(frame, pd.DataFrame) and "airspeed_mps" in frame.columns
