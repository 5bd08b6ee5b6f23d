"""The named load terms one by one, the worked example of docs/MODEL.md, and the one table of outputs."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from cephalopod_sim.shell import ShellModel, ShellOutputs, ShellParams, terms
from cephalopod_sim.shell.outputs import SCALAR_NAMES
from cephalopod_sim.shell.run import Recorder
from cephalopod_sim.shell.slots import TH, D, G, R, Z


def _radially_moving(params: ShellParams, speed: float) -> ShellModel:
    """The rest shape with every node moving radially outward at ``speed`` (m/s)."""
    model = ShellModel(params, n_nodes=31)
    q, v = model.state
    v[0::3] = speed
    model.set_state(q, v)
    return model


def _hand_mantle_area(model: ShellModel) -> float:
    """A_m = pi sum (r_a + r_b)(z_a - z_b) over the elements of the polygonal profile (kernels.py)."""
    q, _ = model.state
    r, z = q[0::3], q[1::3]
    return float(math.pi * np.sum((r[:-1] + r[1:]) * (z[:-1] - z[1:])))


def test_laminar_nozzle_loss_matches_the_hand_calculation() -> None:
    """Worked example: with R_lam on, the axial load gains -A_n R_lam U_dot, spread over the mantle.

    Hand calculation: a uniform radial speed c gives U_dot = c A_m (d/dt of the frustum sum), so the
    term is -A_n R_lam c A_m; the z-momentum it adds, sum_i m_i delta a_z,i, is that force.
    """
    c, R = 0.05, 2.0e6
    off = _radially_moving(ShellParams(), c)
    on = _radially_moving(ShellParams().replace(fluid={"nozzle_laminar_resistance": R}), c)
    a_off, _, d_off = (x.copy() for x in off.evaluate())
    a_on, g_on, d_on = (x.copy() for x in on.evaluate())
    area = _hand_mantle_area(on)
    assert g_on[G.UDOT] == pytest.approx(c * area, rel=1e-12)
    expected = -ShellParams().fluid.nozzle_area * R * c * area
    assert d_on[D.nozzle_laminar_force] == pytest.approx(expected, rel=1e-12)
    assert d_off[D.nozzle_laminar_force] == 0.0
    assert abs(expected) > 0.1 * abs(d_on[D.thrust])          # a visible effect, not a rounding
    p, grid = on.params, on.grid
    area_density = 2.0 * p.material.density * p.material.half_thickness
    node_mass = (1.0 + p.fluid.added_mass_coefficient) * area_density * 2.0 * math.pi * grid.r0 * grid.wnode
    momentum = float(np.sum(node_mass * (a_on[1::3] - a_off[1::3])))
    assert momentum == pytest.approx(expected, rel=1e-9)
    assert np.allclose(a_on[0::3], a_off[0::3], rtol=0.0, atol=1e-12) and np.allclose(a_on[2::3], a_off[2::3])
    assert on.outputs().nozzle_laminar_force == pytest.approx(expected, rel=1e-12)


def test_jet_thrust_and_drag_terms_are_eq_18_and_16() -> None:
    model = ShellModel(ShellParams(), n_nodes=31)
    Pv, f = model._P, model.params.fluid
    Gv = np.zeros(len(G))
    Gv[G.UDOT], Gv[G.V], Gv[G.AREF] = -2e-3, 0.1, 3e-3
    assert terms.jet_thrust(Gv, Pv) == pytest.approx(f.water_density * f.nozzle_loss_coefficient * 4e-6
                                                     / f.nozzle_area)
    Gv[G.UDOT] = 2e-3     # refill: only the share acts
    assert terms.jet_thrust(Gv, Pv) == pytest.approx(-f.refill_thrust_share * f.water_density
                                                     * f.nozzle_loss_coefficient * 4e-6 / f.nozzle_area)
    drag = -0.5 * f.water_density * f.drag_coefficient * 3e-3 * 0.1 * 0.1
    assert terms.drag_force(Gv, Pv) == pytest.approx(drag)


def test_cable_term_pulls_the_band_inward_with_the_whole_tension() -> None:
    model = ShellModel(ShellParams(), n_nodes=31)
    model.set_cable_tension(12.0)
    q, v = (x.reshape(-1, 3) for x in model.state)
    a, Dv = np.zeros_like(q), np.zeros(len(D))
    terms.cable_load(q, v, model._P, model._mesh, a, Dv)
    assert Dv[D.cable_tension] == pytest.approx(12.0)
    assert np.sum(a[:, R]) == pytest.approx(-12.0) and np.all(a[:, R] <= 0.0)
    assert not np.any(a[:, Z]) and not np.any(a[:, TH])


def test_internal_resultants_vanish_at_rest_and_restore_a_stretch() -> None:
    model = ShellModel(ShellParams(), n_nodes=31)
    q, v = (x.reshape(-1, 3) for x in model.state)
    a, Dv = np.zeros_like(q), np.zeros(len(D))
    terms.internal_resultants(q, v, model._P, model._mesh, a, Dv, True)
    assert np.max(np.abs(a)) < 1e-9 and Dv[D.elastic_energy] == pytest.approx(0.0, abs=1e-15)
    q[:, R] *= 1.01                     # a uniform hoop stretch: stored energy, inward restoring forces
    a[:] = 0.0
    terms.internal_resultants(q, v, model._P, model._mesh, a, Dv, True)
    assert Dv[D.elastic_energy] > 0.0 and np.sum(a[:, R]) < 0.0


def test_every_declared_output_reaches_shell_outputs_and_the_traces() -> None:
    names = [f.name for f in dataclasses.fields(ShellOutputs)]
    assert names == [*SCALAR_NAMES, "r", "z"]
    model = ShellModel(ShellParams(), n_nodes=31)
    model.set_cable_tension(10.0)
    model.advance(0.01)
    out = model.outputs()
    rec = Recorder()
    rec.record(out, True)
    assert set(SCALAR_NAMES) <= set(rec.arrays())
    assert out.t == pytest.approx(0.01) and out.cable_tension == pytest.approx(10.0)
    assert out.thrust_power == pytest.approx(out.thrust * out.velocity)


def test_a_negative_laminar_resistance_is_refused_by_name() -> None:
    from cephalopod_common.parameters import ParameterError
    with pytest.raises(ParameterError, match="fluid.nozzle_laminar_resistance"):
        ShellModel(ShellParams().replace(fluid={"nozzle_laminar_resistance": -1.0}))


def test_every_declared_output_reaches_mantle_state_and_the_vehicle_trace() -> None:
    from std_msgs.msg import Header

    from cephalopod_driver.params import DriveParams
    from cephalopod_sim.ros_messages import mantle_state
    from cephalopod_sim.vehicle import CoupledVehicle

    vehicle = CoupledVehicle(ShellParams(), DriveParams(), n_nodes=31)
    trace = vehicle.run(0.1, 6.0)   # one sample per exchange
    exchanges = round(0.1 / (vehicle.coupling_step * vehicle.substeps))
    assert all(len(getattr(trace, name)) == exchanges for name in SCALAR_NAMES)
    assert np.allclose(trace.cable_tension, trace.tension) and len(trace.window(5, 10).thrust) == 5
    out = vehicle.shell.outputs()
    msg = mantle_state(out, Header())
    values = dict(zip(msg.diagnostic_names, msg.diagnostic_values, strict=True))
    assert list(msg.diagnostic_names) == list(SCALAR_NAMES)
    assert values["nozzle_laminar_force"] == 0.0 and values["thrust"] == out.thrust == msg.thrust


def test_every_load_parameter_has_a_slot_the_model_fills() -> None:
    """The parameter slots come from ShellParams' declarations: each float field of the load sections."""
    from cephalopod_common.parameters import leaves
    from cephalopod_sim.shell.slots import KERNEL_SECTIONS, P

    params = ShellParams().replace(fluid={"nozzle_laminar_resistance": 3e5}, boundary={"fa_plus": 2.5})
    model = ShellModel(params, n_nodes=21)
    filled = 0
    for name, f, value in leaves(params):
        if name.split(".")[0] in KERNEL_SECTIONS and isinstance(value, float):
            assert model._P[getattr(P, f.name)] == value, name
            filled += 1
    assert filled >= 15
    assert model._P[P.nozzle_laminar_resistance] == 3e5 and model._P[P.fa_plus] == 2.5
