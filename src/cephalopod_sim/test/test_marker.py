"""mantle/marker: the surface of revolution's triangles, their winding and their hoop-strain colours."""
from __future__ import annotations

import numpy as np
import pytest
from std_msgs.msg import Header
from visualization_msgs.msg import Marker

from cephalopod_sim import ros_messages
from cephalopod_sim.shell import ShellModel, ShellParams


@pytest.fixture(scope="module")
def shells():
    """The prototype mantle at rest and pulled in by a 20 N cable tension for 0.4 s."""
    model = ShellModel(ShellParams())
    rest = model.outputs()
    model.set_cable_tension(20.0)
    model.advance(0.4)
    return rest, model.outputs()


def _vertices(marker: Marker) -> np.ndarray:
    return np.array([(p.x, p.y, p.z) for p in marker.points]).reshape(-1, 3, 3)


def _float32(values):
    """Values as a ColorRGBA (float32 fields) holds them."""
    return np.asarray(values, dtype=np.float32).tolist()


def _normals(triangles: np.ndarray) -> np.ndarray:
    return np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])


def test_the_surface_is_a_triangle_list_with_one_colour_per_vertex(shells):
    rest, pulled = shells
    marker = ros_messages.mantle_marker(pulled, Header(frame_id="base_link"), "/cephalopod", rest.r)
    rings = len(ros_messages.surface_rings(len(rest.r)))
    assert marker.type == Marker.TRIANGLE_LIST
    assert len(marker.points) == 6 * (rings - 1) * ros_messages.SURFACE_SEGMENTS
    assert len(marker.colors) == len(marker.points)
    assert marker.header.frame_id == "base_link" and marker.pose.position.x == 0.0   # it moves with the body


def test_odometry_follows_rep_103_and_rep_105(shells):
    _, pulled = shells
    odom = ros_messages.odometry(pulled, Header(frame_id="odom"), "base_link")
    assert (odom.header.frame_id, odom.child_frame_id) == ("odom", "base_link")
    assert odom.pose.pose.position.x == pulled.position and odom.twist.twist.linear.x == pulled.velocity
    q = odom.pose.pose.orientation
    assert (q.x, q.y, q.z, q.w) == (0.0, 0.0, 0.0, 1.0)
    assert odom.pose.pose.position.y == odom.pose.pose.position.z == odom.twist.twist.linear.y == 0.0
    assert not any(odom.pose.covariance) and not any(odom.twist.covariance)   # ground truth, not an estimate
    tf = ros_messages.odom_transform(pulled, Header(frame_id="odom"), "base_link")
    assert (tf.header.frame_id, tf.child_frame_id) == ("odom", "base_link")
    assert tf.transform.translation.x == pulled.position and tf.transform.rotation.w == 1.0


def test_the_winding_is_consistent_and_the_normals_point_outward(shells):
    rest, pulled = shells
    for out in shells:
        triangles = _vertices(ros_messages.mantle_marker(out, Header(), "", rest.r))
        # Consistent winding: each directed edge is used once, and every inner edge is also used reversed.
        keys = np.round(triangles / 1e-9).astype(np.int64)
        edges = [(tuple(t[i]), tuple(t[(i + 1) % 3])) for t in keys for i in range(3)]
        assert len(set(edges)) == len(edges)
        directed = set(edges)
        shared = sum((b, a) in directed for a, b in edges)
        assert shared == len(edges) - 2 * ros_messages.SURFACE_SEGMENTS   # all but the two open rims
    normals = _normals(_vertices(ros_messages.mantle_marker(rest, Header(), "", rest.r)))
    centroids = _vertices(ros_messages.mantle_marker(rest, Header(), "", rest.r)).mean(axis=1)
    radial = centroids.copy()
    radial[:, 0] = 0.0
    assert np.all(np.einsum("ij,ij->i", normals, radial) > 0.0)   # away from the axis, at rest


def test_the_colour_is_the_hoop_strain(shells):
    rest, pulled = shells
    at_rest = ros_messages.mantle_marker(rest, Header(), "", rest.r)
    assert {(c.r, c.g, c.b) for c in at_rest.colors} == {tuple(_float32(ros_messages.WHITE))}
    strain = np.asarray(pulled.r) / np.asarray(rest.r) - 1.0
    assert strain.min() < -0.05   # the band is pulled in
    colours = ros_messages.hoop_strain_colour(strain)
    compressed = colours[np.argmin(strain)]
    assert compressed[2] > compressed[0]   # blue where the hoop is compressed
    np.testing.assert_allclose(ros_messages.hoop_strain_colour(np.array([-1.0, 0.0, 1.0])),
                               [ros_messages.COMPRESSION, ros_messages.WHITE, ros_messages.STRETCH])
    marker = ros_messages.mantle_marker(pulled, Header(), "", rest.r)
    ring_colours = colours[ros_messages.surface_rings(len(strain))]
    assert {(c.r, c.g, c.b) for c in marker.colors} == {tuple(rgb) for rgb in _float32(ring_colours)}
    assert {c.a for c in marker.colors} == {_float32(ros_messages.SURFACE_ALPHA)}


def test_the_wireframe_stays_an_option_and_a_bad_style_is_named(shells):
    rest, _ = shells
    marker = ros_messages.mantle_marker(rest, Header(), "", rest.r, style="wireframe")
    assert marker.type == Marker.LINE_LIST and len(marker.points) % 2 == 0 and not marker.colors
    with pytest.raises(ValueError, match="marker style 'mesh'.*surface, wireframe"):
        ros_messages.mantle_marker(rest, Header(), "", rest.r, style="mesh")


def test_marker_cdr_is_what_rclpy_serializes_for_every_field():
    """The hand-made CDR decodes to the Marker it stands for: every field set, odd string lengths for the
    alignments, the points and colours from arrays."""
    from geometry_msgs.msg import Point
    from rclpy.serialization import deserialize_message, serialize_message
    from std_msgs.msg import ColorRGBA
    from visualization_msgs.msg import MeshFile, UVCoordinate

    rng = np.random.default_rng(1)
    points, colours = rng.normal(size=(7, 3)), rng.random((7, 4)).astype(np.float32)
    for frame_id in ("", "a", "base_link", "odom123"):
        marker = Marker(ns="/ns" * len(frame_id), id=-3, type=Marker.TRIANGLE_LIST, action=Marker.DELETE,
                        text="t", mesh_resource="package://x", texture_resource="embedded://y",
                        frame_locked=True, mesh_use_embedded_materials=True,
                        uv_coordinates=[UVCoordinate(u=0.25, v=0.5)],
                        mesh_file=MeshFile(filename="m.stl", data=b"\x01\x02\x03"))
        marker.header.frame_id, marker.header.stamp.sec, marker.header.stamp.nanosec = frame_id, -5, 999
        marker.pose.position.x, marker.pose.orientation.w, marker.scale.z = 1.5, 0.5, 2.0
        marker.color = ColorRGBA(r=0.5, g=0.25, b=0.125, a=1.0)
        marker.lifetime.sec, marker.lifetime.nanosec = 3, 4
        marker.texture.header.frame_id, marker.texture.format, marker.texture.data = "cam", "png", b"\xff" * 5
        data = ros_messages.marker_cdr(marker, points, colours)
        marker.points = [Point(x=x, y=y, z=z) for x, y, z in points.tolist()]
        marker.colors = [ColorRGBA(r=r, g=g, b=b, a=a) for r, g, b, a in colours.tolist()]
        expected = serialize_message(marker)
        assert len(data) == len(expected)   # the same layout (rclpy leaves its padding bytes undefined)
        assert deserialize_message(data, Marker) == deserialize_message(expected, Marker) == marker


def test_the_published_bytes_are_the_marker(shells):
    from rclpy.serialization import deserialize_message

    rest, pulled = shells
    for style in ros_messages.MARKER_STYLES:
        data = ros_messages.mantle_marker_cdr(pulled, Header(frame_id="base_link"), "/cephalopod", rest.r, style)
        marker = ros_messages.mantle_marker(pulled, Header(frame_id="base_link"), "/cephalopod", rest.r, style)
        assert deserialize_message(data, Marker) == marker
