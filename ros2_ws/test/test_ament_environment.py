"""The workspace environment is a ROS environment: the ament index holds the wheels' packages
and the project's, and interface definitions resolve, nested ones included, the way
``ros2 interface show`` resolves them (ament_index_python, rosidl_adapter, rosidl_runtime_py)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from ament_index_python import get_package_share_directory, get_resource
from rosidl_adapter.parser import parse_message_string

from cephalopod_logger.msg_definitions import SEPARATOR, schema_text

WS = Path(__file__).resolve().parents[1]
# A type of each package the project publishes, and what its definition nests (in part).
NESTED = {
    "cephalopod_msgs/msg/MantleState": {"std_msgs/msg/Header", "builtin_interfaces/msg/Time"},
    "std_msgs/msg/Float64": set(),
    "geometry_msgs/msg/PoseStamped": {"std_msgs/msg/Header", "geometry_msgs/msg/Pose",
                                      "geometry_msgs/msg/Point", "geometry_msgs/msg/Quaternion"},
    "visualization_msgs/msg/Marker": {"geometry_msgs/msg/Pose", "geometry_msgs/msg/Vector3",
                                      "std_msgs/msg/ColorRGBA", "builtin_interfaces/msg/Duration",
                                      "visualization_msgs/msg/MeshFile",
                                      "visualization_msgs/msg/UVCoordinate"},
    "diagnostic_msgs/msg/DiagnosticArray": {"diagnostic_msgs/msg/DiagnosticStatus",
                                            "diagnostic_msgs/msg/KeyValue"},
}
INDEX_SCRIPT = ("import json; from ament_index_python import get_packages_with_prefixes as g; "
                "print(json.dumps(g()))")


def test_env_sh_puts_the_wheels_and_the_workspace_in_the_ament_index():
    env = {k: v for k, v in os.environ.items()
           if k not in ("AMENT_PREFIX_PATH", "VIRTUAL_ENV", "PYTHONPATH", "COLCON_PREFIX_PATH")}
    result = subprocess.run(
        ["bash", "-c", f'source "{WS}/env.sh" && python -c "{INDEX_SCRIPT}"'],
        env=env, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    packages = json.loads(result.stdout)
    venv = Path(sys.prefix).resolve()
    for wheel in ("std_msgs", "geometry_msgs", "visualization_msgs", "sensor_msgs", "rclpy"):
        assert Path(packages.get(wheel, "")).resolve() == venv, (wheel, packages.get(wheel))
    for project in ("cephalopod_msgs", "cephalopod_sim", "cephalopod_logger", "cephalopod_bringup"):
        assert Path(packages[project]).resolve() == (WS / "install" / project).resolve()


def _definition(type_name: str) -> str:
    """The .msg text of ``pkg/msg/Type`` located through the ament index, as rosidl does."""
    package, _, name = type_name.split("/")
    interfaces, _ = get_resource("rosidl_interfaces", package)
    assert f"msg/{name}.msg" in interfaces.splitlines(), f"{type_name} not in the index"
    return (Path(get_package_share_directory(package)) / "msg" / f"{name}.msg").read_text()


def _nested(type_name: str) -> set[str]:
    """Every message type ``type_name`` nests, to any depth (rosidl_adapter's parser)."""
    found: set[str] = set()
    pending = [type_name]
    while pending:
        package, _, name = pending.pop().split("/")
        spec = parse_message_string(package, name, _definition(f"{package}/msg/{name}"))
        for field in spec.fields:
            if not field.type.is_primitive_type():
                nested = f"{field.type.pkg_name}/msg/{field.type.type}"
                if nested not in found:
                    found.add(nested)
                    pending.append(nested)
    return found


@pytest.mark.parametrize("type_name", sorted(NESTED))
def test_definitions_resolve_with_their_nested_types(type_name):
    nested = _nested(type_name)
    assert NESTED[type_name] <= nested
    # the logger's bag schema holds the same set of definitions, each after its MSG: line
    schema = schema_text(type_name)
    in_schema = {line.split(" ", 1)[1].replace("/", "/msg/")
                 for line in schema.splitlines() if line.startswith("MSG: ")}
    assert in_schema == nested and schema.count(SEPARATOR) == len(nested)


def test_rosidl_runtime_py_resolves_the_same_definitions():
    rosidl_runtime_py = pytest.importorskip(
        "rosidl_runtime_py", reason="rosidl_runtime_py has no PyPI wheel; it is importable where "
        "ros2cli is installed (a full ROS 2 install, or ros2cli's sources on PYTHONPATH)")
    from rosidl_runtime_py.utilities import get_message

    interfaces = rosidl_runtime_py.get_message_interfaces(["std_msgs", "cephalopod_msgs"])
    assert "msg/Float64" in interfaces["std_msgs"]
    assert "msg/MantleState" in interfaces["cephalopod_msgs"]
    for type_name in NESTED.keys() | set().union(*NESTED.values()):
        path = Path(rosidl_runtime_py.get_interface_path(type_name))
        assert path.read_text() == _definition(type_name)
        assert get_message(type_name).__name__ == type_name.rsplit("/", 1)[1]
