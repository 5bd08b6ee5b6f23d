"""Steady-state figures of a coupled run, pulse by pulse.

A pulse is one crank revolution (``cycles.pulse_boundaries``); its
contraction phase is the pull half turn, crank angle in [0, pi). Under the
tension protocol the input's pulse phase stands in the crank angle
(``tension.py``): a pulse is one period, its first half the contraction. The
efficiency figures are the shell package's (``cephalopod_sim.shell.efficiency``):
eq. 23's eta with its regularised treatment of W_e's zero crossings, and the
energy ratio (thrust work over elastic energy put in per pulse), evaluated
on each pulse with that pulse's own duration as the period T. Eq. 23 with
the paper's raw ratio (kappa = 0) is reported beside it, to show how much
the treatment of the zero crossings matters for the run.

``speed_drift`` tells whether the speed has settled: the mean speed of the
later half of the pulses minus that of the earlier half.

Cost of transport: mean electrical power / (vehicle mass * g * mean speed),
dimensionless; negative when the vehicle swims backwards on average. It
and the electrical power are NaN under the tension protocol (no motor).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from cephalopod_sim.shell.efficiency import cycle_summary, pulsation_efficiency
from cephalopod_sim.vehicle import Trace

from .cycles import pulse_boundaries

G = 9.80665  # m/s^2, standard gravity


@dataclass(frozen=True)
class Metrics:
    """Means over the complete pulses of the steady window (SI units)."""

    pulses: int                  # complete pulses averaged
    pulse_rate: float            # 1/s
    mean_speed: float            # m/s, + apex first
    speed_drift: float           # m/s, mean speed of the later half of the pulses minus the earlier half
    contraction_volume: float    # m^3 per pulse, max U - min U
    electrical_power: float      # W, mean voltage * current
    thrust_power: float          # W, thrust work per pulse / pulse duration (mean W_t)
    elastic_power: float         # W, elastic energy put in per pulse (integral of max(W_e, 0)) / duration
    eta: float                   # eq. 23, mean over the pulses
    eta_spread: float            # standard deviation of eq. 23's eta between pulses
    eta_raw: float               # eq. 23 with the paper's raw ratio W_t / W_e (kappa = 0), mean over the pulses
    eta_energy: float            # energy ratio, mean over the pulses
    we_crossings: float          # sign changes of W_e per pulse (mean), regularised in eta
    cost_of_transport: float     # 1


def steady_metrics(trace: Trace, settle_time: float, vehicle_mass: float, kappa: float = 0.05) -> Metrics:
    """Metrics over the complete pulses after ``settle_time``; raises cycles.NoSteadyPulses if none."""
    b = pulse_boundaries(trace, settle_time)
    contraction = trace.crank_angle < math.pi
    kinematics, efficiency, raw, periods = [], [], [], []
    for i0, i1 in pairwise(b):
        s = slice(i0, i1 + 1)
        t, period = trace.t[s], float(trace.t[i1] - trace.t[i0])
        kinematics += cycle_summary(t, trace.volume[s], trace.velocity[s], period, t[0])
        efficiency += pulsation_efficiency(t, trace.thrust_power[s], trace.elastic_power[s],
                                           contraction[s], period, t[0], kappa)
        raw += pulsation_efficiency(t, trace.thrust_power[s], trace.elastic_power[s],
                                    contraction[s], period, t[0], 0.0)
        periods.append(period)
    if not len(kinematics) == len(efficiency) == len(periods):
        raise RuntimeError("the efficiency helpers did not see exactly one cycle per pulse")
    span = float(np.sum(periods))
    s = slice(b[0], b[-1] + 1)
    speed = float((trace.position[b[-1]] - trace.position[b[0]]) / span)
    electrical = float(np.trapezoid(trace.electrical_power[s], trace.t[s]) / span)
    eta = np.array([e.eta for e in efficiency])
    return Metrics(
        pulses=len(periods),
        pulse_rate=len(periods) / span,
        mean_speed=speed,
        speed_drift=_drift([k.mean_speed for k in kinematics]),
        contraction_volume=float(np.mean([k.contraction_volume for k in kinematics])),
        electrical_power=electrical,
        thrust_power=float(sum(e.thrust_work for e in efficiency) / span),
        elastic_power=float(sum(e.elastic_input for e in efficiency) / span),
        eta=float(eta.mean()),
        eta_spread=float(eta.std()),
        eta_raw=float(np.mean([e.eta for e in raw])),
        eta_energy=float(np.mean([e.eta_energy for e in efficiency])),
        we_crossings=float(np.mean([e.crossings for e in efficiency])),
        cost_of_transport=electrical / (vehicle_mass * G * speed) if speed != 0.0 else math.inf,
    )


def _drift(per_pulse: list[float]) -> float:
    """Mean of the later half minus mean of the earlier half (the middle pulse of an odd count left out)."""
    half = len(per_pulse) // 2
    if half == 0:
        return math.nan
    return float(np.mean(per_pulse[-half:]) - np.mean(per_pulse[:half]))
