"""The slot tables of the kernels' flat vectors: parameters P, global quantities G, diagnostics D.

Each layout is generated from one table (layout.py); the kernels index by name (``P.CF``,
``D.thrust``). ``PARAMETER_SOURCES`` names the ShellParams field (dotted YAML path) that a slot
copies; the slots without one are derived in ``ShellModel._setup`` or are inputs set at run time.
"""
from __future__ import annotations

from .layout import layout
from .outputs import SCALAR_NAMES

PARAMETER_SOURCES: dict[str, str | None] = {
    "C": None,             # E h / (1 - nu^2), membrane stiffness per 2 (eq. 11)
    "CV": None,            # 3 upsilon h / (1 - nu^2), its Kelvin-Voigt counterpart
    "NU": "material.poisson_ratio",
    "J": None,             # h^2 / 3, bending-to-membrane ratio
    "G2H": None,           # 2 h G, transverse shear stiffness
    "V2H": None,           # 2 h upsilon, transverse shear viscosity
    "HOOP": None,          # 1: Biot hoop strain, 0: Green (the paper's)
    "RHOW": "fluid.water_density",
    "CD": "fluid.drag_coefficient",
    "CF": "fluid.nozzle_loss_coefficient",
    "AN": "fluid.nozzle_area",
    "REFILL": "fluid.refill_thrust_share",
    "RLAM": "fluid.nozzle_laminar_resistance",
    "MODE": None,          # 1: stroke mode, 0: tension mode
    "KCAB": "actuation.cable_stiffness",
    "TENSION": None,       # input: bundle tension (N)
    "STROKE": None,        # input: cable stroke (m)
    "FAXIAL": None,        # input: external axial force (N)
    "FAM": "boundary.fa_minus",
    "FBM": "boundary.fb_minus",
    "LM": "boundary.l_minus",
    "FAP": "boundary.fa_plus",
    "FBP": "boundary.fb_plus",
    "LP": "boundary.l_plus",
    "B": "fluid.added_mass_coefficient",
    "MSHELL": None,        # mass of the discretised shell (kg)
}
P = layout("P", PARAMETER_SOURCES)
# global (non-local) quantities: inner volume and its rate, swimming speed V, mantle and reference areas
G = layout("G", ("U", "UDOT", "V", "AM", "AREF"))
# diagnostics: every scalar output (outputs.py) and the powers the integrator turns into work
D = layout("D", SCALAR_NAMES + ("cable_power", "axial_power"))
# the integrator's state (integrator.py, ``integrate``): time, step, the position and energy integrals
# (the method with A = 0 on the stage values), the Jacobian's age and counters, h of the factorised W
ST = layout("ST", ("t", "h", "position", "since_jacobian", "need_jacobian", "accepted", "rejected",
                   "jacobians", "dissipated_energy", "cable_work", "axial_load_work", "h_factored"))
# the integrator's tolerances and divergence bounds (from NumericsParams)
TOL = layout("TOL", ("rtol", "atol_position", "atol_angle", "atol_velocity", "atol_rate", "max_step",
                     "min_step", "jacobian_every", "max_speed", "min_radius"))
