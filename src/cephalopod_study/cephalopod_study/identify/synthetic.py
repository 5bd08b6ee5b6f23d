"""Synthetic tank recordings from the model with moved parameters, and the set-up to recover them.

For each pulse rate the voltage is root-found on the moved model (the
study's ``find_voltage``); the moved model then runs from rest for
``duration`` s, its displacement is sampled like a camera (``fps``, a
seeded sub-frame phase, ``pre_roll`` s at rest before the motor starts) with
Gaussian tracking noise, and written in the tank CSV format
(``tank_data.write_tank_csv``), with the motor current (noise
``current_noise``) and the contraction per pulse (noise ``volume_noise``).

    python -m cephalopod_study.identify.synthetic -o runs/synthetic --pulse-rates 0.87,1.12,1.22 \\
        --move shell.material.young_modulus=1.15 --move shell.material.shear_viscosity=0.8 \\
        --move shell.fluid.drag_coefficient=1.3 --duration 12 --n-nodes 31
    identify --config runs/synthetic/identify.yaml --output runs/synthetic/result --workers 2
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import cast

import numpy as np
import yaml

from cephalopod_driver.model import DriveParams
from cephalopod_logger.tank_data import TankData, write_tank_csv
from cephalopod_sim.shell import ShellParams
from cephalopod_sim.vehicle import CoupledVehicle

from ..metrics import steady_metrics
from ..overrides import Value, apply_overrides, check_name, parameter_names
from ..voltage import VoltageSearch, find_voltage

SHIPPED = Path(__file__).resolve().parents[3]


def make_recordings(
    out: Path,
    shell_path: Path,
    drive_path: Path,
    moves: dict[str, float],
    pulse_rates: list[float],
    duration: float,
    n_nodes: int | None,
    fps: float = 25.0,
    noise: float = 5e-4,
    current_noise: float = 0.02,
    volume_noise: float = 1e-6,
    pre_roll: float = 0.5,
    seed: int = 0,
    contraction_after: float = 2.0,
) -> tuple[list[dict], dict[str, float]]:
    """Write one tank CSV per pulse rate into ``out``; return the set-up's recordings and the true values."""
    shell, drive = ShellParams.from_yaml(shell_path), DriveParams.from_yaml(drive_path)
    known = parameter_names(shell, drive)
    truth: dict[str, float] = {}
    for name, factor in moves.items():
        check_name(name, known)
        truth[name] = cast(float, known[name]) * factor
    shell, drive = apply_overrides(shell, drive, dict[str, Value](truth))
    rng = np.random.default_rng(seed)
    entries = []
    for rate in pulse_rates:

        def vehicle() -> CoupledVehicle:
            return CoupledVehicle(shell, drive, n_nodes=n_nodes)

        voltage = find_voltage(
            vehicle, rate, min(4.0, duration / 2), duration, VoltageSearch(0.01, 8, 2)
        ).voltage
        trace = vehicle().run(duration, voltage)
        t_model = np.arange(-pre_roll + rng.uniform(0.0, 1.0 / fps), duration - 1.0 / fps, 1.0 / fps)
        x = np.interp(
            t_model, np.concatenate([[0.0], trace.t]), np.concatenate([[0.0], trace.position]), left=0.0
        )
        current = np.interp(t_model, trace.t, trace.current, left=0.0)
        data = TankData(
            t_model - t_model[0],
            x + rng.normal(0.0, noise, x.size),
            current + rng.normal(0.0, current_noise, x.size),
        )
        volume = steady_metrics(trace, contraction_after, 0.3335).contraction_volume + rng.normal(
            0.0, volume_noise
        )
        name = f"synthetic_{rate:.2f}pps"
        write_tank_csv(
            out / f"{name}.csv",
            data,
            f"synthetic tank recording from the model, {voltage:.4f} V ({rate} pps), moved: {truth}\n"
            f"{fps} fps, tracking noise {noise} m, current noise {current_noise} A, seed {seed}",
        )
        entries.append(
            {
                "name": name,
                "csv": f"{name}.csv",
                "voltage": round(float(voltage), 6),
                "contraction_volume": float(f"{volume:.4g}"),
            }
        )
    return entries, truth


def write_setup(
    out: Path,
    shell_path: Path,
    drive_path: Path,
    entries: list[dict],
    truth: dict[str, float],
    bounds: float,
    n_nodes: int | None,
) -> Path:
    """identify.yaml in ``out``: the recordings, the moved parameters to fit within start * [1/b, b]."""
    shell, drive = ShellParams.from_yaml(shell_path), DriveParams.from_yaml(drive_path)
    known = parameter_names(shell, drive)
    setup = {
        "shell": str(shell_path),
        "drive": str(drive_path),
        "recordings": entries,
        "parameters": {n: [cast(float, known[n]) / bounds, cast(float, known[n]) * bounds] for n in truth},
        "reference": truth,
        "settings": {"n_nodes": n_nodes},
    }
    path = out / "identify.yaml"
    path.write_text(
        "# Synthetic recordings (cephalopod_study.identify.synthetic); 'reference' holds the true values,\n"
        "# used by the report only.\n" + yaml.safe_dump(setup, sort_keys=False),
        encoding="utf-8",
    )
    return path


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m cephalopod_study.identify.synthetic", description=__doc__.split("\n\n")[0]
    )
    parser.add_argument("-o", "--output", type=Path, required=True)
    parser.add_argument(
        "--shell", type=Path, default=SHIPPED / "cephalopod_sim" / "config" / "prototype.yaml"
    )
    parser.add_argument(
        "--drive", type=Path, default=SHIPPED / "cephalopod_driver" / "config" / "driver.yaml"
    )
    parser.add_argument(
        "--move",
        action="append",
        default=[],
        metavar="NAME=FACTOR",
        help="true value = shipped value * FACTOR; repeatable",
    )
    parser.add_argument("--pulse-rates", default="0.87,1.12,1.22", help="1/s, comma separated")
    parser.add_argument("--duration", type=float, default=12.0, help="s of recording after the motor starts")
    parser.add_argument("--n-nodes", type=int, default=None)
    parser.add_argument("--noise", type=float, default=5e-4, help="tracking noise, m (default 0.5 mm)")
    parser.add_argument("--bounds", type=float, default=1.6, help="fit within start * [1/B, B] (default 1.6)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    try:
        moves = {name.strip(): float(factor) for name, _, factor in (m.partition("=") for m in args.move)}
        args.output.mkdir(parents=True, exist_ok=True)
        entries, truth = make_recordings(
            args.output,
            args.shell.resolve(),
            args.drive.resolve(),
            moves,
            [float(r) for r in args.pulse_rates.split(",")],
            args.duration,
            args.n_nodes,
            noise=args.noise,
            seed=args.seed,
        )
        path = write_setup(
            args.output, args.shell.resolve(), args.drive.resolve(), entries, truth, args.bounds, args.n_nodes
        )
    except (ValueError, OSError) as exc:
        print(f"synthetic: error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {len(entries)} recordings and {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
