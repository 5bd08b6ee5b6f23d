"""All parameters of the drive train, read from YAML and validated.

The YAML file has one mapping per part (``motor``, ``amplifier``,
``gearhead``, ``crank``, ``cable``) with SI values; the ``node`` section
belongs to the ROS wrapper (``NodeParams``). Unknown sections
or keys and out-of-range values raise ParameterError naming the dotted key.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from .cable import CableParams
from .crank import CrankParams
from .gearhead import GearheadParams
from .motor import AmplifierParams, MotorParams
from .validation import ParameterError, spec, validate

DRIVE_SECTIONS: dict[str, type] = {
    "motor": MotorParams,
    "amplifier": AmplifierParams,
    "gearhead": GearheadParams,
    "crank": CrankParams,
    "cable": CableParams,
}
NODE_SECTION = "node"


def read_yaml(path: str | Path) -> dict[str, Any]:
    """The top-level mapping of a parameter file; unknown sections are rejected."""
    try:
        with open(path, encoding="utf-8") as handle:
            data = yaml.safe_load(handle) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ParameterError(str(path), f"cannot read the parameter file: {exc}") from exc
    if not isinstance(data, dict):
        raise ParameterError(str(path), "the parameter file must hold a mapping of sections")
    for name in data:
        if name not in DRIVE_SECTIONS and name != NODE_SECTION:
            raise ParameterError(str(name), f"unknown section; expected one of "
                                 f"{sorted([*DRIVE_SECTIONS, NODE_SECTION])}")
    return data


def build_section(cls: type, name: str, values: Any) -> Any:
    """Dataclass ``cls`` from the mapping ``values``; unknown keys raise ParameterError."""
    if values is None:
        values = {}
    if not isinstance(values, dict):
        raise ParameterError(name, "must be a mapping of parameter names to values")
    known = {f.name for f in dataclasses.fields(cls)}
    for key in values:
        if key not in known:
            raise ParameterError(f"{name}.{key}", f"unknown parameter; expected one of {sorted(known)}")
    return cls(**values)


@dataclass
class DriveParams:
    """Motor, amplifier, gearhead, crank and cable parameters."""

    motor: MotorParams = field(default_factory=MotorParams)
    amplifier: AmplifierParams = field(default_factory=AmplifierParams)
    gearhead: GearheadParams = field(default_factory=GearheadParams)
    crank: CrankParams = field(default_factory=CrankParams)
    cable: CableParams = field(default_factory=CableParams)

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "DriveParams":
        """From a mapping of sections (missing sections and keys take the defaults)."""
        return cls(**{name: build_section(section, name, data.get(name))
                      for name, section in DRIVE_SECTIONS.items()})

    @classmethod
    def from_yaml(cls, path: str | Path) -> "DriveParams":
        """From a YAML parameter file (its ``node`` section is ignored here)."""
        return cls.from_dict(read_yaml(path))

    def flat(self) -> dict[str, float]:
        """Every parameter as ``{"section.name": value}``."""
        return {f"{name}.{f.name}": getattr(getattr(self, name), f.name)
                for name in DRIVE_SECTIONS for f in dataclasses.fields(getattr(self, name))}


@dataclass
class NodeParams:
    """Parameters of the ROS driver node (section ``node``); times are simulated time."""

    state_rate: float = field(default=100.0, metadata=spec(1.0, 1000.0, "Hz", "motor/state and joint_states publication rate"))
    watchdog_timeout: float = field(default=0.5, metadata=spec(0.01, 60.0, "s", "0 V after no command for this long"))

    def __post_init__(self) -> None:
        validate(self, NODE_SECTION)


def node_section_from_yaml(path: str | Path) -> NodeParams:
    """The ``node`` section of a YAML parameter file."""
    return build_section(NodeParams, NODE_SECTION, read_yaml(path).get(NODE_SECTION))
