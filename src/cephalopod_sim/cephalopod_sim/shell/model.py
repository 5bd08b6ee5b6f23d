"""ShellModel: the discretised shell with its loads, stepped by the Rosenbrock-W integrator."""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from . import integrator as integ
from . import kernels as k
from .errors import ParameterError, ShellDivergenceError
from .geometry import Grid, build_grid
from .params import ShellParams

_STATUS_FIELD = {
    integ.NAN: ("nan", "a state component became NaN or infinite"),
    integ.AXIS: ("r", "a node reached the symmetry axis (r below numerics.min_radius_fraction * max r0)"),
    integ.SPEED: ("velocity", "a nodal speed exceeded numerics.max_speed"),
    integ.UNDERFLOW: ("step size", "the error-controlled step fell below numerics.min_step"),
    integ.VOLUME: ("volume", "the inner volume became non-positive"),
}


@dataclass
class ShellOutputs:
    """Per-step outputs (SI). Signs: +z forward (apex first); forces along +z."""

    t: float                        # s
    volume: float                   # m^3, inner volume U
    volume_rate: float              # m^3/s, U_dot
    velocity: float                 # m/s, swimming velocity V (area-weighted z_dot)
    position: float                 # m, integral of V
    thrust: float                   # N, eq. 18 (with the refill share)
    drag: float                     # N, eq. 16
    added_mass_force: float         # N, -B rho U_m V_dot (eq. 17, summed)
    thrust_power: float             # W, W_t = thrust * V (sec. 7)
    elastic_power: float            # W, W_e = d/dt of the elastic energy (sec. 7)
    cable_tension: float            # N, total bundle tension acting
    attachment_displacement: float  # m, mean over the band of r0 - r (inward positive)
    attachment_velocity: float      # m/s, its rate
    r: np.ndarray                   # m, node radii
    z: np.ndarray                   # m, node altitudes
    elastic_energy: float = 0.0     # J
    kinetic_energy: float = 0.0     # J (with the added mass)
    dissipation: float = 0.0        # W, viscous power (>= 0)
    dissipated_energy: float = 0.0  # J, integral of the viscous power since reset
    cable_work: float = 0.0         # J, work of the cable load since reset
    axial_load_work: float = 0.0    # J, work of thrust, drag and the external axial force since reset


class ShellModel:
    """The mantle as an axisymmetric Cosserat shell (paper eq. 20) with fluid and cable loads.

    ``set_cable_tension`` holds F until the next call (zero-order hold);
    ``advance(dt)`` integrates with error control and raises
    ``ShellDivergenceError`` on divergence. In ``actuation.mode: stroke``
    ``set_cable_stroke`` sets the cable stroke instead and the tension is
    the unilateral cable spring's reaction.
    """

    def __init__(self, params: ShellParams, n_nodes: int | None = None) -> None:
        if n_nodes is not None:
            params = params.replace(numerics={"n_nodes": n_nodes})   # validated as the YAML's
        self.params = params
        self.grid: Grid = build_grid(params.geometry, params.numerics.n_nodes)
        self._setup()
        self.reset()

    # --- construction -------------------------------------------------------------------
    def _setup(self) -> None:
        p, g = self.params, self.grid
        m, f, a, b, nm = p.material, p.fluid, p.actuation, p.boundary, p.numerics
        P = np.zeros(k.N_P)
        P[k.P_C] = m.young_modulus * m.half_thickness / (1.0 - m.poisson_ratio ** 2)
        P[k.P_CV] = 3.0 * m.shear_viscosity * m.half_thickness / (1.0 - m.poisson_ratio ** 2)
        P[k.P_NU] = m.poisson_ratio
        P[k.P_J] = m.half_thickness ** 2 / 3.0
        G_shear = m.young_modulus / (2.0 * (1.0 + m.poisson_ratio))
        P[k.P_G2H] = 2.0 * m.half_thickness * G_shear
        P[k.P_V2H] = 2.0 * m.half_thickness * m.shear_viscosity
        P[k.P_HOOP] = 1.0 if m.hoop_strain == "biot" else 0.0
        P[k.P_RHOW], P[k.P_CD], P[k.P_CF] = f.water_density, f.drag_coefficient, f.nozzle_loss_coefficient
        P[k.P_AN], P[k.P_REFILL] = f.nozzle_area, f.refill_thrust_share
        P[k.P_MODE] = 1.0 if a.mode == "stroke" else 0.0
        P[k.P_KCAB] = a.cable_stiffness
        P[k.P_FAM], P[k.P_FBM], P[k.P_LM] = b.fa_minus, b.fb_minus, b.l_minus
        P[k.P_FAP], P[k.P_FBP], P[k.P_LP] = b.fa_plus, b.fb_plus, b.l_plus
        P[k.P_B] = f.added_mass_coefficient
        area = 2.0 * math.pi * g.r0 * g.wnode
        shell_mass = 2.0 * m.density * m.half_thickness * area
        P[k.P_MSHELL] = float(shell_mass.sum())
        self._P = P
        # lumped masses: translation with the added mass (eq. 17, 20), rotation 2 rho h J (docs/MODEL.md, D1)
        minv = np.empty(3 * g.n)
        minv[0::3] = 1.0 / ((1.0 + f.added_mass_coefficient) * shell_mass)
        minv[1::3] = minv[0::3]
        minv[2::3] = 1.0 / (shell_mass * P[k.P_J])
        self._minv = minv
        self._tol = np.array([nm.rtol, nm.atol_position, nm.atol_angle, nm.atol_velocity, nm.atol_rate,
                              nm.max_step, nm.min_step, float(nm.jacobian_every), nm.max_speed,
                              nm.min_radius_fraction * float(g.r0.max())])
        n3 = 3 * g.n
        bw = 2 * integ.HALF_BAND + 1
        self._Kq = np.zeros((n3, bw))
        self._Kv = np.zeros((n3, bw))
        self._S = np.zeros((n3, bw))
        self._work = np.zeros((integ.N_WORK, n3))
        self._a, self._G, self._D = np.zeros(n3), np.zeros(k.N_G), np.zeros(k.N_D)
        self._geo = (g.r0, g.r0e, g.lam0, g.bet0, g.mu0, g.sin0, g.band, self._minv, g.dX)

    @property
    def shell_mass(self) -> float:
        """Mass of the discretised silicone shell (kg), without the added mass."""
        return float(self._P[k.P_MSHELL])

    @property
    def t(self) -> float:
        return float(self._state[0])

    @property
    def statistics(self) -> dict[str, int]:
        """Integrator counters since the last reset."""
        return {"accepted": int(self._state[5]), "rejected": int(self._state[6]),
                "jacobians": int(self._state[7])}

    def reset(self) -> None:
        """Back to the unstrained state at rest, t = 0, zero tension and stroke."""
        g = self.grid
        self._q = np.empty(3 * g.n)
        self._q[0::3], self._q[1::3], self._q[2::3] = g.r0, g.z0, g.th0
        self._v = np.zeros(3 * g.n)
        self._P[k.P_TENSION] = 0.0
        self._P[k.P_STROKE] = 0.0
        self._P[k.P_FAXIAL] = 0.0
        self._state = np.zeros(12)
        self._state[1] = min(1e-4, self.params.numerics.max_step)
        self._state[4] = 1.0

    # --- inputs -------------------------------------------------------------------------
    def set_cable_tension(self, F: float) -> None:
        """Total bundle tension F >= 0 (N), spread over the band as eq. 19's inward pressure.

        Used in ``actuation.mode: tension``; in mode ``stroke`` the tension is the cable's
        reaction to the stroke and this input is not used.
        """
        F = float(F)
        if not math.isfinite(F) or F < 0.0:
            raise ParameterError("cable_tension", f"{F!r}; a finite tension >= 0 N")
        self._P[k.P_TENSION] = F

    def set_cable_stroke(self, stroke: float) -> None:
        """Cable stroke (m, inward) in ``actuation.mode: stroke``: the cables go taut beyond it."""
        s = float(stroke)
        if not math.isfinite(s) or s < 0.0:
            raise ParameterError("cable_stroke", f"{s!r}; a finite stroke >= 0 m")
        self._P[k.P_STROKE] = s

    def set_axial_force(self, F: float) -> None:
        """An extra axial force (N, +z forward) spread like the fluid loads (a tow line, a tether)."""
        F = float(F)
        if not math.isfinite(F):
            raise ParameterError("axial_force", f"{F!r}; a finite force in N")
        self._P[k.P_FAXIAL] = F

    # --- stepping -----------------------------------------------------------------------
    def advance(self, dt: float) -> None:
        """Integrate over [t, t + dt] with error control; raise ShellDivergenceError on divergence."""
        if not dt >= 0.0 or not math.isfinite(dt):
            raise ParameterError("dt", f"{dt!r}; a finite step >= 0 s")
        if dt == 0.0:
            return
        status = integ.integrate(self._q, self._v, self._state, self.t + dt, self._P, *self._geo,
                                 self._Kq, self._Kv, self._S, self._tol, self._work)
        if status != integ.OK:   # (q, v, t) hold the last good state; the failed step is not taken
            field, text = _STATUS_FIELD[status]
            raise ShellDivergenceError(self.t, field, text + f" in the step from t = {self.t:.6f} s")

    # --- outputs ------------------------------------------------------------------------
    def evaluate(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(accelerations, global quantities G, diagnostics D) at the current state (views of buffers)."""
        k.rhs(self._q, self._v, self._P, *self._geo, self._G, False, self._a, self._D)
        return self._a, self._G, self._D

    def outputs(self) -> ShellOutputs:
        """ShellOutputs at model.t."""
        _, G, D = self.evaluate()
        B = self.params.fluid.added_mass_coefficient
        st = self._state
        return ShellOutputs(
            t=float(st[0]), volume=float(G[k.G_U]), volume_rate=float(G[k.G_UDOT]),
            velocity=float(G[k.G_V]), position=float(st[2]), thrust=float(D[k.D_THRUST]),
            drag=float(D[k.D_DRAG]), added_mass_force=float(-B * self._P[k.P_MSHELL] * D[k.D_VDOT]),
            thrust_power=float(D[k.D_THRUST] * G[k.G_V]), elastic_power=float(D[k.D_WE]),
            cable_tension=float(D[k.D_TENSION]), attachment_displacement=float(D[k.D_ATT]),
            attachment_velocity=float(D[k.D_ATTV]), r=self._q[0::3].copy(), z=self._q[1::3].copy(),
            elastic_energy=float(D[k.D_ELASTIC]), kinetic_energy=float(D[k.D_KIN]),
            dissipation=float(D[k.D_DISS]), dissipated_energy=float(st[8]),
            cable_work=float(st[9]), axial_load_work=float(st[10]))

    # --- state access (tests, studies) ---------------------------------------------------
    @property
    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of (q, v): per node (r, z, theta) and their rates, interleaved."""
        return self._q.copy(), self._v.copy()

    def set_state(self, q: np.ndarray, v: np.ndarray) -> None:
        """Replace the state (same layout as ``state``); the Jacobian is refreshed."""
        if q.shape != self._q.shape or v.shape != self._v.shape:
            raise ParameterError("state", f"arrays of shape {self._q.shape}")
        self._q, self._v = np.array(q, dtype=float), np.array(v, dtype=float)
        self._state[4] = 1.0
        self._state[11] = -1.0


def compile_kernels(params: ShellParams | None = None, n_nodes: int | None = None) -> float:
    """Compile every kernel a ShellModel runs, or load it from numba's on-disk cache; the wall seconds it took."""
    start = time.monotonic()
    model = ShellModel(params or ShellParams(), n_nodes)
    model.advance(1e-3)
    model.outputs()
    return time.monotonic() - start
