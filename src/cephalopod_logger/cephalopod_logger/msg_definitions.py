"""Message definitions from the installed interfaces: ros2msg schema text, type hash, Python class.

The schema of an MCAP channel in the ``ros2`` profile is the ``.msg`` text of
the type followed by the text of every type it depends on, each after a
separator line of 80 ``=`` and a ``MSG: pkg/Type`` line, the way rosbag2
writes it. The texts come from the installed ``share/<pkg>/msg/<Type>.msg``
files, found through the ament index (``AMENT_PREFIX_PATH``: the workspace
and, after ``source ros2_ws/env.sh``, the venv that holds the ROS 2 wheels).
"""
from __future__ import annotations

import importlib
import json
import re
from functools import cache
from pathlib import Path

from ament_index_python import PackageNotFoundError, get_package_share_directory

SEPARATOR = "=" * 80
PRIMITIVES = frozenset({
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring",
})


class UnknownTypeError(LookupError):
    """A message type whose interface files are not installed."""


def split_type(type_name: str) -> tuple[str, str]:
    """``'pkg/msg/Type'`` or ``'pkg/Type'`` -> ``('pkg', 'Type')``."""
    parts = type_name.split("/")
    if len(parts) == 3 and parts[1] == "msg":
        return parts[0], parts[2]
    if len(parts) == 2:
        return parts[0], parts[1]
    raise UnknownTypeError(f"not a message type name: {type_name!r} (expected pkg/msg/Type)")


def _interface_file(package: str, name: str, suffix: str) -> Path:
    try:
        path = Path(get_package_share_directory(package)) / "msg" / f"{name}{suffix}"
    except PackageNotFoundError:
        raise UnknownTypeError(
            f"{package}/msg/{name}: package {package} is not in the ament index "
            "(AMENT_PREFIX_PATH; is it built and the workspace sourced: source ros2_ws/env.sh?)"
        ) from None
    if not path.is_file():
        raise UnknownTypeError(f"{package}/msg/{name}: no {path}")
    return path


def _dependencies(package: str, text: str) -> list[str]:
    """The non-primitive field types of a .msg text, as 'pkg/Type', in order of appearance."""
    deps: list[str] = []
    for line in text.splitlines():
        tokens = line.split("#", 1)[0].split()
        if len(tokens) < 2 or "=" in tokens[1]:
            continue  # blank, comment or constant
        base = re.sub(r"\[.*\]$", "", tokens[0]).split("<=")[0]
        if base in PRIMITIVES:
            continue
        if "/" in base:
            dep = "/".join(split_type(base))
        elif base == "Header":
            dep = "std_msgs/Header"
        else:
            dep = f"{package}/{base}"
        if dep not in deps:
            deps.append(dep)
    return deps


@cache
def schema_text(type_name: str) -> str:
    """The ros2msg schema of ``type_name`` with its dependencies concatenated."""
    package, name = split_type(type_name)
    main = _interface_file(package, name, ".msg").read_text()
    parts = [main.rstrip("\n")]
    seen = {f"{package}/{name}"}
    pending = _dependencies(package, main)
    while pending:
        dep = pending.pop(0)
        if dep in seen:
            continue
        seen.add(dep)
        dep_pkg, dep_name = dep.split("/")
        text = _interface_file(dep_pkg, dep_name, ".msg").read_text()
        parts.append(f"{SEPARATOR}\nMSG: {dep}\n{text.rstrip(chr(10))}")
        pending.extend(d for d in _dependencies(dep_pkg, text) if d not in seen)
    return "\n".join(parts) + "\n"


@cache
def type_hash(type_name: str) -> str:
    """The RIHS01 type description hash rosidl generated for ``type_name`` ('' if absent)."""
    package, name = split_type(type_name)
    try:
        data = json.loads(_interface_file(package, name, ".json").read_text())
    except UnknownTypeError:
        return ""
    full = f"{package}/msg/{name}"
    for entry in data.get("type_hashes", []):
        if entry.get("type_name") == full:
            return str(entry.get("hash_string", ""))
    return ""


def message_class(type_name: str) -> type:
    """The generated Python class of ``type_name`` (e.g. ``std_msgs.msg.Float64``)."""
    package, name = split_type(type_name)
    try:
        return getattr(importlib.import_module(f"{package}.msg"), name)
    except (ImportError, AttributeError) as exc:
        raise UnknownTypeError(f"{package}/msg/{name}: no Python class ({exc})") from exc
