"""VehicleBatch: each vehicle of a batch, on one thread or two, ends where its own CoupledVehicle.run ends,
bit for bit, with the run's electrical totals; a divergence stops only its own vehicle."""
from __future__ import annotations

import math

import numpy as np
import pytest

from cephalopod_common.parameters import rebuild
from cephalopod_driver.kernels import OUT as DRIVE_SLOT
from cephalopod_driver.params import DriveParams
from cephalopod_sim.shell import ShellParams
from cephalopod_sim.shell.integrator import OK
from cephalopod_sim.vehicle import SHELL_TRACE_FIELDS, CoupledVehicle, Trace
from cephalopod_sim.vehicle_batch import VehicleBatch

STIFFNESS = (6e4, 7.5e4, 9e4)   # Pa: three mantles, each its own parameters


def _vehicles(substeps: int, n_nodes: tuple[int, ...] = (21, 21, 25)) -> list[CoupledVehicle]:
    return [CoupledVehicle(ShellParams().replace(material={"young_modulus": e}), DriveParams(), n_nodes=n,
                           substeps=substeps) for e, n in zip(STIFFNESS, n_nodes, strict=True)]


@pytest.mark.parametrize(("substeps", "workers"), [(1, 1), (1, 2), (7, 2)])
def test_each_vehicle_ends_where_its_own_run_ends_with_the_runs_totals(substeps, workers) -> None:
    batch, alone = VehicleBatch(_vehicles(substeps), workers=workers), _vehicles(substeps)
    stretches = [([30, 10, 0], [9.0, 5.0, 1.0]), ([45, 20, 25], [-4.0, 11.0, 8.0]), ([25, 25, 25], [11.0, 0.0, 7.0])]
    try:
        for steps, voltages in stretches:   # 45: no multiple of K = 7; 0: that vehicle stands
            held = batch.hold(np.array(steps), np.array(voltages))
            for i, (n, voltage) in enumerate(zip(steps, voltages, strict=True)):
                assert held.steps[i] == n and held.status[i] == OK and batch.error(i) is None
                if n == 0:
                    assert held.electrical_energy[i] == 0.0
                    continue
                trace = alone[i].run(n * 1e-3, voltage)
                np.testing.assert_array_equal(held.shell[i], _end(trace))
                assert held.drive[i, DRIVE_SLOT.tension] == trace.tension[-1]
                assert held.drive[i, DRIVE_SLOT.crank_angle] == trace.crank_angle[-1]
                if substeps == 1:   # one trace sample per sub-step: its sums are the totals
                    assert held.electrical_energy[i] == pytest.approx(np.sum(trace.electrical_power) * 1e-3,
                                                                      rel=1e-12)
                    assert held.voltage_time[i] == pytest.approx(np.sum(trace.voltage) * 1e-3, rel=1e-12)
        assert np.ptp(held.shell[:, SHELL_TRACE_FIELDS.index("position")]) > 0.0   # the vehicles differ
        for i, vehicle in enumerate(alone):
            mine = batch.vehicle(i)
            np.testing.assert_array_equal(mine.shell.state[0], vehicle.shell.state[0])
            assert mine.drive.crank_angle == vehicle.drive.crank_angle and mine.t == vehicle.t
            assert mine.shell.outputs().velocity == vehicle.shell.outputs().velocity
    finally:
        batch.close()


def _end(trace: Trace) -> list[float]:
    return [getattr(trace, name)[-1] for name in SHELL_TRACE_FIELDS]


def test_reset_and_replace_keep_the_batch_in_step_with_its_vehicles() -> None:
    batch, alone = VehicleBatch(_vehicles(1)), _vehicles(1)
    batch.hold(np.full(3, 40), np.full(3, 9.0))
    batch.reset(0)
    np.testing.assert_array_equal(batch.hold(np.array([20, 0, 0]), np.full(3, 9.0)).shell[0],
                                  _end(alone[0].run(0.02, 9.0)))
    outside = batch.vehicle(1)
    outside.run(0.03, 6.0)   # stepped outside the batch, then handed back
    batch.replace(1, outside)
    alone[1].run(0.04, 9.0)
    alone[1].run(0.03, 6.0)
    after = batch.hold(np.array([0, 15, 0]), np.full(3, 4.0)).shell[1]
    np.testing.assert_array_equal(after, _end(alone[1].run(0.015, 4.0)))
    fresh = VehicleBatch(_vehicles(1)[:1])
    assert not fresh.hold(np.zeros(1, dtype=int), np.zeros(1)).drive.any()   # a drive at rest: its row is zeros
    assert np.isnan(VehicleBatch([outside]).hold(np.zeros(1, dtype=int), np.zeros(1)).drive).all()   # unknown


def test_a_divergence_stops_only_its_own_vehicle_and_bad_input_is_named() -> None:
    collapsing = CoupledVehicle(ShellParams().replace(material={"young_modulus": 6000.0}),
                                rebuild(DriveParams(), "", {"crank.max_stroke": 0.05, "crank.guide_distance": 0.08}),
                                n_nodes=21, substeps=1)
    batch = VehicleBatch([collapsing, *_vehicles(1)[:1]], workers=2)
    try:
        held = batch.hold(np.full(2, 3000), np.full(2, 12.0))
        assert held.status[0] != OK and held.steps[0] < 3000 and held.status[1] == OK and held.steps[1] == 3000
        error = batch.error(0)
        assert error is not None and error.time == batch.vehicle(0).t
        assert np.isfinite(held.shell[0]).all() and held.shell[0, SHELL_TRACE_FIELDS.index("t")] == error.time
        before = held.shell.copy()
        with pytest.raises(ValueError, match=r"vehicle 0: steps -1; a whole number of coupling steps >= 0"):
            batch.hold(np.array([-1, 2]), np.zeros(2))
        with pytest.raises(ValueError, match="vehicle 1: voltage_command must be finite, got inf"):
            batch.hold(np.full(2, 5), np.array([1.0, math.inf]))
        with pytest.raises(ValueError, match=r"shape \(2,\)"):
            batch.hold(np.full(3, 5), np.zeros(3))
        np.testing.assert_array_equal(batch.held.shell, before)   # refused before any vehicle stepped
    finally:
        batch.close()
    with pytest.raises(ValueError, match="coupling step"):
        VehicleBatch([_vehicles(1)[0], _vehicles(7)[0]])
    with pytest.raises(ValueError, match="workers"):
        VehicleBatch(_vehicles(1), workers=0)
