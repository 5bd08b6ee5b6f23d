"""Uncertainty and identifiability from the Jacobian at the optimum (docs/IDENTIFY.md, eq. I6-I8).

Linearised about the optimum, the covariance of the scaled parameters is
s^2 (J^T J)^-1 with s^2 = |r|^2 / (m - n). It is formed from the singular
value decomposition J = U S V^T: a singular value below ``rcond`` times the
largest is a flat direction (the data do not constrain that combination of
parameters), and every parameter with a share of more than 10 % of its
squared weight in flat directions gets an infinite uncertainty. A parameter
is identified when it lies in no flat direction and its 1-sd uncertainty is
at most ``max_relative_sd`` of its value; pairs with |rho| above
``strong_correlation`` are reported as trade-offs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FLAT_SHARE = 0.1  # share of a parameter's squared weight in flat directions that makes it unidentified


@dataclass
class Identifiability:
    """Per parameter: value, 1-sd uncertainty, flags; and the correlation matrix."""

    names: list[str]
    values: np.ndarray  # SI
    sd: np.ndarray  # SI, 1 standard deviation (inf in a flat direction)
    correlation: np.ndarray  # n x n (nan where undefined)
    singular_values: np.ndarray  # of the scaled Jacobian, descending
    flat: list[list[tuple[str, float]]]  # per flat direction: (name, component) of its main parameters
    identified: list[bool]
    flags: list[str]  # why not identified / trade-offs ("" when none)
    sigma: float  # s, residual standard deviation (eq. I6)
    dof: int  # m - n, residual degrees of freedom (s means little when they are few)

    @property
    def relative_sd(self) -> np.ndarray:
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.abs(self.sd / self.values)


def analyse(
    names: list[str],
    values: np.ndarray,
    scales: np.ndarray,
    jac: np.ndarray,
    residuals: np.ndarray,
    rcond: float = 1e-3,
    max_relative_sd: float = 0.1,
    strong_correlation: float = 0.9,
) -> Identifiability:
    """Identifiability of the parameters whose scaled Jacobian (p = value / scale) is ``jac``."""
    m, n = jac.shape
    sigma = math.sqrt(float(residuals @ residuals) / max(m - n, 1))
    _, s, vt = np.linalg.svd(jac, full_matrices=False)
    good = s > rcond * s[0] if s[0] > 0 else np.zeros(n, bool)
    v = vt.T
    cov = sigma**2 * (v[:, good] / s[good] ** 2) @ v[:, good].T
    in_flat = np.sum(v[:, ~good] ** 2, axis=1) > FLAT_SHARE
    sd_scaled = np.where(in_flat, np.inf, np.sqrt(np.clip(np.diag(cov), 0.0, None)))
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.sqrt(np.diag(cov))
        correlation = cov / np.outer(d, d)
    correlation[in_flat, :] = np.nan
    correlation[:, in_flat] = np.nan
    flat = [
        [(names[j], float(v[j, k])) for j in np.argsort(-np.abs(v[:, k])) if abs(v[j, k]) > 0.3]
        for k in np.flatnonzero(~good)
    ]
    sd = sd_scaled * scales
    rel = np.abs(sd / values) if np.all(values != 0) else sd_scaled
    identified, flags = [], []
    for j in range(len(names)):
        notes = []
        if in_flat[j]:
            notes.append("flat direction: the data do not constrain it")
        elif rel[j] > max_relative_sd:
            notes.append(f"uncertainty {100 * rel[j]:.0f} % > {100 * max_relative_sd:.0f} %")
        for i, other in enumerate(names):
            if i != j and abs(correlation[j, i]) > strong_correlation:
                notes.append(f"trades against {other} (rho = {correlation[j, i]:+.2f})")
        identified.append(not in_flat[j] and bool(rel[j] <= max_relative_sd))
        flags.append("; ".join(notes))
    return Identifiability(
        names, np.asarray(values, float), sd, correlation, s, flat, identified, flags, sigma, m - n
    )


@dataclass
class Verdict:
    """Does the model explain the recordings at the fit, and which parameters sit on a bound."""

    explained: bool
    reasons: list[str]  # per recording the model does not explain: why
    at_bound: list[str]  # per parameter at a bound: which

    @property
    def summary(self) -> str:
        if not self.explained:
            return "the model does not explain the data: " + "; ".join(self.reasons)
        if self.at_bound:
            return "explained, but " + "; ".join(self.at_bound)
        return "the model explains every recording to its noise"


def judge(
    ident: Identifiability,
    lows: np.ndarray,
    highs: np.ndarray,
    recordings: list[tuple[str, float, str]],
    explained_ratio: float,
    near_bound: float,
) -> Verdict:
    """Apply the verdict to ``ident`` in place: no confident uncertainty where the model fails, bounds flagged.

    ``recordings``: (name, RMS over its noise, failure) per fitted recording.
    Where a recording's RMS exceeds ``explained_ratio`` times its noise, or
    the model fails on it, no parameter is identified and none gets a finite
    uncertainty. A parameter within ``near_bound`` of its bounds' span from
    a bound is not identified.
    """
    reasons = []
    for name, ratio, failure in recordings:
        if failure:
            reasons.append(f"recording {name}: the model fails ({failure})")
        elif not ratio <= explained_ratio:
            reasons.append(f"recording {name}: residual RMS {ratio:.1f} x its noise (> {explained_ratio:g})")
    at_bound = []
    for j, name in enumerate(ident.names):
        span = highs[j] - lows[j]
        for bound, label in ((lows[j], "lower"), (highs[j], "upper")):
            if np.isfinite(span) and abs(ident.values[j] - bound) <= near_bound * span:
                note = f"at its {label} bound {bound:g}"
                at_bound.append(f"{name} {note}")
                ident.identified[j] = False
                ident.flags[j] = "; ".join(x for x in (note, ident.flags[j]) if x)
    if reasons:
        ident.sd[:] = np.inf
        ident.correlation[:] = np.nan
        for j in range(len(ident.names)):
            ident.identified[j] = False
            ident.flags[j] = "; ".join(x for x in ("the model does not explain the data", ident.flags[j]) if x)
    return Verdict(not reasons, reasons, at_bound)
