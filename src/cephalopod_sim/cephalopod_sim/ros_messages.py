"""Conversion of the shell model's outputs to the published ROS messages.

The vehicle's symmetry axis e3 (forward, apex first) maps to the body x
axis of ``base_link``, and the travelled distance to x in the world frame
``odom`` (REP-103 axes: x forward, y left, z up; REP-105 frames: ``odom``
continuous, ``base_link`` on the vehicle). The model is axisymmetric and
swims along its axis: the orientation is the identity and the pose and
twist have x components only. The profile coordinate z of the model is measured along
e3, so a profile point (r, z) at revolution angle phi is drawn at
(z, r cos phi, r sin phi).

Publishing costs the simulator the conversion of each message to its serialized
form, and rclpy converts a field per Python object. So the float64[] fields
are array.array (copied as one block) and the marker, thousands of
geometry_msgs/Point, is serialized here from numpy arrays (``mantle_marker_cdr``:
the bytes rclpy would make, which a publisher sends as they are).
"""
from __future__ import annotations

import array
import math
import struct

import numpy as np
from geometry_msgs.msg import PoseStamped, TransformStamped, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message
from std_msgs.msg import ColorRGBA, Header
from visualization_msgs.msg import Marker

from cephalopod_msgs.msg import MantleState

from .shell.outputs import SCALAR_NAMES
from .simulator_params import MARKER_STYLES

MERIDIANS = 8   # meridian lines of the wireframe
HOOPS = 6       # hoop circles of the wireframe
HOOP_SEGMENTS = 24
SURFACE_RINGS = 21        # profile nodes the surface passes through (of the model's 63 by default)
SURFACE_SEGMENTS = 16     # segments around the axis
SURFACE_ALPHA = 0.9
HOOP_STRAIN_RANGE = 0.4   # hoop strain at which the colour saturates
COMPRESSION = np.array([0.15, 0.35, 0.85])   # RGB at -HOOP_STRAIN_RANGE
WHITE = np.array([0.95, 0.95, 0.95])         # at rest
STRETCH = np.array([0.85, 0.2, 0.15])        # at +HOOP_STRAIN_RANGE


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
        r=float64s(out.r), z=float64s(out.z),
        diagnostic_names=list(SCALAR_NAMES),
        diagnostic_values=float64s([getattr(out, name) for name in SCALAR_NAMES]),
    )


def float64s(values) -> array.array:
    """The value of a float64[] field: rclpy copies an array.array('d') at once, a list element by element."""
    return array.array("d", np.asarray(values, dtype=np.float64).tobytes())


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


def odometry(out, header: Header, child_frame_id: str) -> Odometry:
    """nav_msgs/Odometry: the pose of ``child_frame_id`` in ``header.frame_id`` and its twist in the child frame.

    The covariances are zero: the simulator's pose is its exact state, not an estimate.
    """
    msg = Odometry(header=header, child_frame_id=child_frame_id)
    msg.pose.pose.position.x = float(out.position)
    msg.pose.pose.orientation.w = 1.0
    msg.twist.twist.linear.x = float(out.velocity)   # the body axis is odom's x: the same in both frames
    return msg


def odom_transform(out, header: Header, child_frame_id: str) -> TransformStamped:
    """The transform ``header.frame_id`` -> ``child_frame_id`` (for /tf) of the same pose."""
    msg = TransformStamped(header=header, child_frame_id=child_frame_id)
    msg.transform.translation.x = float(out.position)
    msg.transform.rotation.w = 1.0
    return msg


def hoop_strain_colour(strain: np.ndarray) -> np.ndarray:
    """RGB in [0, 1] per hoop strain: blue in compression, white at rest, red in stretch, clipped at
    +/- HOOP_STRAIN_RANGE."""
    s = np.clip(np.asarray(strain, dtype=float) / HOOP_STRAIN_RANGE, -1.0, 1.0)[:, None]
    return np.where(s < 0.0, WHITE + (WHITE - COMPRESSION) * s, WHITE + (STRETCH - WHITE) * s)


def surface_grid(r: np.ndarray, z: np.ndarray, segments: int = SURFACE_SEGMENTS) -> np.ndarray:
    """The vertices of the surface of revolution, shape (len(r), segments, xyz).

    Vertex (k, j) is profile point k at revolution angle 2 pi j / segments, drawn at (z, r cos phi, r sin phi).
    """
    phi = np.linspace(0.0, 2.0 * math.pi, segments, endpoint=False)
    return np.stack([np.broadcast_to(z[:, None], (len(z), segments)),
                     r[:, None] * np.cos(phi), r[:, None] * np.sin(phi)], axis=-1)


def grid_triangles(grid: np.ndarray) -> np.ndarray:
    """Per-vertex values on a (rings, segments, d) grid, closed around the axis, as (n, 3, d) triangles.

    The quad between rings k, k+1 and angles j, j+1 is cut into (k j, k+1 j, k j+1) and
    (k+1 j, k+1 j+1, k j+1); the same order serves positions and colours. On ``surface_grid``
    every normal is d/dk x d/dphi, outward where the profile runs apex to nozzle (z decreasing):
    the winding is counter-clockwise seen from outside and consistent over the surface.
    """
    nxt = np.roll(grid, -1, axis=1)                       # angle j + 1
    a, b, c, d = grid[:-1], grid[1:], nxt[1:], nxt[:-1]   # (k j), (k+1 j), (k+1 j+1), (k j+1)
    return np.concatenate([np.stack([a, b, d], axis=2), np.stack([b, c, d], axis=2)],
                          axis=1).reshape(-1, 3, grid.shape[-1])


def surface_rings(n: int) -> np.ndarray:
    """The profile nodes the surface is drawn through: SURFACE_RINGS of them, both ends included."""
    return np.unique(np.linspace(0, n - 1, min(n, SURFACE_RINGS)).round().astype(int))


def mantle_marker(out, header: Header, namespace: str, rest_r: np.ndarray | None = None,
                  style: str = "surface") -> Marker:
    """The mantle as a marker in the body frame ``header.frame_id`` (``base_link``), which moves with the vehicle.

    ``surface``: a TRIANGLE_LIST surface of revolution (``surface_grid``, ``grid_triangles``) through
    SURFACE_RINGS profile nodes, each vertex coloured by its node's hoop strain
    r / r_rest - 1 (``hoop_strain_colour``; ``rest_r``: the radii at rest, white where it is
    None). ``wireframe``: a LINE_LIST of meridians and hoops. Points are relative to the
    profile's mean axial coordinate, the origin of the body frame; the marker's pose is the identity.
    The message is ``mantle_marker_cdr``'s bytes decoded.
    """
    return deserialize_message(mantle_marker_cdr(out, header, namespace, rest_r, style), Marker)


def mantle_marker_cdr(out, header: Header, namespace: str, rest_r: np.ndarray | None = None,
                      style: str = "surface") -> bytes:
    """``mantle_marker`` serialized (CDR, what a publisher of bytes sends): built from numpy arrays,
    about a hundredth of the CPU of building and serializing its Point and ColorRGBA objects."""
    if style not in MARKER_STYLES:
        raise ValueError(f"marker style {style!r}: must be one of {', '.join(MARKER_STYLES)}")
    r = np.asarray(out.r, dtype=float)
    z = np.asarray(out.z, dtype=float)
    z = z - z.mean()
    marker = Marker(header=header, ns=namespace, id=0, action=Marker.ADD)
    marker.pose.orientation.w = 1.0
    if style == "wireframe":
        marker.type = Marker.LINE_LIST
        marker.scale.x = 0.0015
        marker.color = ColorRGBA(r=0.95, g=0.55, b=0.3, a=0.9)
        return marker_cdr(marker, _wireframe_points(r, z), np.zeros((0, 4), np.float32))
    rings = surface_rings(len(r))
    marker.type = Marker.TRIANGLE_LIST
    marker.scale.x = marker.scale.y = marker.scale.z = 1.0
    marker.color = ColorRGBA(r=1.0, g=1.0, b=1.0, a=1.0)
    vertices = surface_grid(r[rings], z[rings]).reshape(-1, 3)
    strain = r[rings] / np.asarray(rest_r, dtype=float)[rings] - 1.0 if rest_r is not None \
        else np.zeros(len(rings))
    ring_colours = np.column_stack([hoop_strain_colour(strain), np.full(len(rings), SURFACE_ALPHA)])
    order = grid_triangles(np.arange(len(vertices)).reshape(len(rings), SURFACE_SEGMENTS, 1)).reshape(-1)
    return marker_cdr(marker, vertices[order], ring_colours[order // SURFACE_SEGMENTS])


def _wireframe_points(r: np.ndarray, z: np.ndarray) -> np.ndarray:
    """The LINE_LIST's points, (n, xyz): MERIDIANS meridians, then HOOPS hoops of HOOP_SEGMENTS segments."""
    meridians = surface_grid(r, z, MERIDIANS).transpose(1, 0, 2)         # (meridian, node, xyz)
    hoops = surface_grid(r, z, HOOP_SEGMENTS)[np.linspace(0, len(r) - 1, HOOPS).round().astype(int)]
    segments = [np.stack([meridians[:, :-1], meridians[:, 1:]], axis=2),
                np.stack([hoops, np.roll(hoops, -1, axis=1)], axis=2)]   # (line, segment, end, xyz)
    return np.concatenate([s.reshape(-1, 3) for s in segments])


class _Cdr:
    """A little-endian CDR buffer as rmw_fastrtps writes it (XCDR1): each primitive aligned to its
    size, counted from the end of the 4-byte encapsulation header."""

    def __init__(self) -> None:
        self.data = bytearray(b"\x00\x01\x00\x00")

    def _align(self, size: int) -> None:
        self.data += bytes(-(len(self.data) - 4) % size)

    def put(self, codes: str, *values) -> None:
        """Primitives of one size (struct codes, e.g. 'ddd')."""
        self._align(struct.calcsize(codes[0]))
        self.data += struct.pack("<" + codes, *values)

    def string(self, text: str) -> None:
        self.octets(text.encode() + b"\0")

    def octets(self, data: bytes) -> None:
        self.put("I", len(data))
        self.data += data

    def structs(self, rows: np.ndarray) -> None:
        """A sequence of structs of primitives of one type, one row each (a (n, k) array)."""
        self.put("I", len(rows))
        if len(rows):
            self._align(rows.itemsize)
            self.data += np.ascontiguousarray(rows).tobytes()

    def header(self, header: Header) -> None:
        self.put("iI", header.stamp.sec, header.stamp.nanosec)
        self.string(header.frame_id)


def marker_cdr(marker: Marker, points: np.ndarray, colours: np.ndarray) -> bytes:
    """visualization_msgs/Marker serialized, with its ``points`` given as an (n, xyz) array and its
    ``colors`` as an (n or 0, rgba) array (``marker.points`` and ``marker.colors`` are not read)."""
    cdr = _Cdr()
    cdr.header(marker.header)
    cdr.string(marker.ns)
    cdr.put("iii", marker.id, marker.type, marker.action)
    position, orientation, scale, colour = marker.pose.position, marker.pose.orientation, marker.scale, marker.color
    cdr.put("ddddddd", position.x, position.y, position.z, orientation.x, orientation.y, orientation.z,
            orientation.w)
    cdr.put("ddd", scale.x, scale.y, scale.z)
    cdr.put("ffff", colour.r, colour.g, colour.b, colour.a)
    cdr.put("iI", marker.lifetime.sec, marker.lifetime.nanosec)
    cdr.put("?", marker.frame_locked)
    cdr.structs(np.asarray(points, dtype="<f8"))
    cdr.structs(np.asarray(colours, dtype="<f4"))
    cdr.string(marker.texture_resource)
    cdr.header(marker.texture.header)
    cdr.string(marker.texture.format)
    cdr.octets(bytes(marker.texture.data))
    cdr.structs(np.array([(uv.u, uv.v) for uv in marker.uv_coordinates], dtype="<f4").reshape(-1, 2))
    cdr.string(marker.text)
    cdr.string(marker.mesh_resource)
    cdr.string(marker.mesh_file.filename)
    cdr.octets(bytes(marker.mesh_file.data))
    cdr.put("?", marker.mesh_use_embedded_materials)
    return bytes(cdr.data)
