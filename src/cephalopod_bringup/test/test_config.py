"""The run configuration and voltage schedules: values, interpolation and clear errors."""
from __future__ import annotations

from pathlib import Path

import pytest

from cephalopod_bringup.config import VoltageSchedule, load_run_config
from cephalopod_common.parameters import ParameterError

CONFIG_DIR = Path(__file__).resolve().parents[1] / "config"


def test_schedule_interpolates_and_holds(tmp_path: Path):
    csv = tmp_path / "schedule.csv"
    csv.write_text("time_s,voltage_V\n0,0\n2,6\n4,3\n")
    schedule = VoltageSchedule.from_csv(csv)
    assert schedule.at(-1.0) == 0.0
    assert schedule.at(1.0) == pytest.approx(3.0)
    assert schedule.at(3.0) == pytest.approx(4.5)
    assert schedule.at(10.0) == 3.0


@pytest.mark.parametrize("body, message", [
    ("t,v\n0,1\n", "header must be 'time_s,voltage_V'"),
    ("time_s,voltage_V\n0,1\n1,abc\n", ":3: expected two numbers"),
    ("time_s,voltage_V\n1,1\n0.5,2\n", ":3: time_s must be finite, >= 0 and increasing"),
    ("time_s,voltage_V\n", "no rows after the header"),
])
def test_schedule_errors_name_the_line(tmp_path: Path, body: str, message: str):
    csv = tmp_path / "bad.csv"
    csv.write_text(body)
    with pytest.raises(ParameterError, match=message):
        VoltageSchedule.from_csv(csv)


def test_shipped_demo_config_loads():
    config = load_run_config(CONFIG_DIR / "demo.yaml")
    assert config.duration > config.settle_time
    assert config.schedule().at(config.duration) > 0.0
    assert list(config.nodes) == ["simulator", "motor_driver"]


def test_the_command_line_sets_the_simulators_pacing_over_the_file():
    config = load_run_config(CONFIG_DIR / "demo.yaml", simulator={"mode": "scaled", "rate_factor": 3.0})
    assert (config.simulator.mode, config.simulator.rate_factor) == ("scaled", 3.0)
    assert config.simulator.config == load_run_config(CONFIG_DIR / "demo.yaml").simulator.config   # the rest kept
    assert load_run_config(CONFIG_DIR / "demo.yaml", simulator={"mode": None}).simulator.mode == "realtime"
    with pytest.raises(ParameterError, match=r"nodes.simulator.parameters.rate_factor: 0.0 is outside its valid "):
        load_run_config(CONFIG_DIR / "demo.yaml", simulator={"mode": "scaled", "rate_factor": 0.0})


@pytest.mark.parametrize("argv, message", [
    (["--rate-factor", "3"], "--rate-factor paces only the scaled mode; the simulator's mode is 'realtime'"),
    (["--mode", "scaled", "--rate-factor", "nan"], "nodes.simulator.parameters.rate_factor: nan is not a finite"),
])
def test_the_command_lines_bad_pacing_is_refused_before_any_node_starts(argv, message, capsys, tmp_path: Path):
    from cephalopod_bringup.bringup import main

    assert main(["--config", str(CONFIG_DIR / "demo.yaml"), "--output-dir", str(tmp_path), *argv]) == 2
    assert message in capsys.readouterr().err
    assert not any(tmp_path.iterdir())   # no run directory made


@pytest.mark.parametrize("text, message", [
    ("duration: -1\n", r"^duration: -1.0 is outside its valid range \[0.1, 86400\] s$"),
    ("nodes: {simulator: {parameters: {mode: warp}}}\n",
     r"nodes.simulator.parameters.mode: 'warp' is not valid; valid: one of realtime, scaled, fast"),
    ("nodes: {simulator: {parameters: {coupling_step: 1.0}}}\n",
     r"nodes.simulator.parameters.coupling_step: 1.0 is outside its valid range \[1e-05, 0.01\] s"),
    ("nodes: {simulator: {parameters: {substeps: 0}}}\n",
     r"nodes.simulator.parameters.substeps: 0 is outside its valid range \[1, 100\]"),
    ("nodes: {simulator: {parameters: {substeps: 30}}}\n",
     r"nodes.simulator.parameters.substeps: 30 sub-steps of 0.001 s make an exchange period of 0.03 s; the longest "
     r"is 0.01 s \(substeps in \[1, 10\] at this coupling_step\)"),
    ("nodes: {motor_driver: {}}\n", "nodes: the run needs a 'simulator' node"),
    ("voltage: {constant: 100}\n", r"voltage.constant: 100.0 is outside its valid range \[-48, 48\] V"),
    ("voltag: {constant: 1}\n", r"voltag: unknown parameter; did you mean 'voltage'\?"),
    ("namespace: cephalopod\n", "must start with '/'"),
])
def test_bad_values_are_named(tmp_path: Path, text: str, message: str):
    path = tmp_path / "run.yaml"
    path.write_text(text)
    with pytest.raises(ParameterError, match=message):
        load_run_config(path)
