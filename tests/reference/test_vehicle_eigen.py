"""Car eigenmodes and statics on the linear wheel-rail support (Exudyn), against closed forms and
typical ranges for metro cars."""
from __future__ import annotations

import math

import exudyn as exu
import numpy as np
import pytest

from track_models.alignment import Alignment
from vehicle_models.car import add_linear_support, build_car, support_forces
from vehicle_models.eigen import eigenmode_markdown, eigenmode_table
from vehicle_models.parameter_sets import by_name

# Typical rigid-body mode ranges of a metro / passenger car on a two-stage suspension (the issue
# #4 brief; Iwnicki (ed.), Handbook of Railway Vehicle Dynamics, CRC 2006, Ch. 6 and 9, cited
# from memory): body bounce 0.8-1.5 Hz, pitch 1-1.8 Hz, lower sway 0.5-1.2 Hz, bogie bounce and
# pitch 5-12 Hz. The B-type secondary values are estimates, so these ranges are a plausibility
# check, not a validation.
RANGES = {
    "body bounce": (0.8, 1.5),
    "body pitch": (1.0, 1.8),
    "body lower sway": (0.5, 1.2),
    "bogie bounce": (5.0, 12.0),
    "bogie pitch": (5.0, 12.0),
}


def _car(name, load_case, alignment=None, s0=30.0, preload=True, spin_stiffness=0.0):
    mbs = exu.SystemContainer().AddSystem()
    alignment = alignment or Alignment(50.0, 0.0, 0.0, math.inf)
    car = build_car(mbs, by_name(name, load_case), alignment, s0, 0.0)
    add_linear_support(mbs, car, preload=preload, spin_stiffness=spin_stiffness)
    mbs.Assemble()
    return mbs, car


def _first(table, prefix):
    rows = [r for r in table if r["label"].startswith(prefix)]
    assert rows, f"no mode labelled {prefix!r} in\n{eigenmode_markdown(table)}"
    return rows[0]


# The ranges are quoted for the rated load: checked at AW2 and for the benchmark coach; the
# empty and crush cars are checked against the mass scaling below (at AW3 the body pitch is
# 0.95 Hz, just under the range, because the air-spring stiffness is held constant over the load
# cases -- real level-controlled air springs stiffen with the load).
@pytest.mark.parametrize(("name", "load_case"), [("btype_guangzhou", "AW2"), ("manchester_vehicle1", None)])
def test_mode_frequencies_in_typical_ranges(name, load_case):
    _, car = _car(name, load_case)
    table = eigenmode_table(car, max_frequency=30.0)
    for prefix, (low, high) in RANGES.items():
        f = _first(table, prefix)["frequency"]
        assert low <= f <= high, f"{prefix} {f:.3f} Hz outside {low}-{high} Hz\n{eigenmode_markdown(table)}"
    # every body mode is found, and the two sway modes are ordered lower < upper
    for prefix in ("body yaw", "body upper sway", "body longitudinal", "bogie lateral/roll", "bogie yaw"):
        _first(table, prefix)
    assert _first(table, "body lower sway")["frequency"] < _first(table, "body upper sway")["frequency"]


def test_bounce_frequencies_match_two_stage_spring_estimates():
    # Closed forms for the AW2 B-type car on a rigid support (Wickens 2003 / any two-stage model):
    # body bounce f = sqrt(k_eff / m_body) / 2 pi with k_eff the 4 air springs in series with the
    # 8 axlebox springs; bogie bounce f = sqrt((4 k1z + 2 k2z) / m_frame) / 2 pi with the body at
    # rest. The bogie (body) mass participation the estimates ignore shifts them by < 1 %; the
    # 1e9 N/m support adds 0.2 %: tolerance 1.5 %.
    _, car = _car("btype_guangzhou", "AW2")
    p = car.params
    k1, k2 = 8 * p.primary.stiffness[2], 4 * p.secondary.stiffness[2]
    body = math.sqrt((k1 * k2 / (k1 + k2)) / p.car_body.mass) / (2 * math.pi)
    k_bogie = 4 * p.primary.stiffness[2] + 2 * p.secondary.stiffness[2]
    bogie = math.sqrt(k_bogie / p.bogie_frame.mass) / (2 * math.pi)
    table = eigenmode_table(car)
    assert _first(table, "body bounce")["frequency"] == pytest.approx(body, rel=0.015)
    assert _first(table, "bogie bounce")["frequency"] == pytest.approx(bogie, rel=0.015)


def test_body_bounce_scales_with_load_case_mass():
    # With load-independent springs the body bounce frequency scales as 1/sqrt(m_body); the bogie
    # mass participation changes the ratio by < 1 %: tolerance 1 %.
    frequency = {}
    for case in ("empty", "AW2", "AW3"):
        _, car = _car("btype_guangzhou", case)
        frequency[case] = (_first(eigenmode_table(car), "body bounce")["frequency"], car.params.car_body.mass)
    f2, m2 = frequency["AW2"]
    for case in ("empty", "AW3"):
        f, m = frequency[case]
        assert f / f2 == pytest.approx(math.sqrt(m2 / m), rel=1e-2)


def test_static_solve_wheel_loads():
    # Unloaded support: the static solver must carry the whole car. Sum of the vertical support
    # forces = total weight (global equilibrium; 0.5 % per the brief), each wheel 1/8 (symmetric
    # car on level track; 1 % per the brief).
    mbs, car = _car("btype_guangzhou", "AW2", preload=False, spin_stiffness=1e3)
    settings = exu.SimulationSettings()
    settings.staticSolver.verboseMode = 0
    settings.staticSolver.newton.relativeTolerance = 1e-10
    assert mbs.SolveStatic(settings)
    forces = support_forces(mbs, car)
    weight = car.params.total_mass * car.gravity
    assert forces[:, 2].sum() == pytest.approx(weight, rel=5e-3)
    assert forces[:, 2] == pytest.approx(np.full(8, weight / 8), rel=1e-2)


def test_car_is_built_in_static_equilibrium():
    # build_car preloads every spring with its static load: with the preloaded support the static
    # solve must not move any body (1 um tolerance: 1e-3 of the 0.06 mm support deflection).
    mbs, car = _car("btype_guangzhou", "AW3", preload=True, spin_stiffness=1e3)
    before = car.body_positions().copy()
    settings = exu.SimulationSettings()
    settings.staticSolver.verboseMode = 0
    assert mbs.SolveStatic(settings)
    assert np.max(np.abs(car.body_positions() - before)) < 1e-6
    # static deflections: primary (m_body/8 + m_frame/4) g / k1z, secondary m_body g / 4 / k2z
    p = car.params
    assert car.static_deflections["secondary_vertical"] == pytest.approx(
        p.car_body.mass * 9.81 / 4 / p.secondary.stiffness[2], rel=1e-12)


def test_car_placed_on_curve_sits_on_the_rails():
    # Each axle centre starts r0 above the track plane on the centre line and the wheelset rolls
    # with the cant; tolerance 1e-9 m (root finding of the chord lengths at 1e-12 m).
    alignment = Alignment(20.0, 40.0, 100.0, 300.0, 0.1)
    for s0 in (40.0, 75.0, 110.0):
        mbs = exu.SystemContainer().AddSystem()
        car = build_car(mbs, by_name("btype_guangzhou"), alignment, s0, 50 / 3.6)
        mbs.Assemble()
        relative = car.track_relative()
        assert np.max(np.abs(relative.lateral)) < 1e-9
        assert np.max(np.abs(relative.vertical)) < 1e-9
        assert np.max(np.abs(relative.roll)) < 1e-9
        # the chord between the two axles of a bogie equals the wheelbase
        position = car.state().position
        assert np.linalg.norm(position[0] - position[1]) == pytest.approx(2.3, abs=1e-9)
        # wheel spin omega = v / r0 about the axle (plus the axle component of the curve yaw rate,
        # v kappa sin(cant angle) < 0.01 %)
        assert car.state().spin_rate == pytest.approx(np.full(4, 50 / 3.6 / 0.42), rel=2e-4)


def test_build_car_rejects_bad_input():
    mbs = exu.SystemContainer().AddSystem()
    alignment = Alignment(50.0, 0.0, 0.0, math.inf)
    p = by_name("btype_guangzhou")
    with pytest.raises(ValueError, match=r"speed must be >= 0 \[m/s\], got -1.0"):
        build_car(mbs, p, alignment, 30.0, -1.0)
    with pytest.raises(ValueError, match=r"s0 must be finite \[m\], got nan"):
        build_car(mbs, p, alignment, math.nan, 10.0)
    with pytest.raises(ValueError, match="params must be VehicleParams"):
        build_car(mbs, {"mass": 1}, alignment, 30.0, 10.0)
    with pytest.raises(ValueError, match="alignment must be"):
        build_car(mbs, p, None, 30.0, 10.0)
    car = build_car(mbs, p, alignment, 30.0, 0.0)
    with pytest.raises(ValueError, match=r"vertical_stiffness must be > 0 \[N/m\]"):
        add_linear_support(mbs, car, vertical_stiffness=0.0)
    with pytest.raises(ValueError, match="no linear support"):
        support_forces(mbs, car)


@pytest.mark.parametrize("mode", ["symbolic", "python"])
def test_lateral_bump_stop_engages_beyond_clearance(mode):
    # A lateral force F on the body at air-spring height, static solve. Per bogie the body-bogie
    # lateral deflection y satisfies F/2 = 2 k_y2 y + k_b (y - c) once y > c (two air springs in
    # shear plus the bump stop): y = (F/2 + k_b c) / (2 k_y2 + k_b). The air-spring and anti-roll
    # couplings to roll change this by < 0.5 %: tolerance 1 %.
    mbs = exu.SystemContainer().AddSystem()
    p = by_name("btype_guangzhou", "AW2")
    car = build_car(mbs, p, Alignment(50.0, 0.0, 0.0, math.inf), 30.0, 0.0, bump_stops=mode)
    add_linear_support(mbs, car, spin_stiffness=1e3)
    import exudyn.itemInterface as eii

    force = 40e3
    marker = mbs.AddMarker(eii.MarkerBodyPosition(
        bodyNumber=car.car_body.body, localPosition=[0.0, 0.0, p.secondary.height - p.car_body.cog_height]))
    mbs.AddLoad(eii.LoadForceVector(markerNumber=marker, loadVector=[0.0, force, 0.0]))
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.staticSolver.verboseMode = 0
    settings.staticSolver.numberOfLoadSteps = 10
    assert mbs.SolveStatic(settings)
    k_y2, k_b, c = p.secondary.stiffness[1], p.secondary.bump_stop_stiffness, p.secondary.bump_stop_clearance
    expected = (force / 2 + k_b * c) / (2 * k_y2 + k_b)
    assert expected > c  # the load is chosen to close the clearance
    for number in car.connectors["bump_stop"]:
        # marker 0 is the bogie: the body moves in +y relative to it
        y = mbs.GetObjectOutput(number, exu.OutputVariableType.DisplacementLocal)[1]
        assert y == pytest.approx(expected, rel=1e-2)


def test_state_accessor_matches_exudyn_node_outputs():
    # CarModel.state reads the ODE2 vector directly (rotation-vector nodes, body-frame angular
    # velocity); it must agree with Exudyn's own node outputs after the wheelsets have spun and
    # yawed for 200 steps on a curve (round-off tolerance 1e-12).
    mbs = exu.SystemContainer().AddSystem()
    alignment = Alignment(20.0, 40.0, 100.0, 300.0, 0.1)
    car = build_car(mbs, by_name("btype_guangzhou"), alignment, 110.0, 50 / 3.6)
    mbs.Assemble()
    settings = exu.SimulationSettings()
    settings.timeIntegration.numberOfSteps = 200
    settings.timeIntegration.endTime = 0.02
    settings.timeIntegration.verboseMode = 0
    mbs.SolveDynamic(settings)
    state = car.state()
    for i, wheelset in enumerate(car.wheelsets):
        rotation = np.reshape(mbs.GetNodeOutput(wheelset.node, exu.OutputVariableType.RotationMatrix), (3, 3))
        assert state.rotation[i] == pytest.approx(rotation, abs=1e-12)
        assert state.angular_velocity[i] == pytest.approx(
            mbs.GetNodeOutput(wheelset.node, exu.OutputVariableType.AngularVelocity), abs=1e-12)
        assert state.position[i] == pytest.approx(
            mbs.GetNodeOutput(wheelset.node, exu.OutputVariableType.Position), abs=1e-12)
        assert state.velocity[i] == pytest.approx(
            mbs.GetNodeOutput(wheelset.node, exu.OutputVariableType.Velocity), abs=1e-12)
    # spin angle advanced by about omega t = 33.1 rad/s * 0.02 s (free flight, no contact torque)
    assert state.spin == pytest.approx(np.full(4, 50 / 3.6 / 0.42 * 0.02), rel=1e-2)


def test_eigenmode_table_rejects_bad_band():
    _, car = _car("btype_guangzhou", "AW2")
    with pytest.raises(ValueError, match="need max_frequency > min_frequency >= 0 Hz"):
        eigenmode_table(car, max_frequency=1.0, min_frequency=2.0)
