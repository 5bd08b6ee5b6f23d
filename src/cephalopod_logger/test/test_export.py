"""bag_export: one CSV per topic with flattened fields."""
from __future__ import annotations

import csv
import subprocess

import pytest

from cephalopod_common.testing import command

T0 = 1_700_000_000_000_000_000


def rows(path):
    with open(path, newline="") as handle:
        return list(csv.DictReader(handle))


def test_export_flattens_nested_fields_and_arrays(write_bag, tmp_path):
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64

    from cephalopod_msgs.msg import MantleState
    mantle = [MantleState(velocity=0.1 * k, r=[1.0 * k, 2.0, 3.0], z=[0.5] * 3) for k in range(4)]
    for k, msg in enumerate(mantle):
        msg.header.stamp.sec, msg.header.stamp.nanosec = 100 + k, 5
    joints = JointState(name=["crank", "x"], position=[0.25])  # arrays of different lengths
    items = [("/cephalopod/mantle/state", m, T0 + k * 10**7) for k, m in enumerate(mantle)]
    items += [("/cephalopod/joint_states", joints, T0), ("/cephalopod/motor/voltage_cmd",
                                                         Float64(data=-3.5), T0 + 5)]
    bag_dir = write_bag("b", items)
    out = tmp_path / "csv"
    result = subprocess.run(command("bag_export") + [str(bag_dir), "-o", str(out)],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in out.iterdir()) == [
        "cephalopod__joint_states.csv", "cephalopod__mantle__state.csv",
        "cephalopod__motor__voltage_cmd.csv"]
    state = rows(out / "cephalopod__mantle__state.csv")
    assert len(state) == 4
    assert list(state[0])[:5] == ["log_time_s", "publish_time_s", "header.stamp.sec",
                                  "header.stamp.nanosec", "header.frame_id"]
    assert float(state[2]["velocity"]) == pytest.approx(0.2)
    assert state[3]["header.stamp.sec"] == "103" and float(state[3]["r[0]"]) == 3.0
    assert [c for c in state[0] if c.startswith("z[")] == ["z[0]", "z[1]", "z[2]"]
    assert float(state[1]["log_time_s"]) == pytest.approx(T0 * 1e-9 + 0.01, abs=1e-6)
    joint = rows(out / "cephalopod__joint_states.csv")[0]
    assert joint["name[0]"] == "crank" and joint["name[1]"] == "x" and joint["position[0]"] == "0.25"
    assert float(rows(out / "cephalopod__motor__voltage_cmd.csv")[0]["data"]) == -3.5


def test_export_topic_filter_and_errors(write_bag, tmp_path):
    from std_msgs.msg import Float64
    bag_dir = write_bag("b", [("/cephalopod/motor/voltage_cmd", Float64(data=1.0), T0),
                              ("/clock_like", Float64(data=2.0), T0 + 1)])
    export = command("bag_export")
    ok = subprocess.run(export + [str(bag_dir), "-o", str(tmp_path / "o"), "--topics",
                                  "motor/voltage_cmd"], capture_output=True, text=True, timeout=60)
    assert ok.returncode == 0 and [p.name for p in (tmp_path / "o").iterdir()] == [
        "cephalopod__motor__voltage_cmd.csv"]
    blocker = tmp_path / "file"
    blocker.write_text("")
    for args, message in (([str(bag_dir), "-o", str(blocker / "x")], "is not writable"),
                          ([str(bag_dir), "-o", str(tmp_path / "p"), "--topics", "nope"],
                           "not in bag"),
                          ([str(tmp_path / "none"), "-o", str(tmp_path / "q")], "does not exist")):
        result = subprocess.run(export + args, capture_output=True, text=True, timeout=60)
        assert result.returncode == 2 and message in result.stderr, result.stderr
