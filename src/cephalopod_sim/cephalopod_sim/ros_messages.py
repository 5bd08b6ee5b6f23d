"""Conversion of the shell model's outputs to the published ROS messages.

The vehicle's symmetry axis e3 (forward, apex first) maps to the body x
axis, and the travelled distance to x in the world frame ``odom``
(REP-103, REP-105). The profile coordinate z of the model is measured along
e3, so a profile point (r, z) at revolution angle phi is drawn at
(z, r cos phi, r sin phi).
"""
from __future__ import annotations

import math

import numpy as np
from geometry_msgs.msg import Point, PoseStamped, TwistStamped
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker

from cephalopod_msgs.msg import MantleState

from .shell.outputs import SCALAR_NAMES

MERIDIANS = 8   # meridian lines of the wireframe
HOOPS = 6       # hoop circles of the wireframe
HOOP_SEGMENTS = 24


def mantle_state(out, header: Header) -> MantleState:
    """cephalopod_msgs/MantleState from a ShellOutputs."""
    return MantleState(
        header=header,
        volume=float(out.volume), volume_rate=float(out.volume_rate),
        velocity=float(out.velocity), position=float(out.position),
        thrust=float(out.thrust), drag=float(out.drag), added_mass_force=float(out.added_mass_force),
        thrust_power=float(out.thrust_power), elastic_power=float(out.elastic_power),
        cable_tension=float(out.cable_tension),
        attachment_displacement=float(out.attachment_displacement),
        attachment_velocity=float(out.attachment_velocity),
        r=np.asarray(out.r, dtype=float).tolist(), z=np.asarray(out.z, dtype=float).tolist(),
        diagnostic_names=list(SCALAR_NAMES),
        diagnostic_values=[float(getattr(out, name)) for name in SCALAR_NAMES],
    )


def pose(out, header: Header) -> PoseStamped:
    """The vehicle's pose: travelled distance along x of ``odom``, axis e3 along x."""
    msg = PoseStamped(header=header)
    msg.pose.position.x = float(out.position)
    msg.pose.orientation.w = 1.0
    return msg


def velocity(out, header: Header) -> TwistStamped:
    """The swimming velocity V along x."""
    msg = TwistStamped(header=header)
    msg.twist.linear.x = float(out.velocity)
    return msg


def mantle_marker(out, header: Header, namespace: str) -> Marker:
    """The mantle as a wireframe (LINE_LIST of meridians and hoops), placed at the vehicle's pose.

    Points are in the body frame, relative to the profile's mean axial
    coordinate; the marker's pose carries the travelled distance.
    """
    r = np.asarray(out.r, dtype=float)
    z = np.asarray(out.z, dtype=float)
    z = z - z.mean()
    marker = Marker(header=header, ns=namespace, id=0, type=Marker.LINE_LIST, action=Marker.ADD)
    marker.pose.position.x = float(out.position)
    marker.pose.orientation.w = 1.0
    marker.scale.x = 0.0015
    marker.color = ColorRGBA(r=0.95, g=0.55, b=0.3, a=0.9)
    points: list[Point] = []
    for phi in np.linspace(0.0, 2.0 * math.pi, MERIDIANS, endpoint=False):
        c, s = math.cos(phi), math.sin(phi)
        xs, ys, zs = z.tolist(), (r * c).tolist(), (r * s).tolist()
        for k in range(len(xs) - 1):
            points.append(Point(x=xs[k], y=ys[k], z=zs[k]))
            points.append(Point(x=xs[k + 1], y=ys[k + 1], z=zs[k + 1]))
    ring_phi = np.linspace(0.0, 2.0 * math.pi, HOOP_SEGMENTS + 1)
    for k in np.linspace(0, len(r) - 1, HOOPS).round().astype(int):
        ys, zs = (r[k] * np.cos(ring_phi)).tolist(), (r[k] * np.sin(ring_phi)).tolist()
        for j in range(HOOP_SEGMENTS):
            points.append(Point(x=float(z[k]), y=ys[j], z=zs[j]))
            points.append(Point(x=float(z[k]), y=ys[j + 1], z=zs[j + 1]))
    marker.points = points
    return marker
