"""A design as the configuration files the simulator and ``study`` run unchanged.

- ``shell.yaml``: the start shell YAML with the design's shell values
  (``simulator --ros-args -p config:=shell.yaml``);
- ``driver.yaml``: the start driver YAML with its drive values;
- ``study.yaml``: a study of this design at the operating points, with the
  study's own fixed-duration settings (``study --config study.yaml``).

The files are YAML dumps of the start files' mappings with the values set
(the start files' comments are not kept: the header says where they came
from); each is read back with the model's own loader and checked to hold
the design's parameters.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from cephalopod_common.parameters import load_yaml
from cephalopod_driver.params import DriveParams
from cephalopod_sim.shell import ShellParams

from ..overrides import DRIVE, SHELL
from .problem import Problem


def _set(data: dict[str, Any], dotted: str, value: Any) -> None:
    section, key = dotted.split(".", 1)
    data.setdefault(section, {})[key] = value


def write_design(problem: Problem, values: dict[str, float], out: Path, header: str,
                 study: dict[str, Any]) -> dict[str, Path]:
    """shell.yaml, driver.yaml and study.yaml of the design ``values`` in ``out``; their paths."""
    out.mkdir(parents=True, exist_ok=True)
    shell, drive = problem.params(values)
    changes = problem.design_overrides(values)
    prefix = "# " + header.replace("\n", "\n# ") + "\n"
    files = {}
    for kind, source in ((SHELL, problem.shell_path), (DRIVE, problem.drive_path)):
        data = load_yaml(source)
        for name, value in changes.items():
            if name.startswith(kind + "."):
                _set(data, name[len(kind) + 1:], value)
        if kind == SHELL and "description" in data:
            data["description"] = f"optimised from {source.name} ({out.name})"
        path = out / f"{'shell' if kind == SHELL else 'driver'}.yaml"
        path.write_text(prefix + f"# Start file: {source.name}\n" + yaml.safe_dump(data, sort_keys=False),
                        encoding="utf-8")
        files[kind] = path
    if ShellParams.from_yaml(files[SHELL]) != shell or DriveParams.from_yaml(files[DRIVE]) != drive:
        raise RuntimeError(f"the written configurations in {out} do not hold the design's parameters")
    points = problem.points(values)
    config = {"drive": "driver.yaml", "morphologies": {"optimised": "shell.yaml"},
              ("pulse_rates" if points[0][0] == "pulse_rate" else "voltages"): [v for _, v in points],
              **study, "output": "study"}
    files["study"] = out / "study.yaml"
    files["study"].write_text(prefix + f"#   study --config {files['study'].name}  (run in this folder)\n"
                              + yaml.safe_dump(config, sort_keys=False), encoding="utf-8")
    return files
