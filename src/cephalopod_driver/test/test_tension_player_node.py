"""The tension_player node in its own process, stepped in lockstep over DDS: playback, reset, bad CSV.

The test process plays the simulator: it publishes ``mantle/attachment`` at
t_k = t_0 + k * 1 ms and waits for the answer on ``cable/tension`` with the
same stamp before it sends the next request (sending the same request again
while it waits, as the simulator does; every copy must get the same answer). The answers are compared with
:class:`TensionTrace` evaluated in this process at t_k minus the instant the
trace started (the first request, a reset, a new trace): simulated time only.
"""
from __future__ import annotations

from itertools import pairwise
from pathlib import Path

import pytest

from cephalopod_common.nodes import stamp_s
from cephalopod_common.testing import set_parameter
from cephalopod_driver.tension_trace import TensionTrace
from cephalopod_driver.testing import NS, LockstepSim

T0_NS = 2_000_000_000         # the first coupling instant: 2.0 s of simulated time
SQUARE = "time_s,tension_N\n0,0\n0.2,0\n0.2001,12\n0.4,12\n0.4001,0\n0.6,0\n"   # 12 N from 0.2 to 0.4 s
RAMP = "# a ramp\n0,1\n0.1,3\n"


def player_sim(node) -> LockstepSim:
    """The simulator's side of the coupling, with no band model (the player ignores the band)."""
    return LockstepSim(node, t0_ns=T0_NS)


def assert_plays(sim: LockstepSim, trace: TensionTrace, loop: bool, start_index: int, end_index: int) -> None:
    """Answers ``start_index`` to ``end_index`` follow ``trace`` from the instant of ``sent[start_index]``."""
    start = stamp_s(sim.sent[start_index].header.stamp)
    played = sim.played(start_index)[:end_index - start_index]
    assert len(played) == end_index - start_index
    for t, tension in played:
        assert tension == pytest.approx(trace.tension(t - start, loop), rel=1e-12, abs=1e-9), (t - start)


def start_player(node_processes, *params: str):
    argv = ["tension_player", "--ros-args", "-r", f"__ns:={NS}"]
    for p in params:
        argv += ["-p", p]
    return node_processes.start("tension_player", argv)


def set_csv(node, path: Path):
    return set_parameter(node, f"{NS}/tension_player", "csv_file", str(path))


def test_answers_each_step_with_the_trace_at_its_time_since_the_first_instant(
        node_processes, rclpy_node, tmp_path: Path) -> None:
    csv = tmp_path / "square.csv"
    csv.write_text(SQUARE)
    start_player(node_processes, f"csv_file:={csv}", "loop:=true")
    sim = player_sim(rclpy_node)
    sim.connect(driver=False)
    sim.run(1500)   # 1.5 s: two periods of 0.6 s and the third pulse

    assert [a.header.stamp for a in sim.answers] == [m.header.stamp for m in sim.sent]
    assert all(a.header.frame_id == "crank" for a in sim.answers)
    assert_plays(sim, TensionTrace.from_csv(csv), True, 0, len(sim.sent))
    values = [a.tension[0] for a in sim.answers]
    rises = [k for k, (a, b) in enumerate(pairwise(values)) if a < 6.0 <= b]
    assert len(rises) == 3 and values[0] == 0.0   # at 0.2, 0.8 and 1.4 s of the trace
    assert [rises[1] - rises[0], rises[2] - rises[1]] == [600, 600]   # the period, in steps of 1 ms


def test_without_loop_the_last_value_is_held(node_processes, rclpy_node, tmp_path: Path) -> None:
    csv = tmp_path / "ramp.csv"
    csv.write_text(RAMP)
    start_player(node_processes, f"csv_file:={csv}", "loop:=false")
    sim = player_sim(rclpy_node)
    sim.connect(driver=False)
    sim.run(300)
    assert_plays(sim, TensionTrace.from_csv(csv), False, 0, len(sim.sent))
    # the knots at 1 ms and 50 ms of the trace: 1 N + 20 N/s * t
    assert sim.answers[0].tension[0] == pytest.approx(1.02) and sim.answers[49].tension[0] == pytest.approx(2.0)
    assert {a.tension[0] for a in sim.answers[100:]} == {3.0}


def test_a_simulator_reset_or_restart_plays_the_trace_from_its_start(
        node_processes, rclpy_node, tmp_path: Path) -> None:
    csv = tmp_path / "square.csv"
    csv.write_text(SQUARE)
    start_player(node_processes, f"csv_file:={csv}", "loop:=true")
    trace = TensionTrace.from_csv(csv)
    sim = player_sim(rclpy_node)
    sim.connect(driver=False)
    sim.run(300)                      # inside the 12 N pulse
    assert sim.answers[-1].tension[0] == 12.0

    reset_at = len(sim.sent)
    sim.reset_count += 1              # a reset: simulated time goes on, the trace starts again
    sim.run(300)
    assert sim.answers[reset_at].tension[0] == 0.0
    restart_at = len(sim.sent)
    sim.t_ns = T0_NS - 1_000_000_000  # a restarted simulator: its time went back before the start
    sim.run(300)
    assert_plays(sim, trace, True, 0, reset_at)
    assert_plays(sim, trace, True, reset_at, restart_at)
    assert_plays(sim, trace, True, restart_at, len(sim.sent))
    assert max(a.tension[0] for a in sim.answers[reset_at:restart_at]) == 12.0   # a whole pulse again


def test_a_bad_csv_at_run_time_is_rejected_and_the_old_trace_plays_on(
        node_processes, rclpy_node, tmp_path: Path) -> None:
    square, ramp, bad = tmp_path / "square.csv", tmp_path / "ramp.csv", tmp_path / "bad.csv"
    square.write_text(SQUARE)
    ramp.write_text(RAMP)
    bad.write_text("0,0\n0.1\n")
    player = start_player(node_processes, f"csv_file:={square}")
    sim = player_sim(rclpy_node)
    sim.connect(driver=False)
    sim.run(150)
    result = set_csv(rclpy_node, bad)
    assert not result.successful
    assert "csv_file" in result.reason and "bad.csv:2: expected 2 columns" in result.reason, result.reason
    sim.run(200)                      # the same trace, from the same start
    assert_plays(sim, TensionTrace.from_csv(square), True, 0, len(sim.sent))
    assert max(a.tension[0] for a in sim.answers) == 12.0

    new_at = len(sim.sent)
    assert set_csv(rclpy_node, ramp).successful   # a new trace plays from its start at the next step
    sim.run(200)
    assert_plays(sim, TensionTrace.from_csv(ramp), True, new_at, len(sim.sent))
    assert sim.answers[new_at].tension[0] == pytest.approx(1.02)   # the knot 1 ms into the new trace
    assert player.running()


def test_malformed_csv_stops_the_start_with_line_and_column(node_processes, tmp_path: Path) -> None:
    csv = tmp_path / "bad.csv"
    csv.write_text("time_s,tension_N\n0,0\n0.1,x\n")
    player = start_player(node_processes, f"csv_file:={csv}")
    player.popen.wait(timeout=20.0)
    assert player.popen.returncode == 2
    assert "bad.csv:3: column 2 (tension_N): 'x' is not a number" in player.output()
