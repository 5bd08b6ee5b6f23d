"""Energetics over recorded traces: eq. 22/23 pulsation efficiency, an energy ratio, per-cycle summaries.

Pure functions over sampled traces (time, W_t, W_e, U, V, phase); no model state.

Zero crossings of W_e (eq. 22). epsilon = W_t / W_e has a pole wherever the
elastic power changes sign, which the ringing mantle does many times per
cycle (docs/MODEL.md, D6). The treatment used here is a Tikhonov-regularised
ratio

    epsilon_delta = W_t W_e / (W_e^2 + delta^2),   delta = kappa * max |W_e| over the cycle,

which equals W_t / W_e wherever |W_e| >> delta, stays bounded by
|W_t| / (2 delta) near a crossing, and tends to the principal value of the
integral of W_t/W_e as kappa -> 0 for a simple crossing (the odd pole
cancels). kappa = 0.05 by default; ``crossings`` reports how many sign
changes were regularised so that a reader can judge eq. 23's figure.

Robust alternative: the per-cycle energy ratio

    eta_E = integral over the cycle of W_t dt / integral over the cycle of max(W_e, 0) dt,

the net thrust work per cycle over the elastic energy put into the mantle
in that cycle (both integrals of bounded signals: no poles).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def _trapz(y: np.ndarray, t: np.ndarray) -> float:
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t))) if len(t) > 1 else 0.0


def regularised_ratio(W_t: np.ndarray, W_e: np.ndarray, delta: float) -> np.ndarray:
    """epsilon_delta = W_t W_e / (W_e^2 + delta^2): eq. 22 with the zero-crossing treatment."""
    W_t, W_e = np.asarray(W_t, float), np.asarray(W_e, float)
    if delta == 0.0:
        with np.errstate(divide="ignore", invalid="ignore"):
            return W_t / W_e
    return W_t * W_e / (W_e * W_e + delta * delta)


def cycle_windows(t: np.ndarray, period: float, t_start: float = 0.0) -> list[tuple[int, float, float]]:
    """(index, start, end) of every complete cycle [t_start + kT, t_start + (k+1)T] inside the trace."""
    if period <= 0.0:
        raise ValueError(f"period: {period!r}; must be > 0 s")
    t = np.asarray(t, float)
    k0 = int(np.ceil((t[0] - t_start) / period - 1e-9))
    out = []
    k = max(k0, 0)
    while t_start + (k + 1) * period <= t[-1] + 1e-9 * period:
        out.append((k, t_start + k * period, t_start + (k + 1) * period))
        k += 1
    return out


def _window(t: np.ndarray, a: float, b: float) -> np.ndarray:
    return (t >= a - 1e-12) & (t <= b + 1e-12)


@dataclass
class CycleEfficiency:
    """Efficiency figures of one pulsation cycle."""

    index: int
    t_start: float
    eta: float            # eq. 23 with the regularised epsilon
    eta_energy: float     # energy ratio (robust alternative)
    thrust_work: float    # J, integral of W_t over the cycle
    elastic_input: float  # J, integral of max(W_e, 0) over the cycle
    crossings: int        # sign changes of W_e in the cycle


def pulsation_efficiency(t, W_t, W_e, contraction, period: float, t_start: float = 0.0,
                         kappa: float = 0.05) -> list[CycleEfficiency]:
    """Eq. 23 per complete cycle, eta = (int_contraction eps dt - int_relaxation eps dt) / T, and eta_E.

    ``contraction`` is a boolean trace, True during the contraction phase
    (e.g. the cable pull half turn). ``kappa`` sets the regularisation of
    W_e's zero crossings (module docstring); kappa = 0 is the paper's raw ratio.
    """
    t, W_t, W_e = (np.asarray(x, float) for x in (t, W_t, W_e))
    phase = np.asarray(contraction, bool)
    if not (len(t) == len(W_t) == len(W_e) == len(phase)):
        raise ValueError("t, W_t, W_e and contraction must have the same length")
    if kappa < 0.0:
        raise ValueError(f"kappa: {kappa!r}; must be >= 0")
    result = []
    for k, a, b in cycle_windows(t, period, t_start):
        m = _window(t, a, b)
        tc, wt, we, ph = t[m], W_t[m], W_e[m], phase[m]
        delta = kappa * float(np.max(np.abs(we))) if len(we) else 0.0
        eps = regularised_ratio(wt, we, delta)
        signed = np.where(ph, eps, -eps)
        eta = _trapz(signed, tc) / period
        work = _trapz(wt, tc)
        stored = _trapz(np.maximum(we, 0.0), tc)
        crossings = int(np.count_nonzero(np.diff(np.sign(we[we != 0.0])) != 0))
        result.append(CycleEfficiency(k, a, eta, work / stored if stored > 0.0 else float("nan"),
                                      work, stored, crossings))
    return result


@dataclass
class CycleSummary:
    """Kinematics of one pulsation cycle."""

    index: int
    t_start: float
    contraction_volume: float  # m^3, max U - min U over the cycle
    mean_speed: float          # m/s, time average of V over the cycle
    min_volume: float          # m^3


def cycle_summary(t, U, V, period: float, t_start: float = 0.0) -> list[CycleSummary]:
    """Contraction volume per pulse (max U - min U) and mean speed, per complete cycle."""
    t, U, V = (np.asarray(x, float) for x in (t, U, V))
    out = []
    for k, a, b in cycle_windows(t, period, t_start):
        m = _window(t, a, b)
        out.append(CycleSummary(k, a, float(U[m].max() - U[m].min()), _trapz(V[m], t[m]) / period,
                                float(U[m].min())))
    return out


@dataclass
class SteadySummary:
    """Means over the last cycles of a run (the steady regime)."""

    cycles: int
    contraction_volume: float  # m^3
    mean_speed: float          # m/s
    eta: float
    eta_energy: float


def steady_summary(t, U, V, W_t, W_e, contraction, period: float, t_start: float = 0.0,
                   last: int = 3, kappa: float = 0.05) -> SteadySummary:
    """Averages of ``cycle_summary`` and ``pulsation_efficiency`` over the last ``last`` complete cycles."""
    kin = cycle_summary(t, U, V, period, t_start)[-last:]
    eff = pulsation_efficiency(t, W_t, W_e, contraction, period, t_start, kappa)[-last:]
    if not kin:
        raise ValueError("the trace holds no complete cycle")
    return SteadySummary(len(kin), float(np.mean([c.contraction_volume for c in kin])),
                         float(np.mean([c.mean_speed for c in kin])),
                         float(np.mean([e.eta for e in eff])), float(np.mean([e.eta_energy for e in eff])))
