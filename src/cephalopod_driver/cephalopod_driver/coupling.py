"""The coupling of the drive train and the mantle at one coupling step: one rule, in process and over ROS.

At each coupling instant t_k = t_0 + k dt:

1. the shell gives the state of its cable attachment band at t_k, the inward
   displacement x_k and its rate v_k (:class:`BandState`, :func:`band_state`);
2. the drive advances [t_k, t_k + dt] under the voltage command in force,
   against that band, and answers with the bundle tension F_k
   (:func:`drive_answer`, i.e. ``DriveTrain.step``: the cable law is computed
   there, once, on the drive's side);
3. the shell advances [t_k, t_k + dt] holding F_k (:func:`advance_shell`).

``cephalopod_sim.vehicle.CoupledVehicle`` runs the three in one process. Over
ROS the simulator publishes step 1 on ``mantle/attachment``, the motor driver
(or the tension player) answers step 2 on ``cable/tension`` with the same
stamp, and the simulator does not integrate past t_k before it holds that
answer (lockstep): both compute the same physics, whatever the machine's load.
No rclpy here.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from .model import DriveOutput, DriveTrain


class Shell(Protocol):
    """What the coupling needs of the shell (cephalopod_sim.shell.ShellModel)."""

    def set_cable_tension(self, F: float) -> None: ...

    def advance(self, dt: float) -> None: ...


class ShellState(Protocol):
    """What the coupling reads of the shell's outputs (cephalopod_sim.shell.ShellOutputs)."""

    t: float
    attachment_displacement: float
    attachment_velocity: float


@dataclass(frozen=True)
class BandState:
    """The attachment band at a coupling instant: what the shell gives the drive."""

    t: float             # s, the coupling instant t_k
    displacement: float  # m, mean inward displacement of the band (r0 - r)
    velocity: float      # m/s, its rate
    step: float          # s, the coupling step dt: the drive answers for [t_k, t_k + dt]


def band_state(outputs: ShellState, step: float) -> BandState:
    """Step 1: the band's state from the shell's outputs at t_k."""
    return BandState(outputs.t, outputs.attachment_displacement, outputs.attachment_velocity, step)


def drive_answer(drive: DriveTrain, voltage_command: float, band: BandState) -> DriveOutput:
    """Step 2: advance the drive over [t_k, t_k + dt]; its ``tension`` is the shell's to hold."""
    return drive.step(band.step, voltage_command, band.displacement, band.velocity)


def advance_shell(shell: Shell, tension: float, step: float) -> None:
    """Step 3: the shell advances [t_k, t_k + dt] holding the drive's tension (N)."""
    shell.set_cable_tension(tension)
    shell.advance(step)
