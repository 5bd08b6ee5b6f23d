"""The motor_driver node in its own process, stepped in lockstep over DDS (no mocks).

The test process plays the simulator (:class:`LockstepSim`): it publishes the
band on ``mantle/attachment`` at t_k = t_0 + k * 1 ms and waits for the
driver's answer on ``cable/tension`` with the same stamp before it sends the
next step (sending the same request again while it waits, as the simulator
does; every copy must get the same answer), the band being a
:class:`BandStandIn` driven by the answered tension. Everything asserted is physics and behaviour in SIMULATED time (the
stamps); no wall-clock duration or rate is asserted, only bounded waits for
messages.

The drive's determinism is checked against :class:`DriveTrain` stepped in the
test process with the same inputs (:func:`replay`): the voltage in force at
each step is read back from motor/state, which the driver publishes at every
step where it changes (besides its schedule), so the comparison does not
depend on when a command arrived.
"""
from __future__ import annotations

import math
import re
import sys
import time
from dataclasses import dataclass
from itertools import pairwise

import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from std_msgs.msg import Float64

from cephalopod_common.nodes import shipped_file, stamp_ns
from cephalopod_common.parameters import rebuild
from cephalopod_common.testing import set_parameter
from cephalopod_driver.model import DriveOutput, DriveTrain
from cephalopod_driver.params import DriveParams
from cephalopod_driver.standin import BandStandIn
from cephalopod_driver.testing import DISCOVERY_S, NS, STEP, STEP_NS, T0_NS, LockstepSim, report

DRIVER = f"{NS}/motor_driver"
STATE_PERIOD_NS = 10_000_000   # node.state_rate 100 Hz of simulated time


# --- the reference: DriveTrain in the test process with the same inputs --------------
def drive_params() -> DriveParams:
    return DriveParams.from_yaml(shipped_file("cephalopod_driver", "config/driver.yaml"))


def voltages_in_force(sim: LockstepSim) -> list[float]:
    """The command in force at each request in ``sim.sent``, read back from motor/state.

    The driver publishes motor/state at every step where the command in force
    changes, stamped with the end of that step; 0 V before the first state (no
    command sent before ``connect``).
    """
    by_end = {stamp_ns(s.header.stamp): s.voltage_command for s in sim.states}
    voltage, result = 0.0, []
    for msg in sim.sent:
        end = stamp_ns(msg.header.stamp) + round(msg.step * 1e9)
        voltage = by_end.get(end, voltage)
        result.append(voltage)
    return result


@dataclass
class Replay:
    outputs: list[list[DriveOutput]]   # per request in ``sim.sent``, one per sub-step
    voltages: list[float]


def replay(sim: LockstepSim, params: DriveParams | None = None, changes: dict[int, DriveParams] | None = None,
           resets: set[int] = frozenset()) -> Replay:
    """DriveTrain stepped with every request the driver received and the voltage in force at each.

    ``changes``: new parameters in force from request index k on; ``resets``: indices where
    the drive returns to rest (a reset_count change or time going back).
    """
    drive = DriveTrain(params or drive_params())
    voltages = voltages_in_force(sim)
    outputs = []
    for k, (msg, voltage) in enumerate(zip(sim.sent, voltages, strict=True)):
        if changes and k in changes:
            drive.set_params(changes[k])
        if k in resets:
            drive.reset()
        # sub-step j from the band extrapolated from t_k: x_k + v_k tau + a_k tau^2 / 2, rate v_k + a_k tau,
        # tau = j h (docs/CONTRACTS.md)
        taus = [j * msg.step for j in range(msg.substeps)]
        a = msg.acceleration
        outputs.append([drive.step(msg.step, voltage, msg.displacement + tau * (msg.velocity + 0.5 * tau * a),
                                   msg.velocity + tau * a) for tau in taus])
    return Replay(outputs, voltages)


def assert_matches_replay(sim: LockstepSim, ref: Replay) -> None:
    """Every answer and every motor/state equals the reference's output, bit for bit."""
    expected = [[out.tension for out in outs] for outs in ref.outputs]
    assert len(sim.answers) == len(sim.sent)
    pairs = enumerate(zip(sim.answers, expected, strict=True))
    mismatches = [(k, list(a.tension), e) for k, (a, e) in pairs if list(a.tension) != e]
    assert not mismatches, f"{len(mismatches)} answers differ from DriveTrain, first {mismatches[0]}"
    index = {stamp_ns(m.header.stamp) + round((j + 1) * m.step * 1e9): (k, j)
             for k, m in enumerate(sim.sent) for j in range(m.substeps)}
    for state in sim.states:
        k, j = index[stamp_ns(state.header.stamp)]
        out = ref.outputs[k][j]
        for name in ("voltage_command", "voltage", "current", "speed", "crank_angle", "crank_speed",
                     "torque", "load_torque", "stroke", "stroke_rate", "current_limited"):
            assert getattr(state, name) == getattr(out, name), (name, state.header.stamp)


# --- the node and its parameters -------------------------------------------------------
def start_driver(node_processes, *params: str):
    argv = ["motor_driver", "--ros-args", "-r", f"__ns:={NS}"]
    for p in params:
        argv += ["-p", p]
    return node_processes.start("motor_driver", argv)


def commanded_driver(node_processes, rclpy_node, voltage: float):
    """A driver (watchdog 10 s) in lockstep with a stand-in band, ``voltage`` published; (driver, sim)."""
    driver = start_driver(node_processes, "node.watchdog_timeout:=10.0")
    sim = LockstepSim(rclpy_node, BandStandIn())
    sim.connect()
    sim.command(voltage)
    return driver, sim


def wait_for_output(process, text: str, timeout_s: float = 5.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if text in process.output():
            return True
        time.sleep(0.05)
    return text in process.output()


# --- the tests -------------------------------------------------------------------------------
def test_answers_every_step_with_its_stamp_and_publishes_state_on_the_simulated_schedule(
        node_processes, rclpy_node) -> None:
    """One answer per request with its exact stamp; motor/state and joint_states every 10 ms of simulated time."""
    start_driver(node_processes)
    sim = LockstepSim(rclpy_node, BandStandIn())
    sim.connect()
    sim.command(8.0)
    sim.run(1500, every=100, action=lambda k: sim.command_pub.publish(Float64(data=8.0)))
    sim.drain(0.3)

    # one answer per request, stamped exactly with the request's coupling instant
    assert [a.header.stamp for a in sim.answers] == [m.header.stamp for m in sim.sent]
    assert all(a.header.frame_id == "crank" for a in sim.answers)
    tensions = [f for a in sim.answers for f in a.tension]
    assert all(math.isfinite(f) and f >= 0.0 for f in tensions)
    assert tensions[0] == 0.0 and max(tensions) > 5.0   # slack at rest, then the crank pulls

    # motor/state at the end of a step, every 10 ms of simulated time, and where the command changed
    ends = {stamp_ns(m.header.stamp) + STEP_NS for m in sim.sent}
    stamps = [stamp_ns(s.header.stamp) for s in sim.states]
    assert set(stamps) <= ends and stamps == sorted(stamps)
    assert all(s.header.frame_id == "motor_shaft" for s in sim.states)
    scheduled = [t for t in stamps if (t - stamps[0]) % STATE_PERIOD_NS == 0]
    assert all(b - a == STATE_PERIOD_NS for a, b in pairwise(scheduled))
    assert scheduled[-1] > max(ends) - STATE_PERIOD_NS            # none left out up to the last step
    changed = [s for s in sim.states if (stamp_ns(s.header.stamp) - stamps[0]) % STATE_PERIOD_NS]
    assert [s.voltage_command for s in changed] in ([8.0], [])    # the extra state where 8 V took effect
    assert [s.voltage_command for s in sim.states][0] == 0.0 and sim.states[-1].voltage_command == 8.0

    last = sim.states[-1]
    assert last.voltage == 8.0 and not last.current_limited
    assert 0.0 <= last.crank_angle < 2 * math.pi and last.crank_speed > 5.0
    for s in sim.states:
        assert s.speed == pytest.approx(51.0 * s.crank_speed, rel=1e-12, abs=1e-12)
        assert 0.0 <= s.crank_angle < 2 * math.pi
    assert max(s.stroke for s in sim.states) > 0.015
    assert any(s.current_limited for s in sim.states)   # the start from rest at 8 V: 3.7 A > 2 A

    # joint_states: the crank, at the same instants as motor/state
    assert all(j.name == ["crank"] for j in sim.joints)
    by_stamp = {stamp_ns(s.header.stamp): s for s in sim.states}
    for joint in sim.joints:
        state = by_stamp[stamp_ns(joint.header.stamp)]
        assert joint.position[0] == state.crank_angle and joint.velocity[0] == state.crank_speed
    assert [stamp_ns(j.header.stamp) for j in sim.joints] == stamps


def test_does_not_step_without_the_simulator(node_processes, rclpy_node) -> None:
    """No mantle/attachment, no step: nothing is published but /diagnostics, which says so."""
    start_driver(node_processes)
    sim = LockstepSim(rclpy_node, BandStandIn())
    values = sim.wait_for_diagnostics(lambda v: True, DISCOVERY_S)   # before any coupling step
    assert values["sim_time_s"] == "none" and values["steps_since_last_report"] == "0"
    assert values["_level"] == DiagnosticStatus.WARN
    assert "no coupling steps from the simulator" in values["_message"]

    sim.connect()
    sim.command(6.0)
    start = len(sim.diagnostics)
    deadline = time.monotonic() + 20.0
    while not any(report(d) and int(report(d)["steps_since_last_report"]) > 0 for d in sim.diagnostics[start:]):
        assert time.monotonic() < deadline, "no diagnostics report while stepping"
        sim.run(50, every=25, action=lambda k: sim.command_pub.publish(Float64(data=6.0)))
    sim.drain(0.3)
    states, joints, answers = len(sim.states), len(sim.joints), len(sim.answers)
    assert states > 5
    last_end = (stamp_ns(sim.sent[-1].header.stamp) + STEP_NS) * 1e-9

    sim.drain(1.0)   # the probe sends nothing: the drive must not move, whatever the wall clock does
    assert (len(sim.states), len(sim.joints), len(sim.answers)) == (states, joints, answers)
    values = sim.wait_for_diagnostics(lambda v: v["steps_since_last_report"] == "0", since=start)
    assert values["_level"] == DiagnosticStatus.WARN
    assert "no coupling steps from the simulator (mantle/attachment): not stepping" in values["_message"]
    assert values["sim_time_s"] == f"{last_end:.4f}"   # simulated time stands still
    assert len(sim.states) == states


def test_the_lockstep_is_deterministic_it_equals_the_drive_model(node_processes, rclpy_node) -> None:
    """The same band states and commands give the same answers as DriveTrain in this process."""
    _, sim = commanded_driver(node_processes, rclpy_node, 8.0)
    sim.run(700)
    sim.command(12.0)   # taken at whatever step it arrives: motor/state says which
    sim.run(500)
    sim.drain(0.3)

    ref = replay(sim)
    changes = [(k, v) for k, v in enumerate(ref.voltages) if k and v != ref.voltages[k - 1]]
    assert [v for _, v in changes] == [8.0, 12.0] and ref.voltages[0] == 0.0
    assert changes[0][0] > 0   # 8 V took effect after the handshake, under lockstep
    assert_matches_replay(sim, ref)
    assert max(max(a.tension) for a in sim.answers) > 5.0 and any(s.current_limited for s in sim.states)


def test_commands_beyond_the_supply_are_clamped_with_a_warning(node_processes, rclpy_node) -> None:
    """30 V is clamped to the 12 V supply (the current limit at the start), warned and reported."""
    driver, sim = commanded_driver(node_processes, rclpy_node, 30.0)
    sim.step_until(lambda: sim.states[-1].voltage_command == 30.0)
    sim.step_until(lambda: sim.states[-1].voltage == 12.0)   # once the start-up current limit lets go
    sim.run(300)
    sim.drain(0.3)
    commanded = [s for s in sim.states if s.voltage_command == 30.0]
    assert max(s.voltage for s in commanded) == 12.0 and commanded[-1].voltage == 12.0
    assert max(abs(s.current) for s in sim.states) <= 2.0   # the amplifier's current limit
    assert any(s.current_limited for s in commanded)
    assert_matches_replay(sim, replay(sim))   # DriveTrain clamps the same way
    assert wait_for_output(driver, "voltage command 30 V beyond the supply limit +-12 V: clamped")
    values = sim.wait_for_diagnostics(lambda v: v["commands_clamped"] != "0")
    assert values["commands_clamped"] == "1"   # one command taken, clamped
    assert "1 command(s) clamped to the supply limit" in values["_message"]
    values = sim.wait_for_diagnostics(lambda v: v["current_limit_hit"] == "true")
    assert "current limit hit" in values["_message"] and values["_level"] == DiagnosticStatus.WARN


def test_non_finite_commands_are_refused_and_the_last_valid_one_kept(node_processes, rclpy_node) -> None:
    """NaN and +-inf are refused with a warning; 6 V stays in force and the physics is unchanged."""
    driver, sim = commanded_driver(node_processes, rclpy_node, 6.0)
    sim.step_until(lambda: sim.states[-1].voltage_command == 6.0)
    before = len(sim.states)
    for bad in (math.nan, math.inf, -math.inf):
        sim.command(bad)
        sim.run(30)
    sim.drain(0.3)
    assert all(s.voltage_command == 6.0 for s in sim.states[before:])
    assert sim.states[-1].voltage == 6.0
    assert_matches_replay(sim, replay(sim))
    assert wait_for_output(driver, "refused non-finite voltage command nan; keeping the last valid command 6 V")
    values = sim.wait_for_diagnostics(lambda v: v["commands_refused"] != "0")
    assert "non-finite command(s) refused" in values["_message"]
    assert driver.running()


def test_watchdog_sets_zero_volts_after_its_timeout_of_simulated_time(node_processes, rclpy_node) -> None:
    """0 V once no valid command came for node.watchdog_timeout of simulated time; refused ones do not count."""
    driver = start_driver(node_processes, "node.watchdog_timeout:=0.3")
    sim = LockstepSim(rclpy_node, BandStandIn())
    sim.connect()
    sim.command(6.0)
    sim.step_until(lambda: sim.states[-1].voltage_command == 6.0)
    taken = stamp_ns(next(s for s in sim.states if s.voltage_command == 6.0).header.stamp) - STEP_NS
    # taken: the instant t_j of the step that took 6 V
    sim.run(450, every=100, action=lambda k: sim.command_pub.publish(Float64(data=math.nan)))
    sim.drain(0.3)
    tripped = [s for s in sim.states if s.voltage_command == 0.0 and stamp_ns(s.header.stamp) > taken]
    assert tripped, "the watchdog did not trip"
    first = stamp_ns(tripped[0].header.stamp) - STEP_NS   # the instant of the first step at 0 V
    assert first - taken in (300 * STEP_NS, 301 * STEP_NS)   # the first t_k with t_k - t_j > 0.3 s
    assert all(s.voltage_command == 6.0 for s in sim.states if taken < stamp_ns(s.header.stamp) <= first)
    assert all(s.voltage_command == 0.0 for s in tripped)   # 0 V from then on (no valid command)
    assert tripped[-1].voltage == 0.0 and tripped[-1].crank_speed < 0.5 * tripped[0].crank_speed
    assert_matches_replay(sim, replay(sim))
    assert wait_for_output(driver, "no valid voltage command for 0.3 s: watchdog sets 0 V")
    values = sim.wait_for_diagnostics(lambda v: v["sim_time_s"] != "none" and float(v["sim_time_s"]) > first * 1e-9)
    assert values["watchdog_tripped"] == "true" and "watchdog tripped (no valid command): 0 V" in values["_message"]

    sim.command(6.0)   # a valid command enables the drive again
    sim.step_until(lambda: sim.states[-1].voltage_command == 6.0)
    assert wait_for_output(driver, "voltage command 6 V received: drive enabled")


def test_a_simulator_reset_returns_the_drive_to_rest(node_processes, rclpy_node) -> None:
    """A new reset_count, or stamps that go back, put the drive at rest: slack cable, crank at dead centre."""
    driver, sim = commanded_driver(node_processes, rclpy_node, 8.0)
    sim.step_until(lambda: sim.answers[-1].tension[0] > 5.0)   # the crank pulls the band
    sim.run(20)
    pulling = sim.states[-1]
    assert pulling.crank_speed > 1.0 and pulling.stroke > 0.005

    resets = set()
    for how in ("reset", "restart"):
        if how == "reset":
            sim.reset_count += 1               # the simulator reset: simulated time goes on
        else:
            sim.t_ns = T0_NS - 500 * STEP_NS   # the simulator restarted: its time went back
        sim.band = BandStandIn()               # the mantle at rest
        sim.drain(0.2)                         # nothing of before the reset still in flight
        resets.add(len(sim.sent))
        count = len(sim.states)
        answer = sim.step()
        assert list(answer.tension) == [0.0]          # the cable is slack again
        state = sim.state_at(len(sim.sent) - 1, since=count)
        assert state is not None, "no motor/state at the step after the reset"
        fresh = DriveTrain(drive_params()).step(STEP, 8.0, 0.0, 0.0)   # one step from rest at 8 V
        assert state.crank_angle == fresh.crank_angle and state.speed == fresh.speed
        assert 0.0 <= state.crank_angle < 1e-3 and state.stroke < drive_params().cable.slack
        sim.run(300)                           # the state schedule starts again from the reset
        since = [stamp_ns(s.header.stamp) for s in sim.states[count:]]
        assert since == [stamp_ns(state.header.stamp) + j * STATE_PERIOD_NS for j in range(len(since))]
    sim.drain(0.3)
    assert_matches_replay(sim, replay(sim, resets=resets))
    assert wait_for_output(driver, "simulator reset at t =")
    assert wait_for_output(driver, "simulator restarted at t = 0.500 s")


def test_bad_runtime_parameters_are_rejected_with_their_name_and_the_node_keeps_stepping(
        node_processes, rclpy_node) -> None:
    """Rejected updates name the parameter and change nothing; an accepted one applies from the next step."""
    driver, sim = commanded_driver(node_processes, rclpy_node, 8.0)
    sim.run(300)
    bad = {
        "motor.terminal_resistance": (-1.0, ""),
        "crank.guide_distance": (0.005, "must exceed"),
        "node.state_rate": (0.0, ""),
        "node.watchdog_timeout": (math.inf, ""),
    }
    for name, (value, text) in bad.items():
        result = set_parameter(rclpy_node, DRIVER, name, value)
        assert not result.successful and name in result.reason and text in result.reason, (name, result.reason)
    result = set_parameter(rclpy_node, DRIVER, "node.state_rate", "fast")
    assert not result.successful
    sim.run(200)   # the rejected values changed nothing
    assert set_parameter(rclpy_node, DRIVER, "cable.stiffness", 4000.0).successful
    changed_at = len(sim.sent)   # applied before the service answered: from the next step on
    sim.run(300)
    sim.drain(0.3)
    new = rebuild(drive_params(), "", {"cable.stiffness": 4000.0})
    assert_matches_replay(sim, replay(sim, changes={changed_at: new}))
    assert driver.running()


def test_state_rate_changes_the_simulated_interval_of_motor_state(node_processes, rclpy_node) -> None:
    """node.state_rate sets the interval of motor/state stamps in simulated time, also at run time."""
    start_driver(node_processes, "node.state_rate:=50.0")
    sim = LockstepSim(rclpy_node, BandStandIn())
    sim.connect()
    sim.run(200)
    stamps = [stamp_ns(s.header.stamp) for s in sim.states]
    assert {b - a for a, b in pairwise(stamps)} == {20_000_000}
    assert set_parameter(rclpy_node, DRIVER, "node.state_rate", 200.0).successful
    count = len(sim.states)
    sim.run(200)
    stamps = [stamp_ns(s.header.stamp) for s in sim.states[count + 1:]]   # after the one still due at 50 Hz
    assert len(stamps) > 30 and {b - a for a, b in pairwise(stamps)} == {5_000_000}


@pytest.mark.parametrize("parameter", ["gearhead.efficiency:=1.5", "node.watchdog_timeout:=0.0"])
def test_bad_start_up_parameter_exits_with_a_clear_message(node_processes, parameter: str) -> None:
    """An out-of-range start-up value ends the process with exit code 2 and names the parameter."""
    driver = start_driver(node_processes, parameter)
    driver.popen.wait(timeout=20.0)
    assert driver.popen.returncode == 2
    assert parameter.split(":=")[0] in driver.output()


def test_malformed_attachment_states_get_no_answer_and_a_warning(node_processes, rclpy_node) -> None:
    """A non-finite band (displacement, velocity, acceleration), a step or a sub-step count outside the
    coupling's ranges: no answer, no step, a warning that names the field and its range; good ones go on."""
    driver, sim = commanded_driver(node_processes, rclpy_node, 8.0)
    sim.run(100)
    malformed = [dict(displacement=math.nan), dict(velocity=math.inf), dict(acceleration=-math.inf), dict(step=0.0),
                 dict(step=-STEP), dict(step=0.5), dict(step=math.nan)]
    for fields in malformed:
        assert sim.send_unanswered(sim.message(**fields)) == [], fields
    assert wait_for_output(driver, "refused mantle/attachment (displacement nan")
    assert "displacement, velocity and acceleration must be finite (m, m/s, m/s^2); no answer" in driver.output()
    for fields, reason in ((dict(substeps=0), "substeps: 0 is outside its valid range [1, 100]"),
                           (dict(substeps=11), "substeps: 11 sub-steps of 0.001 s make an exchange period of 0.011 s; "
                                               "the longest is 0.01 s (substeps in [1, 10] at this step)")):
        time.sleep(1.1)   # the warning is throttled to one a second
        assert sim.send_unanswered(sim.message(**fields)) == [], fields
        assert wait_for_output(driver, reason), reason
    sim.run(200)   # the same instant again, well-formed: answered, the drive unaffected by the refused ones
    sim.drain(0.3)
    assert_matches_replay(sim, replay(sim))
    assert driver.running()


FLOOD = """
import sys, rclpy
from std_msgs.msg import Float64
rclpy.init()
node = rclpy.create_node("flood")
pub = node.create_publisher(Float64, "{topic}", 10)
count = 0
try:
    while pub.get_subscription_count() < 1:
        rclpy.spin_once(node, timeout_sec=0.05)
    print("matched", flush=True)
    while True:
        pub.publish(Float64(data={value!r}))
        count += 1
        if count % 1000 == 0:
            print("published", count, flush=True)
except KeyboardInterrupt:
    pass
finally:
    print("published", count, flush=True)
"""


def published(process) -> int:
    counts = re.findall(r"published (\d+)", process.output())
    return int(counts[-1]) if counts else 0


def test_a_flood_of_commands_changes_nothing_but_which_command_is_newest(node_processes, rclpy_node) -> None:
    """Another process floods 6 V commands as fast as it can: the answers are those of a single 6 V command."""
    # The watchdog counts simulated time: a flood process descheduled for a few hundred steps
    # (a loaded machine) must not trip it here, so it is out of the way.
    start_driver(node_processes, "node.watchdog_timeout:=10.0")
    # Under the flood a request can be held up for seconds in DDS (seen: 0.5-5 s with reliable
    # readers, copies sent every 50 ms): the probe sends copies, as the simulator does.
    sim = LockstepSim(rclpy_node, BandStandIn())
    sim.connect()
    flood = node_processes.start("flood", [sys.executable, "-c", FLOOD.format(
        topic=f"{NS}/motor/voltage_cmd", value=6.0)])
    assert wait_for_output(flood, "published 1000", DISCOVERY_S), flood.output()
    sim.step_until(lambda: sim.states[-1].voltage_command == 6.0)   # its commands reach the driver
    before = published(flood)
    run_from = len(sim.sent)
    while len(sim.sent) - run_from < 1000 or published(flood) - before < 2000:   # the flood runs throughout
        assert len(sim.sent) - run_from < 6000, f"the flood published {published(flood) - before} commands"
        sim.run(250)
    assert flood.running()
    sim.drain(0.1)
    flood.stop()

    ref = replay(sim)
    first = ref.voltages.index(6.0)   # the step that took the first command of the flood
    assert first <= run_from and ref.voltages[first:] == [6.0] * (len(sim.sent) - first)   # then 6 V throughout
    assert_matches_replay(sim, ref)   # the same physics as one command of 6 V at that step
    assert max(max(a.tension) for a in sim.answers) > 5.0
    print("requests sent again under the flood (t_k ns, copies, s waited):", sim.resends)


def test_k_substeps_per_request_are_the_drive_stepped_against_the_extrapolated_band(node_processes, rclpy_node):
    """With K sub-steps per request, the K answered tensions and every motor/state (stamped at sub-step ends,
    at the state rate) are DriveTrain's, stepped against the band extrapolated from t_k, bit for bit."""
    driver, sim = commanded_driver(node_processes, rclpy_node, 8.0)
    for k in range(300):
        sim.step(substeps=(5, 3, 10)[k % 3])
    sim.drain(0.3)
    assert all(len(a.tension) == m.substeps for a, m in zip(sim.answers[1:], sim.sent[1:], strict=True))
    starts = {stamp_ns(m.header.stamp) + round(m.step * 1e9) for m in sim.sent}
    assert any(stamp_ns(s.header.stamp) not in starts for s in sim.states), "no motor/state inside an exchange"
    assert max(max(a.tension) for a in sim.answers) > 5.0
    assert_matches_replay(sim, replay(sim))
    assert driver.running()
