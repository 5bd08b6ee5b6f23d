"""The coupling of the drive train and the mantle: one rule, in process and over ROS.

The exchange instants are t_k = t_0 + k K h: the drive and the shell exchange
once per K sub-steps of length h (``CouplingSettings``: ``coupling_step`` h,
``substeps`` K). At each t_k:

1. the shell gives the state of its cable attachment band at t_k, the inward
   displacement x_k, its rate v_k and its acceleration a_k, with h and K
   (:class:`BandState`, :func:`band_state`);
2. the drive advances K sub-steps under the voltage command in force at t_k;
   sub-step j (j = 0 .. K-1) covers [t_k + j h, t_k + (j+1) h] and starts from
   the band extrapolated to second order, x_j = x_k + v_k tau + a_k tau^2 / 2
   with rate v_j = v_k + a_k tau at tau = j h (``BandState.at``); the drive
   steps it as one step from that band (``DriveTrain.step``) and ends with the
   bundle tension F_j at x_j + v_j h (the cable law is computed there, once, on
   the drive's side); it answers the K tensions (:func:`drive_answer`);
3. the shell advances to t_{k+1} = t_k + K h with the tension running
   linearly through the knots F_j at t_k + (j+1) h, from the last tension of
   the exchange before (first-order hold; :func:`advance_shell`, once per
   exchange). Its integrator takes each stage's tension at the stage's time
   and chooses its own steps: they are not cut at the sub-step instants.

With K = 1 this is one exchange per step h, the band extrapolated inside
``DriveTrain.step`` alone. The second-order term keeps long exchanges exact
where a linear extrapolation does not (docs/MODEL.md, "Coupling step": at K h
= 5 ms the linear one moved eta_E by 0.35 %, the second-order one by 0.03 %).
``cephalopod_sim.vehicle.CoupledVehicle`` runs the three in one process. Over ROS the simulator publishes step 1 on
``mantle/attachment``, the motor driver (or the tension player) answers step 2
on ``cable/tension`` with the same stamp, and the simulator does not integrate
past t_k before it holds that answer (lockstep): both compute the same
physics, whatever the machine's load. No rclpy here.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol

from cephalopod_common.parameters import ParameterError, Parameters, param

from . import kernels as drive_kernels
from .model import DriveOutput, DriveTrain

MAX_EXCHANGE_PERIOD = 0.01   # s: the longest K h, the longest the band is extrapolated


class Shell(Protocol):
    """What the coupling needs of the shell (cephalopod_sim.shell.ShellModel)."""

    def set_tension_ramp(self, tensions: Sequence[float], step: float) -> None: ...

    def advance(self, dt: float) -> None: ...


class ShellState(Protocol):
    """What the coupling reads of the shell's outputs (cephalopod_sim.shell.ShellOutputs)."""

    t: float
    attachment_displacement: float
    attachment_velocity: float
    attachment_acceleration: float


@dataclass(frozen=True)
class CouplingSettings(Parameters):
    """The coupling's steps, declared once: the in-process vehicle's and the simulator node's."""

    coupling_step: float = param(1e-3, (1e-5, 0.01), "s", "sub-step h: the drive steps this long and answers "
                                 "one tension per sub-step, a knot of the shell's tension ramp", read_only=True)
    substeps: int = param(10, (1, 100), "", "sub-steps K per exchange: the drive and the shell exchange the band's "
                          "state and K tensions every K h", read_only=True)

    def check(self) -> None:
        if self.coupling_step * self.substeps > MAX_EXCHANGE_PERIOD * (1.0 + 1e-9):
            raise ParameterError("substeps", f"{self.substeps} sub-steps of {self.coupling_step:g} s make an "
                                 f"exchange period of {self.exchange_period:g} s; the longest is "
                                 f"{MAX_EXCHANGE_PERIOD:g} s (substeps in [1, "
                                 f"{int(MAX_EXCHANGE_PERIOD / self.coupling_step + 1e-9)}] at this coupling_step)")

    @property
    def exchange_period(self) -> float:
        """K h (s): the time between two exchanges."""
        return self.coupling_step * self.substeps


@dataclass(frozen=True)
class BandState:
    """The attachment band at an exchange instant: what the shell gives the drive."""

    t: float             # s, the exchange instant t_k
    displacement: float  # m, mean inward displacement of the band (r0 - r)
    velocity: float      # m/s, its rate
    acceleration: float  # m/s^2, its second derivative
    step: float          # s, the sub-step h
    substeps: int = 1    # K: the drive answers for [t_k, t_k + K h], one tension per sub-step

    def at(self, j: int) -> tuple[float, float]:
        """The band extrapolated to the start of sub-step j: (x_k + v_k tau + a_k tau^2 / 2 (m),
        v_k + a_k tau (m/s)) at tau = j h."""
        tau = j * self.step
        return (self.displacement + tau * (self.velocity + 0.5 * tau * self.acceleration),
                self.velocity + tau * self.acceleration)


def band_state(outputs: ShellState, step: float, substeps: int = 1) -> BandState:
    """Step 1: the band's state from the shell's outputs at t_k."""
    return BandState(outputs.t, outputs.attachment_displacement, outputs.attachment_velocity,
                     outputs.attachment_acceleration, step, substeps)


def drive_answer(drive: DriveTrain, voltage_command: float, band: BandState) -> list[DriveOutput]:
    """Step 2: advance the drive K sub-steps from t_k; output j's ``tension`` is the shell's knot at t_k + (j+1) h.

    Sub-step j is ``drive.step(band.step, voltage_command, *band.at(j))``, run in compiled code
    (kernels.drive_exchange; test_drive_kernels.py holds the two equal to 1e-12).
    """
    for name, value in (("voltage_command", voltage_command), ("band.displacement", band.displacement),
                        ("band.velocity", band.velocity), ("band.acceleration", band.acceleration)):
        if not math.isfinite(value):
            raise ValueError(f"{name} must be finite, got {value!r}")
    if not (band.step > 0.0 and math.isfinite(band.step)):
        raise ValueError(f"band.step must be a finite number > 0 s, got {band.step!r}")
    return drive_kernels.exchange(drive, voltage_command, band.displacement, band.velocity, band.acceleration,
                                  band.step, band.substeps)


def advance_shell(shell: Shell, tensions: Sequence[float], step: float) -> None:
    """Step 3: the shell advances the exchange, len(tensions) sub-steps of ``step`` (s), the tension (N)
    linear from its present value through tensions[j] at the end of sub-step j."""
    shell.set_tension_ramp(tensions, step)
    shell.advance(len(tensions) * step)
