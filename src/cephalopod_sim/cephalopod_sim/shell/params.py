"""Shell parameters: dataclasses loaded from YAML and validated (SI units throughout).

Every field can be given in the YAML file; missing fields keep the defaults
below, which are the calibrated prototype set of config/prototype.yaml. ``ShellParams.validate`` checks
each value against its valid range and raises ``ParameterError`` naming the
field by its dotted YAML path.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .errors import ParameterError

HOOP_LAWS = ("green", "biot")
ACTUATION_MODES = ("tension", "stroke")
PROFILE_KINDS = ("hemisphere_cylinder", "points")


@dataclass
class GeometryParams:
    """Mantle profile (paper sec. 6.2 / 7.1) and actuation band."""

    kind: str = "hemisphere_cylinder"
    sphere_radius: float = 0.031          # m, R
    cylinder_length: float = 0.092        # m
    profile_length: float = 0.138         # m, L (starts phi0 = ((pi/2) R + cyl - L) / R from the apex)
    points: list[list[float]] | None = None  # [[r, z], ...] m, apex end first (kind "points")
    band_start: float = 0.029             # m, X of the first attachment point
    band_end: float = 0.109               # m, X of the last attachment point


@dataclass
class MaterialParams:
    """Silicone mantle (EcoFlex 00-30) and its Kelvin-Voigt viscosity (eq. 11)."""

    density: float = 1070.0               # kg/m^3, rho
    young_modulus: float = 60e3           # Pa, E (calibrated defaults: config/prototype.yaml)
    poisson_ratio: float = 0.49           # nu
    half_thickness: float = 0.002         # m, h
    shear_viscosity: float = 1350.0       # Pa s, upsilon
    hoop_strain: str = "biot"             # "green" (paper, e22 = (s^2-1)/2) or "biot" (e22 = s-1), s = r/r0


@dataclass
class FluidParams:
    """Rocket-like fluid model of sec. 4.1 (eq. 13-18)."""

    water_density: float = 1000.0         # kg/m^3, rho_w
    drag_coefficient: float = 0.5         # C_d
    added_mass_coefficient: float = 6.0   # B (multiplies the shell's own mass)
    nozzle_loss_coefficient: float = 0.8  # C_f
    nozzle_area: float = math.pi * 0.008 ** 2  # m^2, A_n
    refill_thrust_share: float = 0.88     # share of -rho_w C_f U_dot|U_dot|/A_n kept while U_dot > 0
    nozzle_laminar_resistance: float = 0.0  # Pa s/m^3, R_lam of a laminar nozzle loss (worked example)


@dataclass
class ActuationParams:
    """Cable actuation over the band (eq. 19)."""

    mode: str = "tension"                 # "tension": dead load F; "stroke": unilateral cable of stiffness k
    cable_stiffness: float = 5000.0       # N/m, stroke mode only


@dataclass
class BoundaryParams:
    """Boundary resultants of eq. 21 (per unit length of the rim); zero in the paper (sec. 6.2)."""

    fa_minus: float = 0.0   # N/m, N_X(0)
    fb_minus: float = 0.0   # N/m, H(0)
    l_minus: float = 0.0    # N, -M_X(0)
    fa_plus: float = 0.0    # N/m, N_X(L)
    fb_plus: float = 0.0    # N/m, H(L)
    l_plus: float = 0.0     # N, -M_X(L)


@dataclass
class NumericsParams:
    """Discretisation, integrator tolerances and divergence bounds."""

    n_nodes: int = 63
    rtol: float = 1e-3
    atol_position: float = 1e-6      # m
    atol_angle: float = 1e-4         # rad
    atol_velocity: float = 1e-3      # m/s
    atol_rate: float = 1e-1          # rad/s
    max_step: float = 2e-3           # s
    min_step: float = 1e-10          # s; below this the step size has underflowed
    jacobian_every: int = 16         # accepted steps between Jacobian refreshes
    max_speed: float = 50.0          # m/s, any nodal speed above this is a divergence
    min_radius_fraction: float = 0.02  # r < this * max(r0): the shell has reached the axis


@dataclass
class NominalDrive:
    """The calibration input: F(t) = F0 sin(2 pi t / T) over the first half period, 0 over the second."""

    tension_amplitude: float = 50.4   # N, F0 (tension mode)
    stroke_amplitude: float = 0.012   # m, s0 (stroke mode): s(t) = s0 sin(...) over the first half period
    pulse_rate: float = 1.12          # 1/s


@dataclass
class ShellParams:
    """All parameters of the shell model."""

    geometry: GeometryParams = field(default_factory=GeometryParams)
    material: MaterialParams = field(default_factory=MaterialParams)
    fluid: FluidParams = field(default_factory=FluidParams)
    actuation: ActuationParams = field(default_factory=ActuationParams)
    boundary: BoundaryParams = field(default_factory=BoundaryParams)
    numerics: NumericsParams = field(default_factory=NumericsParams)
    nominal_drive: NominalDrive = field(default_factory=NominalDrive)

    @classmethod
    def from_yaml(cls, path: str | Path) -> "ShellParams":
        """Load and validate a parameter file (sections as the dataclass fields)."""
        try:
            with open(path, "r", encoding="utf-8") as handle:
                data = yaml.safe_load(handle) or {}
        except (OSError, yaml.YAMLError) as exc:
            raise ParameterError(str(path), f"cannot read the parameter file: {exc}") from exc
        return cls.from_dict(data)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "ShellParams":
        """Build from nested dicts; unknown keys and wrong types raise ParameterError."""
        if not isinstance(data, dict):
            raise ParameterError("<root>", "the parameter file must hold a mapping of sections")
        data = {k: v for k, v in data.items() if k not in ("calibration", "description")}
        params = _build(cls, data, "")
        params.validate()
        return params

    def replace(self, **sections: dict[str, Any]) -> "ShellParams":
        """A validated copy with some fields changed, e.g. ``replace(material={"young_modulus": 5e4})``."""
        data = dataclasses.asdict(self)
        for name, changes in sections.items():
            if name not in data:
                raise ParameterError(name, "no such parameter section")
            data[name].update(changes)
        return ShellParams.from_dict(data)

    def validate(self) -> None:
        """Check every value against its valid range; raise ParameterError naming the first bad one."""
        g, m, f, a, n, d = (self.geometry, self.material, self.fluid, self.actuation,
                            self.numerics, self.nominal_drive)
        _choice("geometry.kind", g.kind, PROFILE_KINDS)
        if g.kind == "hemisphere_cylinder":
            _range("geometry.sphere_radius", g.sphere_radius, 1e-3, 1.0)
            _range("geometry.cylinder_length", g.cylinder_length, 0.0, 2.0)
            full = 0.5 * math.pi * g.sphere_radius + g.cylinder_length
            _range("geometry.profile_length", g.profile_length, 0.05 * full, 0.999 * full,
                   "(must start off the axis: below (pi/2) R + cylinder_length)")
            length = g.profile_length
        else:
            if g.points is None or len(g.points) < 4:
                raise ParameterError("geometry.points", "kind 'points' needs at least 4 [r, z] points")
            from .geometry import profile_length  # local: geometry imports params
            for i, pt in enumerate(g.points):
                if len(pt) != 2 or not all(isinstance(x, (int, float)) for x in pt):
                    raise ParameterError(f"geometry.points[{i}]", "each point must be [r, z] in m")
                if not pt[0] > 0.0:
                    raise ParameterError(f"geometry.points[{i}]",
                                         f"r = {pt[0]} m; every point must lie off the axis (r > 0)")
                if i > 0 and list(pt) == list(g.points[i - 1]):
                    raise ParameterError(f"geometry.points[{i}]", "repeats the previous point")
            if not g.points[0][1] > g.points[-1][1]:
                raise ParameterError("geometry.points", "the profile runs from the apex end to the nozzle "
                                     "rim with z decreasing (z' < 0): the first point must lie above the last")
            length = profile_length(g)
        if not (0.0 <= g.band_start < g.band_end <= length):
            raise ParameterError("geometry.band_start" if not 0.0 <= g.band_start < length else "geometry.band_end",
                                 f"band [{g.band_start}, {g.band_end}] m must satisfy "
                                 f"0 <= band_start < band_end <= profile length {length:.6g} m")
        _range("material.density", m.density, 1.0, 1e5)
        _range("material.young_modulus", m.young_modulus, 1.0, 1e12)
        _range("material.poisson_ratio", m.poisson_ratio, -0.99, 0.499999)
        _range("material.half_thickness", m.half_thickness, 1e-5, 0.2 * length,
               "(a positive half thickness, thin compared with the profile)")
        _range("material.shear_viscosity", m.shear_viscosity, 0.0, 1e7)
        _choice("material.hoop_strain", m.hoop_strain, HOOP_LAWS)
        _range("fluid.water_density", f.water_density, 0.0, 1e5)
        _range("fluid.drag_coefficient", f.drag_coefficient, 0.0, 100.0)
        _range("fluid.added_mass_coefficient", f.added_mass_coefficient, 0.0, 1e3)
        _range("fluid.nozzle_loss_coefficient", f.nozzle_loss_coefficient, 0.0, 10.0)
        _range("fluid.nozzle_area", f.nozzle_area, 1e-8, 1.0)
        _range("fluid.refill_thrust_share", f.refill_thrust_share, 0.0, 1.0)
        _range("fluid.nozzle_laminar_resistance", f.nozzle_laminar_resistance, 0.0, 1e12)
        _choice("actuation.mode", a.mode, ACTUATION_MODES)
        _range("actuation.cable_stiffness", a.cable_stiffness, 0.0, 1e8)
        for name in ("fa_minus", "fb_minus", "l_minus", "fa_plus", "fb_plus", "l_plus"):
            _range(f"boundary.{name}", getattr(self.boundary, name), -1e6, 1e6)
        if not isinstance(n.n_nodes, int) or isinstance(n.n_nodes, bool) or not 8 <= n.n_nodes <= 4000:
            raise ParameterError("numerics.n_nodes", f"{n.n_nodes!r}; an integer in [8, 4000]")
        _range("numerics.rtol", n.rtol, 1e-12, 0.1)
        for name in ("atol_position", "atol_angle", "atol_velocity", "atol_rate"):
            _range(f"numerics.{name}", getattr(n, name), 1e-15, 1e3)
        _range("numerics.max_step", n.max_step, 1e-8, 1.0)
        _range("numerics.min_step", n.min_step, 1e-16, n.max_step)
        if not isinstance(n.jacobian_every, int) or not 1 <= n.jacobian_every <= 1000:
            raise ParameterError("numerics.jacobian_every", f"{n.jacobian_every!r}; an integer in [1, 1000]")
        _range("numerics.max_speed", n.max_speed, 1e-3, 1e6)
        _range("numerics.min_radius_fraction", n.min_radius_fraction, 0.0, 0.5)
        _range("nominal_drive.tension_amplitude", d.tension_amplitude, 0.0, 1e4)
        _range("nominal_drive.stroke_amplitude", d.stroke_amplitude, 0.0, 1.0)
        _range("nominal_drive.pulse_rate", d.pulse_rate, 1e-3, 100.0)


def _range(name: str, value: Any, lo: float, hi: float, note: str = "") -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(name, f"{value!r} is not a finite number; valid range [{lo:g}, {hi:g}] {note}".rstrip())
    if not lo <= value <= hi:
        raise ParameterError(name, f"{value!r} is outside its valid range [{lo:g}, {hi:g}] {note}".rstrip())


def _choice(name: str, value: Any, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise ParameterError(name, f"{value!r}; one of {', '.join(choices)}")


def _build(cls: type, data: Any, prefix: str) -> Any:
    """Recursively turn nested dicts into the dataclass ``cls``."""
    if not isinstance(data, dict):
        raise ParameterError(prefix.rstrip(".") or "<root>", "expected a mapping")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    kwargs: dict[str, Any] = {}
    for key, value in data.items():
        if key not in fields:
            raise ParameterError(f"{prefix}{key}", f"unknown parameter; known: {', '.join(fields)}")
        sub = fields[key].default_factory if fields[key].default_factory is not dataclasses.MISSING else None
        if sub is not None and dataclasses.is_dataclass(sub):
            kwargs[key] = _build(sub, value, f"{prefix}{key}.")
        else:
            if isinstance(value, int) and not isinstance(value, bool) and isinstance(fields[key].default, float):
                value = float(value)
            kwargs[key] = value
    return cls(**kwargs)
