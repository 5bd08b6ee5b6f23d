"""Result tables: CSV with every figure in SI units, Markdown with the headline figures in readable units."""
from __future__ import annotations

import csv
import math
from dataclasses import fields
from pathlib import Path

from .metrics import Metrics
from .runs import RunResult

METRIC_FIELDS = [f.name for f in fields(Metrics)]


def swept_names(results: list[RunResult]) -> list[str]:
    """Override names whose value differs between runs of one protocol (the columns that tell runs apart).

    A name set alike for every run of a protocol (e.g. the tension protocol's
    refill share) is a protocol setting, not a sweep.
    """
    swept: list[str] = []
    for protocol in dict.fromkeys(r.spec.protocol for r in results):
        runs = [dict(r.spec.overrides) for r in results if r.spec.protocol == protocol]
        for name in dict.fromkeys(n for o in runs for n in o):
            if len({o.get(name, None) for o in runs}) > 1 and name not in swept:
                swept.append(name)
    return swept


def status(result: RunResult) -> str:
    """``ok`` or the failure in a few words."""
    f = result.failure
    if f is None:
        return "ok"
    if f.kind == "diverged":
        return f"diverged at t = {f.time:.3f} s ({f.field})"
    return f.kind


def _target(result: RunResult) -> float:
    return result.spec.pulse_rate if result.spec.pulse_rate is not None else math.nan


def refill_share(result: RunResult) -> float:
    """The refill share of the thrust term the run used (its protocol's fluid setting)."""
    return result.spec.params()[0].fluid.refill_thrust_share


def write_csv(results: list[RunResult], path: Path) -> None:
    """Every run, every metric (SI), the failure if any."""
    swept = swept_names(results)
    header = (["protocol", "morphology", *swept, "refill_thrust_share", "target_pulse_rate", "input",
               "voltage", "voltage_source", "status", "failure_time", "failure_field", "failure_message"]
              + METRIC_FIELDS + ["wall_time"])
    with open(path, "w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for r in results:
            o = dict(r.spec.overrides)
            f = r.failure
            row = [r.spec.protocol, r.spec.morphology, *[o.get(n, "") for n in swept], refill_share(r),
                   _target(r), r.spec.input_label(), r.voltage, r.voltage_source,
                   "ok" if f is None else f.kind, f.time if f else "", f.field if f else "",
                   f.message if f else ""]
            row += [getattr(r.metrics, n) if r.metrics else "" for n in METRIC_FIELDS]
            writer.writerow(row + [round(r.wall_time, 3)])


# (header, Metrics field, scale to the unit in the header, format)
MARKDOWN_COLUMNS = [
    ("pulse rate (pps)", "pulse_rate", 1.0, "{:.3f}"),
    ("mean speed (cm/s)", "mean_speed", 100.0, "{:.2f}"),
    ("speed drift (cm/s)", "speed_drift", 100.0, "{:+.3f}"),
    ("volume/pulse (mL)", "contraction_volume", 1e6, "{:.1f}"),
    ("P_el (W)", "electrical_power", 1.0, "{:.3f}"),
    ("thrust power (mW)", "thrust_power", 1e3, "{:.2f}"),
    ("elastic power in (mW)", "elastic_power", 1e3, "{:.1f}"),
    ("eta eq. 23", "eta", 1.0, "{:.4f}"),
    ("eta spread", "eta_spread", 1.0, "{:.4f}"),
    ("eta raw (kappa 0)", "eta_raw", 1.0, "{:.4f}"),
    ("eta_E energy ratio", "eta_energy", 1.0, "{:.4f}"),
    ("W_e sign changes/pulse", "we_crossings", 1.0, "{:.1f}"),
    ("cost of transport", "cost_of_transport", 1.0, "{:.1f}"),
]


def _input(result: RunResult) -> str:
    """The input column: the motor's voltage source, or the prescribed tension."""
    if result.spec.protocol == "vehicle":
        return f"motor, {result.voltage_source}"
    return result.spec.input_label()


def _cell(value: float, scale: float, fmt: str) -> str:
    return "n/a" if math.isnan(value) else fmt.format(value * scale)   # NaN: e.g. no motor under tension


def markdown_table(results: list[RunResult]) -> str:
    """The headline figures of every run as a Markdown table."""
    swept = swept_names(results)
    head = ["protocol", "morphology", *swept, "refill share", "target (pps)", "input", "voltage (V)",
            *[h for h, *_ in MARKDOWN_COLUMNS], "status"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in results:
        o = dict(r.spec.overrides)
        cells = [r.spec.protocol, r.spec.morphology, *[str(o.get(n, "")) for n in swept],
                 f"{refill_share(r):g}",
                 "" if r.spec.pulse_rate is None else f"{r.spec.pulse_rate:g}", _input(r),
                 "" if math.isnan(r.voltage) else f"{r.voltage:.3f}"]
        for _, name, scale, fmt in MARKDOWN_COLUMNS:
            cells.append(_cell(getattr(r.metrics, name), scale, fmt) if r.metrics else "")
        lines.append("| " + " | ".join(cells + [status(r)]) + " |")
    return "\n".join(lines) + "\n"
