"""A short curving run with the contact forces at the rail head (`track.rail_contact_point = "head"`, issue
12) against the same run on the beam axis: the solve converges, the wheel loads stay, the committed rail
state is the motion the contact saw, and the torque on the rail is the virtual work of the contact forces
at the wheels' head points."""

from __future__ import annotations

import numpy as np
import pytest

from contact.head_kernels import head_rail_forces, wheel_lever
from contact.kernels import C_N, C_TY, C_TZ
from contact.model import CouplingOptions
from cosim.assembly import build_simulation
from cosim.scenario import Scenario
from cosim.timeloop import integrate

DURATION = 0.15  # s


def _run(point: str):
    scenario = Scenario.from_dict({
        "name": f"head_{point}",
        "track": {"radius": 300.0, "cant_mm": 100.0, "tangent_length": 5.0, "transition_length": 20.0,
                  "curve_length": 200.0, "flexible": True, "rail_contact_point": point,
                  "rail_modes_max_frequency": 1500.0, "rail_length_margin": 6.0},
        "operation": {"speed_kmh": 50.0},
        "solver": {"start": "steady", "duration": DURATION},
    })
    sim = build_simulation(scenario, options=CouplingOptions(creep_update="per_step"), settle_time=0.02)
    stats = integrate(sim, DURATION)
    return sim, stats


@pytest.fixture(scope="module")
def runs():
    return _run("axis"), _run("head")


def test_head_run_converges_and_keeps_the_wheel_loads(runs):
    (axis, axis_stats), (head, head_stats) = runs
    assert head_stats["rail"]["not_converged"] == 0
    assert head_stats["rail"]["max_residual"] < 0.01 + 1e-12  # N, the solve's tolerance
    loads_axis = axis.model.contacts[..., C_N].sum(axis=2)
    loads_head = head.model.contacts[..., C_N].sum(axis=2)
    assert np.all(loads_head > 40e3)
    # the torsion moves the wheels' lateral support, not their loads: within 2 % of each wheel's load
    assert np.abs(loads_head - loads_axis).max() < 0.02 * loads_axis.mean()


def test_committed_rail_state_is_the_motion_the_contact_saw(runs):
    _, (head, _) = runs
    model, rail = head.model, head.model.rail
    u = rail.last_displacement  # (n, 2, 3): u_y, u_z at the shear centre, phi (head convention)
    for i in range(4):
        for side in range(2):
            e, h = wheel_lever(model.contacts, i, side, model.levers, model.fpar)
            lateral = u[i, side, 0] + h * u[i, side, 2]
            vertical = u[i, side, 1] - e * u[i, side, 2]
            for k in range(2):
                assert model.rail_motion[i, side, k, 1] == pytest.approx(lateral, abs=1e-9)
                assert model.rail_motion[i, side, k, 2] == pytest.approx(vertical, abs=1e-9)
    # the head moves more than the axis: the twist adds h phi (same sign as u_y under a lateral load)
    head_lateral = model.rail_motion[..., 0, 1]
    assert np.abs(head_lateral).max() > 1.2 * np.abs(u[..., 0]).max()


def test_rail_torque_is_the_work_of_the_wheel_forces(runs):
    _, (head, _) = runs
    model = head.model
    forces = np.zeros((4, 2, 3))
    head_rail_forces(model.contacts, model.levers, model.fpar, forces)
    for i in range(4):
        for side in range(2):
            e, h = wheel_lever(model.contacts, i, side, model.levers, model.fpar)
            fy = -model.contacts[i, side, :, C_TY].sum()
            fz = -model.contacts[i, side, :, C_TZ].sum()
            assert forces[i, side, 2] == pytest.approx(h * fy - e * fz, rel=1e-12, abs=1e-9)
            # the solve's own generalised force agrees to its tolerance (0.01 N, torque / H)
            assert model.rail_force[i, side, 2] == pytest.approx(forces[i, side, 2], abs=0.01 * 0.2)
            assert 0.09 < h < 0.125 and abs(e) < 0.04  # a point on the CHN60 head, lever in m
