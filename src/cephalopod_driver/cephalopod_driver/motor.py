"""Brushed DC motor (maxon RE class) with its amplifier's voltage and current limits.

Armature circuit and shaft, with the load torque ``tau_L`` and the extra
inertia ``J_L`` (gearhead, crank) both referred to the motor shaft::

    L di/dt = V - R i - k_e w                               (armature)
    (J + J_L) dw/dt = k_t i - b w - tau_c sgn(w) - tau_L    (shaft)
    d(phi)/dt = w

with k_e = 1 / k_n (k_n the data sheet's speed constant in rad/(s V)). The
no-load current I0 of the data sheet stands for the friction torque at the
no-load speed w0: k_t I0 = tau_c + b w0, split by ``viscous_share``
(b = share k_t I0 / w0, tau_c = (1 - share) k_t I0).

Amplifier: the terminal voltage is the command clamped to the supply,
V = clip(V_cmd, -V_s, V_s); when the armature current would exceed the
current limit I_max, the amplifier holds i = +-I_max (L di/dt = 0) and the
terminal voltage drops to V = R i + k_e w.

Integration: over a step of length dt the voltage, the load torque and the
friction direction are held, and the linear system in (i, w, phi) is
integrated exactly (zero-order-hold matrix exponential), so the electrical
time constant L/R (about 0.1 ms) needs no small step: dt = 1 or 2 ms gives
the analytic step response. Coulomb friction: a shaft at rest stays at rest
while |k_t i - tau_L| <= tau_c, with i the current the step reaches with the
shaft held (the armature settles within a fraction of a step), and friction
never reverses the speed within a step (the speed stops at 0 instead).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from cephalopod_common.parameters import Parameters, param

RPM = 2.0 * math.pi / 60.0  # rad/s per rpm


@dataclass(frozen=True)
class MotorParams(Parameters):
    """Data sheet constants of the brushed DC motor, SI units."""

    terminal_resistance: float = param(2.18, (1e-3, 1e3), "ohm", "terminal resistance R")
    terminal_inductance: float = param(0.238e-3, (1e-7, 1e-1), "H", "terminal inductance L")
    torque_constant: float = param(23.4e-3, (1e-4, 10.0), "N m/A", "torque constant k_t")
    speed_constant: float = param(407.0 * RPM, (1.0, 1e4), "rad/(s V)", "speed constant k_n = 1/k_e")
    rotor_inertia: float = param(10.3e-7, (1e-10, 1e-2), "kg m^2", "rotor inertia J")
    no_load_current: float = param(26.3e-3, (0.0, 10.0), "A", "no-load current I0")
    no_load_speed: float = param(4860.0 * RPM, (1.0, 1e5), "rad/s", "no-load speed w0 at the nominal voltage")
    viscous_share: float = param(0.2, (0.0, 1.0), "", "share of the no-load friction that is viscous")


    @property
    def back_emf_constant(self) -> float:
        """k_e = 1 / k_n (V s/rad)."""
        return 1.0 / self.speed_constant

    @property
    def viscous_friction(self) -> float:
        """b (N m s/rad)."""
        return self.viscous_share * self.torque_constant * self.no_load_current / self.no_load_speed

    @property
    def coulomb_friction(self) -> float:
        """tau_c (N m)."""
        return (1.0 - self.viscous_share) * self.torque_constant * self.no_load_current

    @property
    def electrical_time_constant(self) -> float:
        """tau_e = L / R (s)."""
        return self.terminal_inductance / self.terminal_resistance


@dataclass(frozen=True)
class AmplifierParams(Parameters):
    """Limits of the motor's amplifier (voltage-mode drive with a current limit)."""

    supply_voltage: float = param(12.0, (0.1, 100.0), "V", "supply voltage limit V_s")
    current_limit: float = param(2.0, (1e-3, 100.0), "A", "armature current limit I_max")



@dataclass
class MotorStep:
    """Result of one motor step: the state at its end and what was applied."""

    voltage: float  # terminal voltage at the end of the step (V)
    current: float  # A
    speed: float  # rad/s
    angle_increment: float  # shaft rotation over the step (rad)
    torque: float  # electromagnetic torque k_t i (N m)
    current_limited: bool


class DCMotor:
    """State (i, w) of the motor and its exact zero-order-hold step."""

    def __init__(self, params: MotorParams, amplifier: AmplifierParams) -> None:
        self.params = params
        self.amplifier = amplifier
        self.current = 0.0
        self.speed = 0.0
        self._cache_key: tuple[float, float] | None = None
        self._phi = np.eye(3)
        self._gamma = np.zeros((3, 2))

    def reset(self) -> None:
        """At rest, no current."""
        self.current = 0.0
        self.speed = 0.0

    def set_params(self, params: MotorParams, amplifier: AmplifierParams) -> None:
        """Replace the constants, keeping the state."""
        self.params, self.amplifier = params, amplifier
        self._cache_key = None

    def transition(self, dt: float, inertia: float) -> tuple[np.ndarray, np.ndarray]:
        """Phi, Gamma of x+ = Phi x + Gamma u for x = (i, w, phi), u = (V, tau_ext) (kept for the last dt, inertia)."""
        key = (dt, inertia)
        if key != self._cache_key:
            p = self.params
            lv, r = p.terminal_inductance, p.terminal_resistance
            m = np.zeros((5, 5))
            m[0, 0], m[0, 1], m[0, 3] = -r / lv, -p.back_emf_constant / lv, 1.0 / lv
            m[1, 0], m[1, 1], m[1, 4] = p.torque_constant / inertia, -p.viscous_friction / inertia, 1.0 / inertia
            m[2, 1] = 1.0
            e = expm(m * dt)
            self._phi, self._gamma, self._cache_key = e[:3, :3], e[:3, 3:], key
        return self._phi, self._gamma

    def _stuck_current(self, dt: float, voltage: float) -> float:
        """Armature current at the end of the step with the shaft held at rest."""
        i_inf = voltage / self.params.terminal_resistance
        return i_inf + (self.current - i_inf) * math.exp(-dt / self.params.electrical_time_constant)

    def _friction_direction(self, stuck_current: float, load_torque: float) -> float:
        """sgn(w); at rest, the sign of the net drive torque the step would reach (0: stays stuck)."""
        if self.speed != 0.0:
            return math.copysign(1.0, self.speed)
        net = self.params.torque_constant * stuck_current - load_torque
        return 0.0 if abs(net) <= self.params.coulomb_friction else math.copysign(1.0, net)

    def step(self, dt: float, voltage_command: float, load_torque: float, load_inertia: float) -> MotorStep:
        """Advance by ``dt`` (s) under the command (V), load torque (N m) and extra inertia (kg m^2)."""
        p, amp = self.params, self.amplifier
        voltage = min(max(voltage_command, -amp.supply_voltage), amp.supply_voltage)
        inertia = p.rotor_inertia + load_inertia
        stuck_current = self._stuck_current(dt, voltage) if self.speed == 0.0 else 0.0
        direction = self._friction_direction(stuck_current, load_torque)
        if direction == 0.0:  # stuck: armature only, w = 0
            current, speed, increment = stuck_current, 0.0, 0.0
        else:
            phi, gamma = self.transition(dt, inertia)
            tau_ext = -(load_torque + direction * p.coulomb_friction)
            # x = Phi (i, w, 0) + Gamma (V, tau_ext), written out in the order of the compiled step (kernels.py)
            i0, w0 = self.current, self.speed
            current, speed, increment = (
                float((phi[r, 0] * i0 + phi[r, 1] * w0) + (gamma[r, 0] * voltage + gamma[r, 1] * tau_ext))
                for r in range(3))
        limited = abs(current) > amp.current_limit
        if limited:
            current = math.copysign(amp.current_limit, current)
            speed, increment = self._shaft_at_fixed_current(dt, current, load_torque, direction, inertia)
            voltage = p.terminal_resistance * current + p.back_emf_constant * speed
        if direction != 0.0 and speed * direction < 0.0:
            speed = 0.0  # friction stops the shaft, it does not reverse it
        self.current, self.speed = current, speed
        return MotorStep(voltage, current, speed, increment, p.torque_constant * current, limited)

    def _shaft_at_fixed_current(self, dt: float, current: float, load_torque: float,
                                direction: float, inertia: float) -> tuple[float, float]:
        """Exact shaft step with the current held: J dw/dt = k_t i - b w - tau_c sgn - tau_L."""
        p = self.params
        net = p.torque_constant * current - load_torque
        if direction == 0.0:  # at rest at the start of the step
            if abs(net) <= p.coulomb_friction:
                return 0.0, 0.0
            direction = math.copysign(1.0, net)
        drive = net - direction * p.coulomb_friction
        b = p.viscous_friction
        if b == 0.0:
            accel = drive / inertia
            return self.speed + accel * dt, self.speed * dt + 0.5 * accel * dt * dt
        w_inf = drive / b
        decay = math.exp(-b * dt / inertia)
        speed = w_inf + (self.speed - w_inf) * decay
        return speed, w_inf * dt + (self.speed - w_inf) * inertia / b * (1.0 - decay)
