"""Overrides and sweeps by dotted name: ``shell.material.young_modulus``, ``drive.cable.stiffness``, ``voltage``.

Shell and drive parameters are the leaves of ``ShellParams`` and
``DriveParams`` under the prefixes ``shell`` and ``drive``, flattened and
rebuilt with ``cephalopod_common.parameters`` (the simulator node's
parameter names, so that a study and a ROS run speak the same names). A
rebuilt dataclass validates itself: a bad value fails with its own message.
The run-level names are ``voltage`` (V) and ``pulse_rate`` (1/s, the voltage
is then found by a root-find).

Protocols (runs.py): ``drive.*`` and ``voltage`` apply to the motor-driven
``vehicle`` only; ``shell.nominal_drive.tension_amplitude`` (F0 of the
half-sine) to the ``tension`` protocol only (``protocol_error``).
"""
from __future__ import annotations

import difflib
from typing import Any

from cephalopod_common.parameters import Spec, field_spec, flatten, leaves, rebuild
from cephalopod_driver.model import DriveParams
from cephalopod_sim.shell import ShellParams

SHELL = "shell"
DRIVE = "drive"
RUN_NAMES = ("voltage", "pulse_rate")
# The shell's own calibration input: in the coupled vehicle the drive sets the tension, and the rate
# axis is pulse_rate; only its half-sine amplitude F0 is used, by the tension protocol.
UNUSED = (f"{SHELL}.nominal_drive.",)
TENSION_AMPLITUDE = f"{SHELL}.nominal_drive.tension_amplitude"

Value = bool | int | float | str


class OverrideError(ValueError):
    """An unknown parameter name or an invalid value; the message names the parameter."""


def parameter_names(shell: ShellParams, drive: DriveParams,
                    protocols: tuple[str, ...] = ("vehicle",)) -> dict[str, Value | list]:
    """Every name overridable under any of ``protocols``, with its present value (run-level names: None)."""
    amplitude = "tension" in protocols
    names: dict[str, Any] = {k: v for k, v in flatten(shell, SHELL).items()
                             if not k.startswith(UNUSED) or (amplitude and k == TENSION_AMPLITUDE)}
    if "vehicle" in protocols:
        names.update(flatten(drive, DRIVE))
    names.update({name: None for name in RUN_NAMES if name == "pulse_rate" or "vehicle" in protocols})
    return names


def parameter_specs(shell: ShellParams, drive: DriveParams) -> dict[str, Spec | None]:
    """The declaration (unit, valid set, description) of every shell and drive name."""
    return {name: field_spec(f) for prefix, params in ((SHELL, shell), (DRIVE, drive))
            for name, f, _ in leaves(params, prefix)}


def describe(name: str, value: Any, spec: Spec | None) -> str:
    """One line of ``study --list-parameters``: ``name = value (valid set, unit): description``."""
    if spec is None:
        return f"{name} = {value}"
    valid = f" ({spec.valid_text()})" if spec.valid_text() else f" {spec.unit}".rstrip()
    return f"{name} = {value}{valid}: {spec.description}"


def protocol_error(name: str, protocol: str) -> str | None:
    """Why ``name`` does not apply under ``protocol`` (None when it does)."""
    if protocol == "tension" and (name.startswith(DRIVE + ".") or name == "voltage"):
        return (f"{name}: the tension protocol prescribes the cable tension, without motor or crank "
                f"({DRIVE}.* and voltage apply to the vehicle protocol)")
    if protocol == "vehicle" and name == TENSION_AMPLITUDE:
        return f"{name}: F0 of the tension protocol's half-sine; in the vehicle the drive sets the tension"
    return None


def check_name(name: str, known: dict[str, Any]) -> None:
    """Raise OverrideError for an unknown ``name``, listing near matches."""
    if name in known:
        return
    if name.startswith(UNUSED):
        raise OverrideError(f"'{name}' is the shell's stand-alone calibration input; the rate axis is "
                            f"pulse_rate, in the vehicle the drive sets the tension (sweep voltage or "
                            f"drive.*), and the tension protocol's half-sine amplitude is "
                            f"{TENSION_AMPLITUDE}")
    leaf = name.rsplit(".", 1)[-1]
    near = [k for k in known if k.rsplit(".", 1)[-1] == leaf]
    near += [k for k in difflib.get_close_matches(name, list(known), n=5, cutoff=0.6) if k not in near]
    hint = f"; did you mean {', '.join(near)}?" if near else \
        f"; names start with {SHELL}., {DRIVE}. or are one of {', '.join(RUN_NAMES)}"
    raise OverrideError(f"unknown parameter '{name}'{hint}")


def parse_value(name: str, text: str, current: Any) -> Value:
    """``text`` as a value of the type of the parameter's present value (float for run-level names)."""
    text = text.strip()
    if isinstance(current, list):
        raise OverrideError(f"{name}: list parameters cannot be swept from the command line")
    try:
        if isinstance(current, bool):
            if text.lower() not in ("true", "false"):
                raise ValueError
            return text.lower() == "true"
        if isinstance(current, int):
            return int(text)
        if isinstance(current, str):
            return text
        return float(text)
    except ValueError:
        kind = type(current).__name__ if current is not None else "float"
        raise OverrideError(f"{name}: {text!r} is not a valid {kind}") from None


def parse_sweep(text: str, known: dict[str, Any]) -> tuple[str, list[Value]]:
    """``NAME=V1,V2,...`` -> (name, values), values typed like the parameter."""
    name, sep, values = text.partition("=")
    name = name.strip()
    if not sep or not name or not values.strip():
        raise OverrideError(f"sweep {text!r}: expected NAME=VALUE[,VALUE...], "
                            f"e.g. shell.material.young_modulus=50e3,60e3")
    check_name(name, known)
    return name, [parse_value(name, v, known[name]) for v in values.split(",")]


def apply_overrides(shell: ShellParams, drive: DriveParams,
                    overrides: dict[str, Value]) -> tuple[ShellParams, DriveParams]:
    """Copies of (shell, drive) with the dotted ``overrides`` applied and validated.

    Run-level names are ignored here; an invalid value raises OverrideError
    with the dataclass's own message.
    """
    shell_changes = {k: v for k, v in overrides.items() if k.startswith(SHELL + ".")}
    drive_changes = {k: v for k, v in overrides.items() if k.startswith(DRIVE + ".")}
    try:
        if shell_changes:
            shell = rebuild(shell, SHELL, shell_changes)
        if drive_changes:
            drive = rebuild(drive, DRIVE, drive_changes)
    except (ValueError, TypeError) as exc:
        changed = ", ".join(f"{k}={v!r}" for k, v in {**shell_changes, **drive_changes}.items())
        raise OverrideError(f"invalid parameters ({changed}): {exc}") from exc
    return shell, drive
