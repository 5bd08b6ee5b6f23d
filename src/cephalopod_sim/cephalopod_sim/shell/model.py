"""ShellModel: the discretised shell with its loads, stepped by the Rosenbrock-W integrator."""
from __future__ import annotations

import math
import time
from collections.abc import Sequence
from operator import attrgetter
from typing import Any

import numba
import numpy as np

from cephalopod_common.parameters import ParameterError

from . import integrator as integ
from . import kernels as k
from .errors import ShellDivergenceError
from .formation import uniform_formation_number
from .geometry import Grid, build_grid
from .outputs import SCALAR_NAMES, ShellOutputs
from .params import MaterialParams, ShellParams
from .slots import PARAMETER_SOURCES, ST, TH, TOL, D, G, P, R, Z

_STATUS_FIELD = {
    integ.NAN: ("nan", "a state component became NaN or infinite"),
    integ.AXIS: ("r", "a node reached the symmetry axis (r below numerics.min_radius_fraction * max r0)"),
    integ.SPEED: ("velocity", "a nodal speed exceeded numerics.max_speed"),
    integ.UNDERFLOW: ("step size", "the error-controlled step fell below numerics.min_step"),
    integ.VOLUME: ("volume", "the inner volume became non-positive"),
}


def nodal_masses(material: MaterialParams, grid: Grid) -> np.ndarray:
    """Each node's lumped share of the silicone shell's mass, 2 rho h 2 pi r0 w (kg), without the added mass."""
    area = 2.0 * math.pi * grid.r0 * grid.wnode
    return 2.0 * material.density * material.half_thickness * area


def shell_mass(params: ShellParams, n_nodes: int) -> float:
    """The mass of the shell discretised at ``n_nodes`` (kg), as ``ShellModel.shell_mass``, without building one."""
    return float(nodal_masses(params.material, build_grid(params.geometry, n_nodes)).sum())


class ShellModel:
    """The mantle as an axisymmetric Cosserat shell (paper eq. 20) with fluid and cable loads.

    ``set_cable_tension`` holds F until the next call (zero-order hold);
    ``set_tension_ramp`` makes it run linearly through knots (first-order hold);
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
        self._advance = entry_point(integ.integrate_and_fill, self._q, self._v, self._state, 0.0, self._P,
                                     self._mesh_fields, self._tol, self._ws_fields, self._qn, self._vn, self._an)
        self._fill_outputs = entry_point(k.fill_outputs, self._qn, self._vn, self._P, self._mesh_fields,
                                          self._G, self._an, self._D, self._state)

    # --- construction -------------------------------------------------------------------
    def _setup(self) -> None:
        p, g = self.params, self.grid
        m, f, a, nm = p.material, p.fluid, p.actuation, p.numerics
        Pv = np.zeros(len(P))
        for name, source in PARAMETER_SOURCES.items():
            Pv[getattr(P, name)] = float(attrgetter(source)(p))
        Pv[P.C] = m.young_modulus * m.half_thickness / (1.0 - m.poisson_ratio ** 2)
        Pv[P.CV] = 3.0 * m.shear_viscosity * m.half_thickness / (1.0 - m.poisson_ratio ** 2)
        Pv[P.J] = m.half_thickness ** 2 / 3.0
        G_shear = m.young_modulus / (2.0 * (1.0 + m.poisson_ratio))
        Pv[P.SHEAR_STIFFNESS] = 2.0 * m.half_thickness * G_shear
        Pv[P.SHEAR_DAMPING] = 2.0 * m.half_thickness * m.shear_viscosity
        Pv[P.HOOP] = 1.0 if m.hoop_strain == "biot" else 0.0
        Pv[P.MODE] = 1.0 if a.mode == "stroke" else 0.0
        shell_mass = nodal_masses(m, g)
        Pv[P.SHELL_MASS] = float(shell_mass.sum())
        shape = f.model == "shape"
        Pv[P.SHAPE] = 1.0 if shape else 0.0
        Pv[P.REST_MASS] = p.vehicle.mass - Pv[P.SHELL_MASS]
        if shape and Pv[P.REST_MASS] < 0.0:
            raise ParameterError("vehicle.mass", f"{p.vehicle.mass!r} kg is below the shell's own mass "
                                 f"{Pv[P.SHELL_MASS]:.4g} kg (the shape model counts the rest of the vehicle)")
        Pv[P.REST_VOLUME] = g.volume0
        Pv[P.JET_DIAMETER] = 2.0 * math.sqrt(f.jet_exit_area / math.pi)
        Pv[P.FORMATION_NUMBER] = uniform_formation_number(f.formation_energy)
        self._P = Pv
        # lumped masses: translation with the added mass (eq. 17, 20), rotation 2 rho h J (docs/MODEL.md, D1)
        minv = np.empty((g.n, 3))
        minv[:, R] = 1.0 / ((1.0 + f.added_mass_coefficient) * shell_mass)
        minv[:, Z] = 1.0 / shell_mass if shape else minv[:, R]   # shape: the axial mass is added per call
        minv[:, TH] = 1.0 / (shell_mass * Pv[P.J])
        self._mesh = k.Mesh(g.r0, g.r0e, g.lam0, g.bet0, g.mu0, g.sin0, g.band, minv, np.zeros((2, g.n - 1)),
                            np.zeros(g.n), g.dX)
        self._mesh_fields = tuple(self._mesh)     # the kernels' faster argument (kernels.Mesh)
        tol = {name: float(getattr(nm, name)) for name in TOL._fields if name != "min_radius"}
        tol["min_radius"] = nm.min_radius_fraction * float(g.r0.max())
        self._tol = np.array([tol[name] for name in TOL._fields])
        ws = integ.Workspace.allocate(g.n, len(G), len(D))
        self._ws_fields = tuple(ws)
        self._ramp = ws.ramp
        self._a, self._G, self._D = np.zeros(3 * g.n), ws.Gv, ws.Dv
        self._an = self._a.reshape(g.n, 3)
        self._q, self._v, self._state = np.empty(3 * g.n), np.zeros(3 * g.n), np.zeros(len(ST))
        self._qn, self._vn = self._q.reshape(-1, 3), self._v.reshape(-1, 3)   # (N, 3) views: columns R, Z, TH
        self._filled = False      # whether D holds the outputs at the present state and inputs
        self._scalars = self._D[:len(SCALAR_NAMES)]   # the outputs' slots of D (a view)

    @property
    def shell_mass(self) -> float:
        """Mass of the discretised silicone shell (kg), without the added mass."""
        return float(self._P[P.SHELL_MASS])

    @property
    def t(self) -> float:
        return float(self._state[ST.t])

    @property
    def statistics(self) -> dict[str, int]:
        """Integrator counters since the last reset."""
        st = self._state
        return {"accepted": int(st[ST.accepted]), "rejected": int(st[ST.rejected]),
                "jacobians": int(st[ST.jacobians])}

    def reset(self) -> None:
        """Back to the unstrained state at rest, t = 0, zero tension and stroke (in the model's own buffers,
        which keep their identity for its life: a compiled loop may hold them)."""
        g = self.grid
        self._qn[:, R], self._qn[:, Z], self._qn[:, TH] = g.r0, g.z0, g.th0
        self._v[:] = 0.0
        self._filled = False
        self._P[P.TENSION] = 0.0
        self._P[P.STROKE] = 0.0
        self._P[P.AXIAL_FORCE] = 0.0
        self._state[:] = 0.0
        self._state[ST.h] = min(1e-4, self.params.numerics.max_step)
        self._state[ST.need_jacobian] = 1.0

    # --- inputs -------------------------------------------------------------------------
    def set_cable_tension(self, F: float) -> None:
        """Total bundle tension F >= 0 (N), spread over the band as eq. 19's inward pressure.

        Used in ``actuation.mode: tension``; in mode ``stroke`` the tension is the cable's
        reaction to the stroke and this input is not used.
        """
        F = float(F)
        if not math.isfinite(F) or F < 0.0:
            raise ParameterError("cable_tension", f"{F!r}; a finite tension >= 0 N")
        self._P[P.TENSION] = F
        self._state[ST.ramp_knots] = 0.0
        self._filled = False

    def set_tension_ramp(self, tensions: Sequence[float], step: float) -> None:
        """From now on the bundle tension runs linearly from its present value to tensions[j] at
        t + (j + 1) step (N, s), and stays at the last one after t + len(tensions) step.

        The integrator's steps are not cut at the knots: each stage takes the tension at its time
        (integrator.py). Up to ``integrator.MAX_RAMP_KNOTS`` knots, each finite and >= 0 N.
        """
        values = np.asarray(tensions, dtype=float)
        if not 1 <= values.size <= integ.MAX_RAMP_KNOTS:
            raise ParameterError("cable_tension", f"{values.size} knots; 1 to {integ.MAX_RAMP_KNOTS}")
        if not (np.all(np.isfinite(values)) and np.all(values >= 0.0)):
            raise ParameterError("cable_tension", f"{values.tolist()!r}; finite tensions >= 0 N")
        if not (math.isfinite(step) and step > 0.0):
            raise ParameterError("step", f"{step!r}; a finite knot spacing > 0 s")
        self._ramp[0] = self._P[P.TENSION]
        self._ramp[1:values.size + 1] = values
        self._state[ST.ramp_start], self._state[ST.ramp_step] = self.t, step
        self._state[ST.ramp_knots] = values.size
        self._filled = False

    def set_cable_stroke(self, stroke: float) -> None:
        """Cable stroke (m, inward) in ``actuation.mode: stroke``: the cables go taut beyond it."""
        s = float(stroke)
        if not math.isfinite(s) or s < 0.0:
            raise ParameterError("cable_stroke", f"{s!r}; a finite stroke >= 0 m")
        self._P[P.STROKE] = s
        self._filled = False

    def set_axial_force(self, F: float) -> None:
        """An extra axial force (N, +z forward) spread like the fluid loads (a tow line, a tether)."""
        F = float(F)
        if not math.isfinite(F):
            raise ParameterError("axial_force", f"{F!r}; a finite force in N")
        self._P[P.AXIAL_FORCE] = F
        self._filled = False

    # --- stepping -----------------------------------------------------------------------
    def advance(self, dt: float) -> None:
        """Integrate over [t, t + dt] with error control; raise ShellDivergenceError on divergence."""
        if not dt >= 0.0 or not math.isfinite(dt):
            raise ParameterError("dt", f"{dt!r}; a finite step >= 0 s")
        if dt == 0.0:
            return
        self._filled = False
        status = self._advance(self._q, self._v, self._state, self.t + dt, self._P, self._mesh_fields,
                               self._tol, self._ws_fields, self._qn, self._vn, self._an)
        if status != integ.OK:   # (q, v, t) hold the last good state; the failed step is not taken
            raise self.divergence(status)
        self._filled = True       # D holds the outputs at the new state (integrate_and_fill)

    def divergence(self, status: int) -> ShellDivergenceError:
        """The error for a non-OK status of ``integrator.integrate`` (the model at its last good state)."""
        field, text = _STATUS_FIELD[status]
        return ShellDivergenceError(self.t, field, text + f" in the step from t = {self.t:.6f} s")

    def kernel_arguments(self) -> tuple[Any, ...]:
        """What a compiled loop that steps this model in place passes the kernels (vehicle.py):
        (q, v, state, P, mesh, tol, workspace) as ``integrator.integrate`` takes them, then the nodal
        views (q, v, a) and the G, D vectors as ``kernels.fill_outputs`` takes them. The next
        ``outputs()`` computes them afresh."""
        self._filled = False
        return (self._q, self._v, self._state, self._P, self._mesh_fields, self._tol, self._ws_fields,
                self._qn, self._vn, self._an, self._G, self._D)

    @property
    def outputs_filled(self) -> bool:
        """Whether the D vector holds the outputs at the present state and inputs (read it before
        ``kernel_arguments``: a compiled loop may then skip filling it afresh)."""
        return self._filled

    def filled_by_kernel(self, filled: bool = True) -> None:
        """Whether a compiled loop that stepped this model ended with ``kernels.fill_outputs`` at its present
        state (``False``: it stopped on a divergence, so the outputs are computed afresh)."""
        self._filled = filled

    # --- outputs ------------------------------------------------------------------------
    def evaluate(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(accelerations, global quantities G, diagnostics D) at the current state (views of buffers)."""
        k.rhs(self._qn, self._vn, self._P, self._mesh, self._G, k.FULL, self._an, self._D)
        return self._a, self._G, self._D

    def outputs(self) -> ShellOutputs:
        """ShellOutputs at model.t: every scalar of outputs.SCALAR_OUTPUTS, and the profile."""
        if not self._filled:
            self._fill_outputs(self._qn, self._vn, self._P, self._mesh_fields, self._G, self._an, self._D,
                               self._state)
            self._filled = True
        return ShellOutputs(*self._scalars.tolist(), self._q[0::3].copy(), self._q[1::3].copy())

    # --- state access (tests, studies) ---------------------------------------------------
    @property
    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """Copies of (q, v): per node (r, z, theta) and their rates, interleaved."""
        return self._q.copy(), self._v.copy()

    def set_state(self, q: np.ndarray, v: np.ndarray) -> None:
        """Replace the state (same layout as ``state``); the Jacobian is refreshed."""
        if q.shape != self._q.shape or v.shape != self._v.shape:
            raise ParameterError("state", f"arrays of shape {self._q.shape}")
        self._q[:], self._v[:] = q, v
        self._filled = False
        self._state[ST.need_jacobian] = 1.0
        self._state[ST.h_factored] = -1.0


def entry_point(kernel: Any, *args: Any) -> Any:
    """The compiled entry point of ``kernel`` for the types of ``args``, compiled (or loaded from numba's
    cache) now; a call to it skips numba's type dispatch, some microseconds a call. Every later call
    must pass arguments of these types: the model's own buffers, which keep their types."""
    signature = tuple(numba.typeof(arg) for arg in args)
    kernel.compile(signature)
    return kernel.overloads[signature].entry_point


def compile_kernels(params: ShellParams | None = None, n_nodes: int | None = None) -> float:
    """Compile every kernel a ShellModel runs, or load it from numba's on-disk cache; the wall seconds it took."""
    start = time.monotonic()
    model = ShellModel(params or ShellParams(), n_nodes)
    model.advance(1e-3)
    model.outputs()
    return time.monotonic() - start
