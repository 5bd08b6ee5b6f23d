"""Test support of the lockstep nodes (installed, like launch_testing): the simulator's side, in a test process.

:class:`LockstepSim` publishes the band on ``mantle/attachment`` at
t_k = t_0 + k * 1 ms (one sub-step per exchange) and waits for the answer on ``cable/tension`` with the
same stamp before it sends the next step, sending the same request again
while it waits, as the simulator does (every copy must get the same answer).
With a :class:`~cephalopod_driver.standin.BandStandIn` the band follows the
answered tension. It also collects the driver's other outputs. Used by the
tests of ``motor_driver`` and ``tension_player``.
"""
from __future__ import annotations

import time
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.node import Node
from rclpy.qos import QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Header

from cephalopod_common.lockstep import DirectSubscription
from cephalopod_common.nodes import ns_to_stamp, stamp_ns, stamp_s
from cephalopod_msgs.msg import AttachmentState, CableTension, MotorState

from .standin import BandStandIn

NS = "/cephalopod"
DISCOVERY_S = 15.0
ANSWER_S = 20.0                # s of wall time: the longest wait for one answer (a stalled machine)
RESEND_S = 0.05                # s of wall time: an unanswered request is sent again this often, as the simulator does
STEP_NS = 1_000_000            # the coupling step: 1 ms
STEP = STEP_NS * 1e-9
T0_NS = 1_000_000_000          # the first coupling instant: 1.0 s of simulated time
QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE)


class LockstepSim:
    """The simulator's side of the coupling, in the test process, and the driver's other outputs.

    The coupling messages are taken without an executor (``DirectSubscription``), as the
    simulator does; ``spin_until`` (parameter services) ignores them.
    """

    def __init__(self, node: Node, band: BandStandIn | None = None, t0_ns: int = T0_NS,
                 resend_s: float | None = RESEND_S, answer_s: float = ANSWER_S) -> None:
        self.node = node
        self.band = band
        self.t_ns = t0_ns
        # An unanswered request is sent again (the same message) every resend_s, as the simulator
        # does: DDS may hold a sample up for seconds on a loaded machine. The node answers a copy
        # with the same answer, without a step; None: one request, one answer, strictly.
        self.resend_s = resend_s
        self.answer_s = answer_s
        self.resends: list[tuple[int, int, float]] = []   # (t_k in ns, copies sent, s of wall time waited)
        self._answered: dict[int, tuple[float, ...]] = {}   # t_k in ns -> its tensions
        self.reset_count = 0
        self._tension = 0.0   # N, the last tension answered
        self.attachment = node.create_publisher(AttachmentState, f"{NS}/mantle/attachment", QOS)
        self.command_pub = node.create_publisher(Float64, f"{NS}/motor/voltage_cmd", QOS)
        self._answers = DirectSubscription(node, CableTension, f"{NS}/cable/tension", QOS)
        self._states = DirectSubscription(node, MotorState, f"{NS}/motor/state", QOS)
        self._joints = DirectSubscription(node, JointState, f"{NS}/joint_states", QOS)
        self._diagnostics = DirectSubscription(node, DiagnosticArray, "/diagnostics", QOS)
        self.sent: list[AttachmentState] = []        # every request the driver received, in order
        self.answers: list[CableTension] = []        # the answers, one per request from connect() on
        self.states: list[MotorState] = []
        self.joints: list[JointState] = []
        self.diagnostics: list[DiagnosticArray] = []

    # --- the exchange ---------------------------------------------------------
    def message(self, displacement: float | None = None, velocity: float | None = None,
                acceleration: float | None = None, step: float = STEP, substeps: int = 1) -> AttachmentState:
        """The request for the present instant: the stand-in band's state (under the last tension) unless given."""
        if displacement is None:
            displacement = self.band.displacement if self.band else 0.0
        if velocity is None:
            velocity = self.band.velocity if self.band else 0.0
        if acceleration is None:
            acceleration = self.band.acceleration(self._tension) if self.band else 0.0
        return AttachmentState(header=Header(stamp=ns_to_stamp(self.t_ns)), displacement=displacement,
                               velocity=velocity, acceleration=acceleration, step=step, substeps=substeps,
                               reset_count=self.reset_count)

    def step(self, **band) -> CableTension:
        """One lockstep coupling step: send the band at t_k, hold the answer for t_k, advance."""
        msg = self.message(**band)
        self.attachment.publish(msg)
        self.sent.append(msg)
        start = time.monotonic()
        deadline, copies = start + self.answer_s, 1
        while True:
            remaining = deadline - time.monotonic()
            assert remaining > 0.0, f"no answer for t = {self.t_ns * 1e-9:.3f} s ({copies} copies sent)"
            answers = self._late_copies_dropped(self._answers.wait_all(min(remaining, self.resend_s or remaining)))
            if answers or self.resend_s is None:
                break
            self.attachment.publish(msg)
            copies += 1
        assert answers, f"no answer for t = {self.t_ns * 1e-9:.3f} s"
        assert {stamp_ns(a.header.stamp) for a in answers} == {self.t_ns} and len(answers) <= copies, (
            f"answers stamped {[stamp_ns(a.header.stamp) for a in answers]} ns to the request {self.t_ns} ns")
        assert len({tuple(a.tension) for a in answers}) == 1   # copies of a request: the same answer
        if copies > 1:
            self.resends.append((self.t_ns, copies, time.monotonic() - start))
        answer = answers[0]
        self.answers.append(answer)
        self._answered[self.t_ns] = tuple(answer.tension)
        self._advance(answer.tension)
        self.collect()
        return answer

    def run(self, n: int, every: int = 0, action=None) -> None:
        """``n`` steps; ``action(k)`` before step k when ``every`` divides k."""
        for k in range(n):
            if every and action is not None and k % every == 0:
                action(k)
            self.step()

    def _advance(self, tensions) -> None:
        """On by the answer's sub-steps (of STEP), the stand-in band holding each tension over its own."""
        for tension in tensions:
            if self.band is not None:
                self.band.advance(STEP, tension)
            self.t_ns += STEP_NS
            self._tension = tension

    def played(self, first: int = 0) -> list[tuple[float, float]]:
        """(the knot's time t_k + h in s, the answered tension) from ``sent[first]`` on (one sub-step per exchange)."""
        pairs = zip(self.sent[first:], self.answers[first:], strict=True)
        return [(stamp_s(m.header.stamp) + m.step, a.tension[0]) for m, a in pairs]

    def send_unanswered(self, msg: AttachmentState, wait_s: float = 0.3) -> list[CableTension]:
        """Send ``msg`` (not counted as a step) and return whatever answers come within ``wait_s``."""
        self.attachment.publish(msg)
        deadline = time.monotonic() + wait_s
        extra = []
        while (remaining := deadline - time.monotonic()) > 0.0:
            extra += self._late_copies_dropped(self._answers.wait_all(remaining))
        return extra

    def connect(self, driver: bool = True) -> None:
        """Wait for discovery, then send the first request until it is answered; step until motor/state comes.

        DDS delivers nothing to a reader that is not matched yet, so the first
        request is sent again (same message) until its answer arrives. A node
        that answers a repeated request without stepping, or one that takes it
        for a restart, is at rest either way: no command was sent before this
        point (0 V) and the band is at rest, so the drive does not move.
        """
        subs = [self.attachment] + ([self.command_pub] if driver else [])
        topics = [self._answers] + ([self._states, self._joints] if driver else [])
        deadline = time.monotonic() + DISCOVERY_S
        while not (all(p.get_subscription_count() > 0 for p in subs)
                   and all(s.subscription.get_publisher_count() > 0 for s in topics)):
            assert time.monotonic() < deadline, "the node's topics were not discovered"
            time.sleep(0.05)
        msg = self.message()
        self.sent.append(msg)
        answers: list[Any] = []
        sends = 0
        while not answers:
            assert time.monotonic() < deadline, "no answer on cable/tension"
            self.attachment.publish(msg)
            sends += 1
            answers = self._answers.wait_all(0.25)
            assert all(a.header.stamp == msg.header.stamp for a in answers)
        if sends > 1:   # answers to the copies may follow
            drain_until = time.monotonic() + 0.3
            while (remaining := drain_until - time.monotonic()) > 0.0:
                assert all(a.header.stamp == msg.header.stamp for a in self._answers.wait_all(remaining))
        self.answers = [answers[0]]
        self._answered[stamp_ns(msg.header.stamp)] = tuple(answers[0].tension)
        self._advance(answers[0].tension)
        self.collect()
        while driver and not (self.states and self.joints):
            self.step()
            assert time.monotonic() < deadline, "no motor/state or joint_states"

    def collect(self) -> None:
        self.states += self._states.take_all()
        self.joints += self._joints.take_all()
        self.diagnostics += self._diagnostics.take_all()

    def _late_copies_dropped(self, answers: list[CableTension]) -> list[CableTension]:
        """Without the answers to copies of requests already answered (each the same as the first)."""
        fresh = []
        for a in answers:
            t = stamp_ns(a.header.stamp)
            if t in self._answered and t != self.t_ns:
                assert tuple(a.tension) == self._answered[t], f"a copy of the request {t} ns answered differently"
            else:
                fresh.append(a)
        return fresh

    def drain(self, wait_s: float) -> None:
        """Collect for ``wait_s`` of wall time, checking that no answer comes unasked."""
        deadline = time.monotonic() + wait_s
        while (remaining := deadline - time.monotonic()) > 0.0:
            extra = self._late_copies_dropped(self._answers.wait_all(min(remaining, 0.05)))
            assert not extra, f"answers nobody asked for: {[stamp_ns(a.header.stamp) for a in extra]} ns"
            self.collect()

    # --- the command and the diagnostics ---------------------------------------
    def command(self, voltage: float, settle_s: float = 0.2) -> None:
        """Publish one command and give DDS time to deliver it (it is taken at a later step)."""
        self.command_pub.publish(Float64(data=voltage))
        time.sleep(settle_s)

    def step_until(self, condition, max_steps: int = 3000) -> int:
        """Step until ``condition()`` holds; return how many steps that took."""
        for k in range(max_steps):
            if condition():
                return k
            self.step()
        assert condition(), f"not reached within {max_steps} steps"
        return max_steps

    def wait_for_diagnostics(self, condition, timeout_s: float = 5.0, since: int = 0) -> dict[str, str]:
        """The values (and "_level", "_message") of the first driver report from ``diagnostics[since]``
        on that meets ``condition``, waiting for new ones up to ``timeout_s``."""
        deadline = time.monotonic() + timeout_s
        while True:
            self.collect()
            for array in self.diagnostics[since:]:
                values = report(array)
                if values is not None and condition(values):
                    return values
            since = len(self.diagnostics)
            assert time.monotonic() < deadline, "no such diagnostics report"
            time.sleep(0.05)

    def state_at(self, index: int, since: int = 0, timeout_s: float = 2.0) -> MotorState | None:
        """The motor/state (from ``states[since]`` on) published at the end of request ``sent[index]``.

        It follows the answer: wait for it up to ``timeout_s``; None if none came.
        """
        end = stamp_ns(self.sent[index].header.stamp) + round(self.sent[index].step * 1e9)
        deadline = time.monotonic() + timeout_s
        while True:
            self.collect()
            found = [s for s in self.states[since:] if stamp_ns(s.header.stamp) == end]
            if found or time.monotonic() > deadline:
                return found[-1] if found else None
            time.sleep(0.01)


def report(array: DiagnosticArray) -> dict[str, str] | None:
    for status in array.status:
        if status.name == "motor_driver: drive":
            return ({kv.key: kv.value for kv in status.values}
                    | {"_level": status.level, "_message": status.message})
    return None
