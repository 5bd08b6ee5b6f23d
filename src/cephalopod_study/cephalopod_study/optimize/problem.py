"""The optimisation problem: the start design, the design variables, the objectives and the constraints.

Read from a YAML file (paths relative to it; SI units)::

    shell: ../../cephalopod_sim/config/prototype.yaml   # the start design (the reference of the report)
    drive: ../../cephalopod_driver/config/driver.yaml
    compare: {modified: ../../cephalopod_sim/config/modified.yaml}   # tabled beside the best (optional)
    pulse_rates: [0.8, 1.05, 1.3]      # 1/s, the operating points (voltage root-found), or
    voltages: [6.0, 8.0]               # V
    variables:                         # dotted names as `study --sweep`: [low, high]
      shell.geometry.sphere_radius: [0.025, 0.045]
      drive.crank.max_stroke: [0.016, 0.030]
      profile.r2: [0.020, 0.045]       # a control point's radius of the points profile (below)
    profile: {z: [0.123, 0.09, 0.045, 0.0], r: [0.0027, 0.031, 0.031, 0.031]}   # optional: the
                                       # mantle as a cubic spline through these [r, z] (apex end first)
    objectives: [cost_of_transport]    # one, or two for a Pareto front; each the mean over the points
    constraints:                       # any of:
      inner_volume: [330e-6, 350e-6]   # m^3 at rest, within the band
      current_rms: 1.24                # A, the motor's continuous current, at the most
      max_tension: 40.0                # N, the cable bundle's, at the most
      min_band_radius: 0.004           # m, the band's smallest radius at maximum contraction, at least
    overrides: {shell.material.young_modulus: 60e3}   # applied to every design
    search: {sampler: tpe, trials: 300, batch: 2, seed: 0}     # search.Search
    evaluation: {n_nodes: 21, confirm_nodes: 63, ...}          # evaluate.Settings
    output: ../../../docs/optimize

A divergence, an unreachable pulse rate or a run without steady pulses is
the constraint ``no_failure``, always on. A variable named ``voltage`` or
``pulse_rate`` is the operating point itself (then no axis is given).
"""
from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from cephalopod_common.parameters import build
from cephalopod_driver.params import DriveParams
from cephalopod_sim.shell import ShellParams

from ..config import ConfigError, typed_overrides
from ..overrides import (
    RUN_NAMES,
    OverrideError,
    StartModel,
    Value,
    apply_overrides,
    check_name,
    parameter_names,
    parameter_specs,
    read_setup,
)
from .evaluate import Settings
from .search import Search

KEYS = ("shell", "drive", "compare", "pulse_rates", "voltages", "variables", "profile", "objectives",
        "constraints", "overrides", "search", "evaluation", "output")
# Objective: the Metrics field averaged over the operating points, and its direction.
OBJECTIVES = {"cost_of_transport": "minimize", "eta": "maximize", "eta_energy": "maximize",
              "mean_speed": "maximize"}
# Constraint: its kind (a band, an upper or a lower limit) and unit.
CONSTRAINTS = {"inner_volume": ("band", "m^3"), "current_rms": ("max", "A"), "max_tension": ("max", "N"),
               "min_band_radius": ("min", "m")}
PROFILE_PREFIX = "profile.r"


class ProblemError(ValueError):
    """An invalid optimisation set-up; the message names the key."""


@dataclass(frozen=True)
class Variable:
    """A design variable: a dotted parameter name (or ``profile.rN``) and its bounds."""

    name: str
    low: float
    high: float
    start: float | None   # the start design's value (None: not defined, e.g. a run-level name)


@dataclass
class Problem(StartModel):
    """A parsed optimisation problem."""

    compare: dict[str, Path]
    rate_axis: tuple[str, list[float]] | None
    variables: list[Variable]
    profile: dict[str, list[float]] | None
    objectives: list[str]
    constraints: dict[str, Any]
    overrides: dict[str, Value] = field(default_factory=dict)
    search: Search = field(default_factory=Search)
    settings: Settings = field(default_factory=Settings)
    output: Path | None = None

    @property
    def directions(self) -> list[str]:
        return [OBJECTIVES[o] for o in self.objectives]

    def points(self, values: dict[str, float]) -> list[tuple[str, float]]:
        """The operating points of a design: [("pulse_rate" or "voltage", value), ...]."""
        for name in RUN_NAMES:
            if name in values:
                return [(name, float(values[name]))]
        assert self.rate_axis is not None   # load_problem: an axis or a run-level variable
        return [(self.rate_axis[0], v) for v in self.rate_axis[1]]

    def design_overrides(self, values: dict[str, float]) -> dict[str, Any]:
        """The dotted shell./drive. overrides of a design (the profile as shell.geometry.points)."""
        changes: dict[str, Any] = {**self.overrides}
        changes.update({k: v for k, v in values.items() if k not in RUN_NAMES and not k.startswith(PROFILE_PREFIX)})
        if self.profile is not None:
            radii = list(self.profile["r"])
            for k, v in values.items():
                if k.startswith(PROFILE_PREFIX):
                    radii[int(k[len(PROFILE_PREFIX):])] = float(v)
            changes["shell.geometry.kind"] = "points"
            changes["shell.geometry.points"] = [[r, z] for r, z in zip(radii, self.profile["z"], strict=True)]
        return changes

    def params(self, values: dict[str, float]) -> tuple[ShellParams, DriveParams]:
        """The design's (shell, drive), validated (OverrideError names the parameter)."""
        return apply_overrides(self.shell, self.drive, self.design_overrides(values))

    def start_values(self) -> dict[str, float]:
        """The start design's value of every variable that has one."""
        return {v.name: v.start for v in self.variables if v.start is not None}

    def fingerprint(self) -> str:
        """A hash of everything the search depends on (a changed problem starts a fresh search)."""
        data = {"shell": repr(self.shell), "drive": repr(self.drive), "axis": self.rate_axis,
                "variables": [asdict(v) for v in self.variables], "profile": self.profile,
                "objectives": self.objectives, "constraints": self.constraints, "overrides": repr(self.overrides),
                "search": repr(self.search), "settings": repr(self.settings)}
        return hashlib.sha256(json.dumps(data, sort_keys=True, default=str).encode()).hexdigest()[:16]


def _number_pair(where: str, value: Any) -> tuple[float, float]:
    try:
        low, high = (float(x) for x in value)
    except (TypeError, ValueError):
        raise ProblemError(f"{where}: {value!r}; expected [low, high]") from None
    if not low < high:
        raise ProblemError(f"{where}: [{low:g}, {high:g}]; low must lie below high")
    return low, high


def _profile(where: str, data: Any) -> dict[str, list[float]] | None:
    if data is None:
        return None
    if not isinstance(data, dict) or set(data) != {"r", "z"}:
        raise ProblemError(f"{where}: a mapping {{r: [...], z: [...]}} of the control points (m)")
    try:
        r, z = [float(x) for x in data["r"]], [float(x) for x in data["z"]]
    except (TypeError, ValueError):
        raise ProblemError(f"{where}: r and z must be lists of numbers (m)") from None
    if len(r) != len(z) or len(r) < 4:
        raise ProblemError(f"{where}: r and z need the same length, at least 4 points")
    return {"r": r, "z": z}


def _constraints(where: str, data: Any) -> dict[str, Any]:
    if not isinstance(data, dict):
        raise ProblemError(f"{where}: a mapping of constraint names ({', '.join(CONSTRAINTS)}) to limits")
    result: dict[str, Any] = {}
    for name, value in data.items():
        if name not in CONSTRAINTS:
            raise ProblemError(f"{where}: unknown constraint '{name}'; one of {', '.join(CONSTRAINTS)}")
        kind, unit = CONSTRAINTS[name]
        if kind == "band":
            result[name] = _number_pair(f"{where}.{name}", value)
        else:
            try:
                result[name] = float(value)
            except (TypeError, ValueError):
                raise ProblemError(f"{where}.{name}: {value!r}; a number ({unit})") from None
    return result


def load_problem(path: str | Path, trials: int | None = None, seed: int | None = None) -> Problem:
    """Read and check an optimisation YAML; ``trials`` and ``seed`` override its search section."""
    path = Path(path)
    data = read_setup(path, KEYS, ("shell", "drive", "variables", "objectives"), ProblemError)
    base = path.parent
    shell_path, drive_path = (base / str(data["shell"])).resolve(), (base / str(data["drive"])).resolve()
    try:
        shell, drive = ShellParams.from_yaml(shell_path), DriveParams.from_yaml(drive_path)
    except (OSError, ValueError) as exc:
        raise ProblemError(f"{path}: shell/drive: {exc}") from exc
    compare = {str(k): (base / str(v)).resolve() for k, v in dict(data.get("compare") or {}).items()}
    for name, file in compare.items():
        try:
            ShellParams.from_yaml(file)
        except (OSError, ValueError) as exc:
            raise ProblemError(f"{path}: compare.{name}: {exc}") from exc
    known = parameter_specs(shell, drive)
    try:
        overrides = typed_overrides(f"{path}: overrides", data.get("overrides") or {}, known)
    except ConfigError as exc:
        raise ProblemError(str(exc)) from exc
    profile = _profile(f"{path}: profile", data.get("profile"))
    variables = []
    if not isinstance(data["variables"], dict):
        raise ProblemError(f"{path}: variables: a mapping of dotted names to [low, high]")
    start_shell, start_drive = apply_overrides(shell, drive, overrides)
    start = parameter_names(start_shell, start_drive)
    for name, bounds in data["variables"].items():
        low, high = _number_pair(f"{path}: variables.{name}", bounds)
        if name.startswith(PROFILE_PREFIX):
            index = name[len(PROFILE_PREFIX):]
            if profile is None or not index.isdigit() or int(index) >= len(profile["r"]):
                raise ProblemError(f"{path}: variables.{name}: profile.rN needs a 'profile' with a point N "
                                   f"(0 to {len(profile['r']) - 1 if profile else '-'})")
            variables.append(Variable(name, low, high, profile["r"][int(index)]))
            continue
        try:
            check_name(name, known)
        except OverrideError as exc:
            raise ProblemError(f"{path}: variables: {exc}") from exc
        value = start[name]
        if isinstance(value, (bool, str, list)):
            raise ProblemError(f"{path}: variables.{name}: a {type(value).__name__} parameter; only numbers "
                               f"are searched")
        variables.append(Variable(name, low, high, None if value is None else float(value)))
    run_level = [v.name for v in variables if v.name in RUN_NAMES]
    axes = [k for k in ("pulse_rates", "voltages") if k in data]
    if len(run_level) + len(axes) != 1:
        raise ProblemError(f"{path}: give exactly one operating axis: 'pulse_rates' (1/s), 'voltages' (V), "
                           f"or a variable named pulse_rate or voltage (found {axes + run_level or 'none'})")
    axis = None
    if axes:
        values = data[axes[0]]
        if not isinstance(values, list) or not values:
            raise ProblemError(f"{path}: {axes[0]}: a non-empty list of numbers")
        axis = ("pulse_rate" if axes[0] == "pulse_rates" else "voltage", [float(v) for v in values])
    objectives = data["objectives"] if isinstance(data["objectives"], list) else [data["objectives"]]
    bad = [o for o in objectives if o not in OBJECTIVES]
    if bad or not 1 <= len(objectives) <= 2 or len(set(objectives)) != len(objectives):
        raise ProblemError(f"{path}: objectives: {objectives!r}; one or two of {', '.join(OBJECTIVES)}")
    search_data = dict(data.get("search") or {})
    search_data.update({k: v for k, v in (("trials", trials), ("seed", seed)) if v is not None})
    try:
        search = build(Search, search_data, "search")
        settings = build(Settings, data.get("evaluation") or {}, "evaluation")
    except ValueError as exc:
        raise ProblemError(f"{path}: {exc}") from exc
    problem = Problem(path, shell_path, drive_path, shell, drive, compare, axis, variables, profile,
                      [str(o) for o in objectives], _constraints(f"{path}: constraints", data.get("constraints") or {}),
                      overrides, search, settings,
                      (base / str(data["output"])).resolve() if data.get("output") else None)
    if len(objectives) == 2 and search.sampler == "cmaes":
        raise ProblemError(f"{path}: search.sampler: cmaes optimises one objective; use tpe or nsga2 for two")
    try:   # the start design must be a valid model (a design in the bounds that is not is recorded as such)
        problem.params(problem.start_values())
    except (OverrideError, ValueError) as exc:
        raise ProblemError(f"{path}: the start design: {exc}") from exc
    return problem
