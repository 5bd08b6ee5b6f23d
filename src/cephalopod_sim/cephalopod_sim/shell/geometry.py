"""Mantle geometry: the reference profile, its discretisation and the actuation band.

The profile (r(X), z(X), theta(X)) runs from near the apex (X = 0) to the
nozzle rim (X = L) with z' < 0 (paper fig. 3; docs/MODEL.md, D4). theta is the
angle of eq. 2: at rest the tangent is a = (cos theta, sin theta) in the
(r, z) plane, so beta = 0 and lambda = 1.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.interpolate import CubicSpline


class Profile(Protocol):
    """What the geometry reads of a profile's declaration (params.GeometryParams, validated there)."""

    @property
    def kind(self) -> str: ...

    @property
    def sphere_radius(self) -> float: ...

    @property
    def cylinder_length(self) -> float: ...

    @property
    def profile_length(self) -> float: ...

    @property
    def points(self) -> list[list[float]] | None: ...

    @property
    def band_start(self) -> float: ...

    @property
    def band_end(self) -> float: ...


def hemisphere_cylinder(R: float, cylinder: float, L: float, X: np.ndarray) -> tuple[np.ndarray, ...]:
    """Hemisphere of radius R on a cylinder (paper sec. 6.2), cut to length L from the nozzle rim.

    The profile starts at the polar angle phi0 = ((pi/2) R + cylinder - L) / R
    from the apex, so no point lies on the axis. The nozzle rim is at z = 0.
    """
    phi0 = (0.5 * math.pi * R + cylinder - L) / R
    x_eq = R * (0.5 * math.pi - phi0)
    phi = np.minimum(phi0 + X / R, 0.5 * math.pi)
    on_sphere = X <= x_eq
    r = np.where(on_sphere, R * np.sin(phi), R)
    z = np.where(on_sphere, cylinder + R * np.cos(phi), cylinder - (X - x_eq))
    theta = np.where(on_sphere, -phi, -0.5 * math.pi)
    return r, z, theta


def _spline_by_arc(points: list[list[float]] | np.ndarray, n_fine: int):
    """Cubic splines r(u), z(u) through the points (u: chord length) and their true arc length on a fine grid."""
    p = np.asarray(points, dtype=float)
    s = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(p[:, 0]), np.diff(p[:, 1])))))
    spline_r, spline_z = CubicSpline(s, p[:, 0]), CubicSpline(s, p[:, 1])
    fine = np.linspace(0.0, s[-1], n_fine)
    speed = np.hypot(spline_r(fine, 1), spline_z(fine, 1))
    arc = np.concatenate(([0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(fine))))
    return spline_r, spline_z, fine, arc


def from_points(points: list[list[float]] | np.ndarray, X: np.ndarray) -> tuple[np.ndarray, ...]:
    """A profile through the given [r, z] points (apex end first): cubic spline, sampled by arc length."""
    spline_r, spline_z, fine, arc = _spline_by_arc(points, 20 * len(X) + 1)
    u = np.interp(X * arc[-1] / X[-1], arc, fine)
    theta = np.arctan2(spline_z(u, 1), spline_r(u, 1))
    return spline_r(u), spline_z(u), theta


def profile_length(g: Profile) -> float:
    """Arc length L of the reference profile (m)."""
    if g.kind == "hemisphere_cylinder":
        return g.profile_length
    assert g.points is not None   # GeometryParams.check: kind 'points' has its points
    return float(_spline_by_arc(g.points, 4001)[3][-1])


def inner_volume(r: np.ndarray, z: np.ndarray) -> float:
    """Volume enclosed by the polygonal profile and the axis between z(0) and z(L) (sum of frusta).

    The discrete form of U = -pi * integral r^2 z' dX (docs/MODEL.md, D4); the apex
    cap above z(0) (the hole of radius r(0)) is not part of it.
    """
    return float(np.sum(math.pi / 3.0 * (r[:-1] ** 2 + r[:-1] * r[1:] + r[1:] ** 2) * (z[:-1] - z[1:])))


@dataclass
class Grid:
    """The discretised reference profile: nodes, staggered elements, band weights."""

    X: np.ndarray         # node abscissae (m), uniform, X[0] = 0, X[-1] = L
    dX: float             # node spacing (m)
    r0: np.ndarray        # reference node radius (m)
    z0: np.ndarray        # reference node altitude (m)
    th0: np.ndarray       # reference node director angle (rad)
    wnode: np.ndarray     # nodal quadrature lengths (trapezoid, m)
    r0e: np.ndarray       # reference element-midpoint radius (m)
    lam0: np.ndarray      # reference element strains from the discretised profile
    bet0: np.ndarray
    mu0: np.ndarray
    sin0: np.ndarray      # sin(theta0) at element midpoints
    band: np.ndarray      # band weights per node: reference area inside the band, normalised to 1
    band_area: float      # reference area of the band (m^2)
    volume0: float        # unstrained inner volume of the discrete profile (m^3)

    @property
    def n(self) -> int:
        return len(self.X)


def build_grid(g: Profile, n_nodes: int) -> Grid:
    """Discretise the reference profile on ``n_nodes`` uniform nodes.

    The element reference strains are computed from the discretised profile
    (docs/MODEL.md, D8): the rest state is then an exact discrete equilibrium.
    """
    L = profile_length(g)
    X = np.linspace(0.0, L, n_nodes)
    if g.kind == "hemisphere_cylinder":
        r0, z0, th0 = hemisphere_cylinder(g.sphere_radius, g.cylinder_length, L, X)
    else:
        assert g.points is not None   # GeometryParams.check: kind 'points' has its points
        r0, z0, th0 = from_points(g.points, X)
    dX = float(X[1] - X[0])
    wnode = np.full(n_nodes, dX)
    wnode[0] = wnode[-1] = 0.5 * dX
    the = 0.5 * (th0[1:] + th0[:-1])
    rp, zp = np.diff(r0) / dX, np.diff(z0) / dX
    lam0 = np.cos(the) * rp + np.sin(the) * zp
    bet0 = np.cos(the) * zp - np.sin(the) * rp
    mu0 = np.diff(th0) / dX
    # band: each node's control interval [X - dX/2, X + dX/2] cut to the band, times 2 pi r0
    lo = np.maximum(X - 0.5 * dX, max(g.band_start, 0.0))
    hi = np.minimum(X + 0.5 * dX, min(g.band_end, L))
    band_len = np.clip(hi - lo, 0.0, None)
    band_area_nodes = 2.0 * math.pi * r0 * band_len
    band_area = float(band_area_nodes.sum())
    return Grid(X=X, dX=dX, r0=r0, z0=z0, th0=th0, wnode=wnode, r0e=0.5 * (r0[1:] + r0[:-1]),
                lam0=lam0, bet0=bet0, mu0=mu0, sin0=np.sin(the), band=band_area_nodes / band_area,
                band_area=band_area, volume0=inner_volume(r0, z0))
