"""Test support for optimize: a short, coarse problem YAML of the prototype and a CSV reader (no rclpy)."""
from __future__ import annotations

import csv
from pathlib import Path
from typing import Any

import yaml

# A short, coarse evaluation: 12 nodes, fixed 6 s runs (the brute-force grid's), the last 3 pulses averaged.
SHORT = {"n_nodes": 12, "confirm_nodes": 12, "confirm_best": 1, "min_duration": 6.0, "max_duration": 6.0,
         "probe_settle": 3.0, "window_pulses": 3, "periodic_tolerance": 0.0}


def write_problem(path: Path, shell: Path, drive: Path, **keys: Any) -> Path:
    """An optimisation YAML at ``path``: the prototype at 8 V, the crank stroke as the variable, 4 trials.

    A key replaces the default; a dict given for ``search`` or ``evaluation`` updates it instead.
    """
    data: dict[str, Any] = {
        "shell": str(shell), "drive": str(drive), "voltages": [8.0],
        "variables": {"drive.crank.max_stroke": [0.010, 0.020]}, "objectives": ["cost_of_transport"],
        "search": {"trials": 4, "batch": 2, "startup_trials": 2, "seed": 3}, "evaluation": dict(SHORT)}
    for key, value in keys.items():
        data[key] = {**data[key], **value} if isinstance(value, dict) and key in ("search", "evaluation") else value
    path.write_text(yaml.safe_dump(data))
    return path


def read_csv(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV file with a header line."""
    with path.open(encoding="utf-8") as handle:
        return list(csv.DictReader(handle))
