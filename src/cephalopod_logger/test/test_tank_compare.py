"""tank_compare on synthetic tank data with a known mean velocity, and the CSV's validation."""
from __future__ import annotations

import json
import math
import subprocess

import numpy as np
import pytest

from cephalopod_common.testing import command
from cephalopod_logger.synthetic_tank import velocity, write_csv
from cephalopod_logger.tank_data import TankDataError, read_tank_csv, savgol_velocity

V_MEAN, AMPLITUDE, FREQ = 0.05, 0.03, 1.0
SIM_T0 = 100.0  # s, sim time of the run's first message


def run_items(mean_velocity: float, start_s: float, lag_s: float = 0.0, rate_hz: float = 200.0,
              duration_s: float = 14.0):
    """MantleState messages of a run swimming like the synthetic tank, stamped with sim time."""
    from cephalopod_common.nodes import to_stamp
    from cephalopod_msgs.msg import MantleState
    for k in range(int(duration_s * rate_hz)):
        tau = k / rate_hz - start_s
        v = 0.0 if tau <= 0 else mean_velocity + AMPLITUDE * math.sin(2 * math.pi * FREQ * (tau - lag_s))
        msg = MantleState(velocity=v)
        t = SIM_T0 + k / rate_hz
        msg.header.stamp = to_stamp(t)
        yield "/cephalopod/mantle/state", msg, 1_700_000_000_000_000_000 + k * 5_000_000


def compare(tmp_path, bag_dir, csv_path, *extra):
    out = tmp_path / "metrics.json"
    result = subprocess.run(command("tank_compare") + [
        str(bag_dir), str(csv_path), "-o", str(tmp_path / "fig6.png"), "--json", str(out), *extra],
        capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "fig6.png").stat().st_size > 10_000
    return json.loads(out.read_text()), result.stdout


@pytest.mark.parametrize("align, window", [("start", ["0.5", "8.5"]),  # since motion start
                                           ("xcorr", ["1.5", "9.5"])])  # tank time (start 1 s)
def test_known_mean_velocity_gives_the_known_error(write_bag, tmp_path, align, window):
    csv_path = write_csv(tmp_path / "tank.csv", duration_s=12.0, mean_velocity=V_MEAN,
                         amplitude=AMPLITUDE, frequency=FREQ, start_s=1.0)
    bag_dir = write_bag("run", run_items(1.1 * V_MEAN, start_s=2.5))  # 10 % faster
    # 8 whole cycles of swimming: the means are exactly V_mean and 1.1 V_mean
    metrics, table = compare(tmp_path, bag_dir, csv_path, "--align", align,
                             "--time-window", *window)
    assert metrics["mean_tank"] == pytest.approx(V_MEAN, rel=0.01)
    assert metrics["mean_run"] == pytest.approx(1.1 * V_MEAN, rel=0.01)
    assert metrics["error"] == pytest.approx(0.10, abs=0.01)
    assert metrics["offset_s"] == pytest.approx(SIM_T0 + 1.5, abs=0.05)
    assert metrics["rms_error"] == pytest.approx(0.1 * V_MEAN, rel=0.15)
    assert "error e = |mean V - mean V*| / mean V*" in table


def test_phase_lag_of_the_run_is_measured(write_bag, tmp_path):
    csv_path = write_csv(tmp_path / "tank.csv", duration_s=12.0, mean_velocity=V_MEAN,
                         amplitude=AMPLITUDE, frequency=FREQ, start_s=1.0)
    bag_dir = write_bag("run", run_items(V_MEAN, start_s=1.0, lag_s=0.12))
    metrics, _ = compare(tmp_path, bag_dir, csv_path, "--time-window", "0.5", "8.5")
    assert metrics["phase_lag_s"] == pytest.approx(0.12, abs=0.041)  # one frame at 25 fps
    assert metrics["phase_lag_deg"] == pytest.approx(0.12 * 360, abs=15)
    assert metrics["error"] < 0.01


def test_savgol_velocity_of_noisy_tracking(tmp_path):
    data = read_tank_csv(write_csv(tmp_path / "t.csv", duration_s=10.0, noise_m=2e-4, start_s=0.0))
    v = savgol_velocity(data, window=11, order=3)
    truth = velocity(data.time, V_MEAN, AMPLITUDE, FREQ, 0.0)
    assert np.sqrt(np.mean((v[10:-10] - truth[10:-10]) ** 2)) < 0.01
    for window, order, message in ((10, 3, "odd"), (11, 11, "order"), (1001, 3, "longer")):
        with pytest.raises(ValueError, match=message):
            savgol_velocity(data, window, order)


@pytest.mark.parametrize("text, message", [
    ("0,0\n0.04,0\n", "columns must be time_s, displacement_m"),
    ("time_s,displacement_m,speed\n0,0,0\n", r"unknown \['speed'\]"),
    ("time_s,displacement_m\n0,0\n0.04,abc\n0.08,0\n", ":3: column displacement_m: 'abc' is not"),
    ("time_s,displacement_m\n0,0\n0.04,0\n0.04,0\n", ":4: column time_s: 0.04 does not increase"),
    ("time_s,displacement_m\n0,0\n0.04,0\n0.2,0\n0.24,0\n", ":4: column time_s: frame interval"),
    ("time_s,displacement_m\n0,0\n0.04\n", ":3: 1 values, expected 2"),
    ("time_s,displacement_m\n0,0\n0.04,nan\n", "is not finite"),
])
def test_malformed_csv_names_line_and_column(tmp_path, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    with pytest.raises(TankDataError, match=message):
        read_tank_csv(path)


def test_cli_errors_are_clear(write_bag, tmp_path):
    csv_path = write_csv(tmp_path / "tank.csv")
    bag_dir = write_bag("run", run_items(V_MEAN, 1.0, duration_s=2.0))
    cmd = command("tank_compare")
    for args, message in (
        ([str(tmp_path / "nobag"), str(csv_path)], "does not exist"),
        ([str(bag_dir), str(csv_path), "-o", str(tmp_path / "no" / "f.png")], "not writable"),
        ([str(bag_dir), str(csv_path), "--run-topic", "pose"], "not in bag"),
        ([str(bag_dir), str(csv_path), "--run-field", "speed"], "no field 'speed'"),
        ([str(bag_dir), str(csv_path), "--window", "4"], "odd number"),
    ):
        result = subprocess.run(cmd + args + (["-o", str(tmp_path / "f.png")] if "-o" not in args
                                              else []), capture_output=True, text=True, timeout=60)
        assert result.returncode == 2 and message in result.stderr, (args, result.stderr)
