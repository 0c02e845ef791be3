"""The car with flexible wheelsets (issue 12): placement, mass properties, the contact's rim basis, statics.

Independent references: the rigid car built from the same parameters (placement, state read-out, support
loads), the parameter set's rigid wheelset ([H20] Table 6: 1539 kg, roll / spin / yaw 801 / 104 / 814
kg m^2), the FE model's own degrees of freedom (`WheelsetFE` shapes: hub translation, rim tilt, rim
spin) and Mohr's integral of the stepped Euler-Bernoulli axle for the journal deflection.
"""

from __future__ import annotations

import math

import exudyn as exu
import numpy as np
import pytest

from cosim.errors import ScenarioError
from cosim.scenario import VehicleSpec
from quantities import ParameterError
from track_models.alignment import Alignment
from vehicle_models.car import (
    _flexible_wheelset_model,
    add_linear_support,
    build_car,
    static_modal_coordinates,
    support_forces,
)
from vehicle_models.parameter_sets import by_name
from vehicle_models.wheelset import WheelsetHandle
from vehicle_models.wheelset_fe import DEFAULT_AXLE, RBY, RBZ, RPHI, RU, SteelParams, V, W

SPEED = 50.0 / 3.6  # [m/s]
PARAMS = by_name("btype_guangzhou", "AW2")
STRAIGHT = Alignment(50.0, 0.0, 0.0, math.inf)


def _car(model, speed=SPEED, alignment=STRAIGHT, support=False):
    mbs = exu.SystemContainer().AddSystem()
    car = build_car(mbs, PARAMS, alignment, 30.0, speed, wheelset_model=model)
    if support:
        add_linear_support(mbs, car, preload=True, spin_stiffness=1e3)
    mbs.Assemble()
    return mbs, car


@pytest.fixture(scope="module")
def curved_cars():
    """Both cars on a canted curve (R 300 m), so that the placement is not trivially the identity."""
    alignment = Alignment(10.0, 20.0, 40.0, 300.0, cant=0.1)
    return {model: _car(model, alignment=alignment) for model in ("rigid", "flexible")}


def test_flexible_car_is_placed_and_read_out_as_the_rigid_car(curved_cars):
    (mbs_r, rigid), (mbs_f, flex) = curved_cars["rigid"], curved_cars["flexible"]
    assert flex.wheelset_model == "flexible" and len(flex.flexible_wheelsets) == 4 and len(flex.housings) == 4
    for wr, wf in zip(rigid.wheelsets, flex.wheelsets, strict=True):
        np.testing.assert_allclose(mbs_f.GetNodeParameter(wf.node, "referenceCoordinates"),
                                   mbs_r.GetNodeParameter(wr.node, "referenceCoordinates"), atol=1e-12)
        np.testing.assert_allclose(mbs_f.GetNodeOutput(wf.node, exu.OutputVariableType.AngularVelocity),
                                   mbs_r.GetNodeOutput(wr.node, exu.OutputVariableType.AngularVelocity),
                                   atol=1e-12)
        np.testing.assert_allclose(mbs_f.GetNodeOutput(wf.node, exu.OutputVariableType.Velocity),
                                   mbs_r.GetNodeOutput(wr.node, exu.OutputVariableType.Velocity), atol=1e-12)
        # the contact's marker: a MarkerNodeRigid at the frame origin (axle centre)
        marker = mbs_f.GetMarker(wf.marker)
        assert str(marker["markerType"]).endswith("NodeRigid") and int(marker["nodeNumber"]) == wf.node
        modal = mbs_f.GetNodeOutput(wf.modal_node, exu.OutputVariableType.Coordinates)
        np.testing.assert_array_equal(modal, 0.0)
    assert flex.coordinate_indices()["wheelsets"].shape == (4, 6)
    sr, sf = rigid.state(), flex.state()
    for name in ("position", "velocity", "rotation", "angular_velocity", "yaw", "roll", "spin_rate"):
        np.testing.assert_allclose(getattr(sf, name), getattr(sr, name), atol=1e-12, err_msg=name)
    np.testing.assert_allclose(sf.spin_rate, SPEED / PARAMS.wheel_radius, rtol=1e-3)  # + the curve/cant rates
    np.testing.assert_allclose(flex.wheel_centres(), rigid.wheel_centres(), atol=1e-12)
    tr, tf = rigid.track_relative(), flex.track_relative()
    np.testing.assert_allclose(tf.lateral, tr.lateral, atol=1e-12)
    np.testing.assert_allclose(flex.body_positions(), rigid.body_positions(), atol=1e-12)
    # the handles the contact adapter is given
    handles = flex.wheelset_handles()
    assert [h.modal_node for h in handles] == [w.modal_node for w in flex.wheelsets]
    assert all(h.rim_basis.shape == (2, 6, flex.flexible_wheelsets[0].n_modes) for h in handles)
    assert all(h.modal_node is None and h.rim_basis is None for h in rigid.wheelset_handles())


def _assembly(mbs, car, i):
    """(mass, first moment, inertia about the frame origin) of wheelset i + its housing, body frame."""
    ws, housing = car.wheelsets[i], car.housings[i]
    m = mbs.GetObjectParameter(ws.body, "mass")
    c = np.asarray(mbs.GetObjectParameter(ws.body, "centerOfMass"))
    j = np.asarray(mbs.GetObjectParameter(ws.body, "inertia"))  # about the frame origin
    spin = j[1, 1] - m * (c @ c - c[1] ** 2)  # about the axis through the centre of mass
    mh = mbs.GetObjectParameter(housing.body, "mass")
    jh = np.diag(np.asarray(mbs.GetObjectParameter(housing.body, "inertia"))[:3])  # about its centre
    r = ws.reference_rotation.T @ (housing.reference_position - ws.reference_position)
    total = m + mh
    first = m * c + mh * r
    inertia = j + jh + mh * (r @ r * np.eye(3) - np.outer(r, r))
    centre = first / total
    about_centre = inertia - total * (centre @ centre * np.eye(3) - np.outer(centre, centre))
    return total, centre, about_centre, spin


def test_each_wheelset_assembly_has_the_rigid_wheelsets_mass_and_inertia(curved_cars):
    """FFRF body + housing share = [H20] wheelset (mass, roll, yaw); the spinning part's spin = 104 kg m^2."""
    mbs, car = curved_cars["flexible"]
    body = PARAMS.wheelset
    for i in range(4):
        total, centre, inertia, spin = _assembly(mbs, car, i)
        assert total == pytest.approx(body.mass, rel=5e-3)
        assert inertia[0, 0] == pytest.approx(body.inertia[0], rel=5e-3)  # roll
        assert inertia[2, 2] == pytest.approx(body.inertia[2], rel=5e-3)  # yaw
        assert spin == pytest.approx(body.inertia[1], rel=5e-3)  # only the rotating parts spin
    # the car's total mass: the rigid car's (the parameter set's total)
    masses = [mbs.GetObjectParameter(b.body, "mass") for b in (car.car_body, *car.bogies, *car.housings)]
    masses += [mbs.GetObjectParameter(w.body, "mass") for w in car.wheelsets]
    assert sum(masses) == pytest.approx(PARAMS.total_mass, rel=1e-6)


def test_manchester_wheelset_assembly_mass_and_inertia():
    """The other parameter set (r0 = 0.46 m, 1813 kg, 1120 / 112 / 1120 kg m^2) calibrates, assembles."""
    params = by_name("manchester_vehicle1", None)
    mbs = exu.SystemContainer().AddSystem()
    car = build_car(mbs, params, STRAIGHT, 30.0, 0.0, wheelset_model="flexible", wheelset_max_frequency=300.0)
    mbs.Assemble()
    total, _, inertia, spin = _assembly(mbs, car, 0)
    assert total == pytest.approx(params.wheelset.mass, rel=5e-3)
    assert (inertia[0, 0], spin, inertia[2, 2]) == pytest.approx(params.wheelset.inertia, rel=5e-3)
    assert car.flexible_wheelsets[0].wheel_radius == params.wheel_radius
    assert np.all(car.flexible_wheelsets[0].frequencies < 300.0)


def test_rim_basis_is_the_fe_rim_motion_moved_to_the_taping_circle_centre():
    """rim_basis rows from the FE dofs of each mode: hub (V, W), rim axial RU, rim tilt (RBY, RBZ), spin RPHI.

    Point on the axle line at y = +-b0, the rim rigid about its centre at y = +-plane (offset d):
    x = W - RBY d, y = RU, z = V + RBZ d; rotation (x, y, z) = (RBZ, RPHI, RBY) (FE local axes: axle,
    up, forward). The torsion mode turns the rims in opposite senses with the FE's ratio.
    """
    fe, _, cloud = _flexible_wheelset_model(PARAMS.wheelset.mass, tuple(PARAMS.wheelset.inertia),
                                            PARAMS.wheel_radius, 1000.0)
    mbs, car = _car("flexible", speed=0.0)
    basis = car.wheelsets[0].rim_basis
    freqs, shapes = fe.modes(1000.0)
    shapes = shapes[:, freqs > 1.0]
    assert basis.shape == (2, 6, shapes.shape[1])
    b0 = PARAMS.contact_semi_spacing
    for k, (side, sign) in enumerate((("left", 1.0), ("right", -1.0))):
        hub, rim = 6 * fe.wheel_node[side], fe.rim_dof[side]
        d = sign * b0 - fe.nodes[fe.wheel_node[side]]
        expected = np.stack([shapes[hub + W] - shapes[rim + RBY] * d, shapes[rim + RU],
                             shapes[hub + V] + shapes[rim + RBZ] * d, shapes[rim + RBZ],
                             shapes[rim + RPHI], shapes[rim + RBY]])
        scale = np.abs(expected).max()
        np.testing.assert_allclose(basis[k], expected, atol=1e-9 * scale, rtol=0.0)
    torsion = int(np.argmax(np.abs(basis[0, 4])))  # the mode that turns the left rim most
    assert car.flexible_wheelsets[0].frequencies[torsion] == pytest.approx(74.96, abs=0.05)  # wheelset_fe.md
    ratio = basis[0, 4, torsion] / basis[1, 4, torsion]
    fe_ratio = shapes[fe.rim_dof["left"] + RPHI, torsion] / shapes[fe.rim_dof["right"] + RPHI, torsion]
    assert ratio < 0.0 and ratio == pytest.approx(fe_ratio, rel=1e-9)


def _settle(model):
    mbs, car = _car(model, speed=0.0, support=True)
    settings = exu.SimulationSettings()
    settings.staticSolver.verboseMode = 0
    settings.solution.file.write = False
    settings.staticSolver.newton.relativeTolerance = 1e-10
    if model == "flexible":
        # Exudyn 1.13.6: the Jacobian of a connector on a MarkerSuperElementRigid lacks the terms of
        # the frame's rotation; a stabilised (modified) Newton converges to the exact residual
        settings.staticSolver.stabilizerODE2term = 100.0
        settings.staticSolver.newton.maxIterations = 500
    mbs.SolveStatic(settings)
    return mbs, car


def _mohr_journal_deflection(load: float, support: float) -> float:
    """Journal deflection [m] of the stepped Euler-Bernoulli axle (DEFAULT_AXLE), loads `load` at the
    journals (+-1.0 m), supports at +-`support`: delta = int M m / EI dy over one half (unit-load method)."""
    ends = np.array([e for e, _ in DEFAULT_AXLE])
    diameters = np.array([d for _, d in DEFAULT_AXLE])
    y = np.linspace(0.0, 1.0, 100001)
    ei = SteelParams().youngs_modulus * math.pi * diameters[np.minimum(np.searchsorted(ends, y), 3)] ** 4 / 64
    moment = np.where(y < support, 1.0 - support, 1.0 - y)  # per unit load
    return load * float(np.trapezoid(moment**2 / ei, y))


def test_static_car_on_the_linear_support_sinks_by_the_journal_deflection():
    """Same support loads; car body and bogies lower by the axle's journal deflection (Mohr bracket)."""
    results = {model: _settle(model) for model in ("rigid", "flexible")}
    (mbs_r, rigid), (mbs_f, flex) = results["rigid"], results["flexible"]
    fr, ff = support_forces(mbs_r, rigid), support_forces(mbs_f, flex)
    assert ff[:, 2].sum() == pytest.approx(fr[:, 2].sum(), rel=1e-6)  # the same weight
    assert fr[:, 2].sum() == pytest.approx(PARAMS.total_mass * flex.gravity, rel=1e-9)
    difference = flex.body_positions() - rigid.body_positions()
    # journals carry (m_body / 8 + m_bogie / 4) g and the axlebox's weight; the wheel load enters the
    # axle between the wheel plane (hub seat, y = 0.71 m) and the taping circle (b0): the two bound it
    fe = _flexible_wheelset_model(PARAMS.wheelset.mass, tuple(PARAMS.wheelset.inertia), PARAMS.wheel_radius,
                                  1000.0)[0]
    load = (PARAMS.car_body.mass / 8.0 + PARAMS.bogie_frame.mass / 4.0 + fe.params.axlebox_mass)
    load *= flex.gravity
    plane = float(flex.flexible_wheelsets[0].wheel_planes["left"])
    low, high = (_mohr_journal_deflection(load, a) for a in (PARAMS.contact_semi_spacing, plane))
    assert 2.5e-4 < low < high < 4.0e-4  # ~0.29 and ~0.37 mm
    for row in difference[:3]:  # car body, bogie 1, bogie 2
        assert 0.95 * low <= -row[2] <= 1.05 * high
        assert np.abs(row[:2]).max() < 0.2 * low  # horizontal: the housing's pitch reaction, gear asymmetry
    np.testing.assert_allclose(rigid.body_positions()[:3], [b.reference_position for b in rigid.bodies[:3]],
                               atol=1e-9)  # the rigid car is preloaded in equilibrium
    # rim_basis under this load against Exudyn's own rim kinematics: the support's rim marker
    # (MarkerSuperElementRigid; its offset to b0 is added in the frame, so the rigid rim's material
    # point at b0 is P_marker + (A_marker - A_frame) d)
    out = exu.OutputVariableType
    b0 = PARAMS.contact_semi_spacing
    tilt = []
    for i, (ws, fw) in enumerate(zip(flex.wheelsets, flex.flexible_wheelsets, strict=True)):
        position = np.asarray(mbs_f.GetNodeOutput(ws.node, out.Position))
        frame = np.asarray(mbs_f.GetNodeOutput(ws.node, out.RotationMatrix)).reshape(3, 3)
        modal = np.asarray(mbs_f.GetNodeOutput(ws.modal_node, out.Coordinates))
        for k, (side, sign) in enumerate((("left", 1.0), ("right", -1.0))):
            marker = int(mbs_f.GetObject(flex.connectors["support"][2 * i + k])["markerNumbers"][1])
            rim = np.asarray(mbs_f.GetMarkerOutput(marker, out.RotationMatrix)).reshape(3, 3)
            d = np.array([0.0, sign * b0 - fw.wheel_planes[side], 0.0])
            material = np.asarray(mbs_f.GetMarkerOutput(marker, out.Position)) + (rim - frame) @ d
            expected = position + frame @ (np.array([0.0, sign * b0, 0.0]) + ws.rim_basis[k, :3] @ modal)
            np.testing.assert_allclose(material, expected, rtol=0.0, atol=1e-7)  # 2nd order: 2e-8 m
            relative = frame.T @ rim
            theta = 0.5 * np.array([relative[2, 1] - relative[1, 2], relative[0, 2] - relative[2, 0],
                                    relative[1, 0] - relative[0, 1]])
            np.testing.assert_allclose(theta, ws.rim_basis[k, 3:] @ modal, rtol=0.0, atol=1e-8)
            tilt.append(abs(theta[0]))
    assert min(tilt) > 5e-4  # the rims tilt with the axle's slope at the seats (~1 mrad): theta x d counts
    # the quasi-static modal solution (inertia relief) with the solve's wheel loads at the support's point
    solved = np.array([mbs_f.GetNodeOutput(w.modal_node, out.Coordinates) for w in flex.wheelsets])
    predicted = static_modal_coordinates(flex, ff[:, 2].reshape(4, 2), wheel_point="rim_centre")
    np.testing.assert_allclose(predicted, solved, rtol=0.0, atol=1e-2 * np.abs(solved).max())
    # wheel loads at the taping circles: journal minus taping-circle centre = Mohr with supports at b0
    q0 = static_modal_coordinates(flex)[0]
    journal = flex.flexible_wheelsets[0].point_sets["journal_left"][0]
    sag = flex.wheelsets[0].rim_basis[0, 2] @ q0 - flex.flexible_wheelsets[0].mode_basis[3 * journal + 2] @ q0
    assert sag == pytest.approx(low, rel=0.05)


def test_rolling_housing_follows_the_gear_section_without_spinning():
    """5 ms of free rolling at 50 km/h (no support): the axles spin at v / r0, the housing shares do not,
    and each housing's axle direction stays that of the gear section (frame rotation x elastic rotation
    of the gear point set, a rigid fit of its FE points), i.e. the revolute bearing holds."""
    from vehicle_models.wheelset_ffrf import _rigid_fit

    mbs, car = _car("flexible")
    settings = exu.SimulationSettings()
    settings.timeIntegration.numberOfSteps, settings.timeIntegration.endTime = 50, 0.005
    settings.timeIntegration.verboseMode = 0
    settings.solution.file.write = False
    mbs.SolveDynamic(settings)
    out = exu.OutputVariableType
    spin = SPEED / PARAMS.wheel_radius
    np.testing.assert_allclose(car.state().spin_rate, spin, rtol=1e-4)
    for ws, flex, housing in zip(car.wheelsets, car.flexible_wheelsets, car.housings, strict=True):
        frame = np.asarray(mbs.GetNodeOutput(ws.node, out.RotationMatrix)).reshape(3, 3)
        points = flex.point_sets["gear"]
        rows = np.concatenate([np.arange(3 * k, 3 * k + 3) for k in points])
        fit = _rigid_fit(flex.reference_positions[points] - flex.reference_positions[points[0]])
        theta = fit[3:] @ flex.mode_basis[rows] @ mbs.GetNodeOutput(ws.modal_node, out.Coordinates)
        gear_axle = frame @ (np.array([0.0, 1.0, 0.0]) + np.cross(theta, [0.0, 1.0, 0.0]))
        rotation = np.asarray(mbs.GetNodeOutput(housing.node, out.RotationMatrix)).reshape(3, 3)
        assert np.linalg.norm(theta) > 1e-5  # the axle does bend (primary preload, no support)
        np.testing.assert_allclose(rotation[:, 1], gear_axle / np.linalg.norm(gear_axle), atol=1e-8)
        omega = np.asarray(mbs.GetNodeOutput(housing.node, out.AngularVelocity))
        assert abs(omega @ rotation[:, 1]) < 1e-2 * spin


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"wheelset_model": "elastic"},
     r"\[vehicle\] wheelset_model must be one of rigid, flexible; got 'elastic'"),
    ({"wheelset_max_frequency": -5.0}, r"\[vehicle\] wheelset_max_frequency must be > 0 \[Hz\], got -5.0"),
])
def test_scenario_rejects_bad_wheelset_keys(kwargs, message):
    with pytest.raises(ScenarioError, match=message):
        VehicleSpec(**kwargs)
    assert VehicleSpec().wheelset_model == "rigid" and VehicleSpec().wheelset_max_frequency == 1000.0


def test_bad_input_names_the_value():
    mbs = exu.SystemContainer().AddSystem()
    with pytest.raises(ParameterError, match="wheelset_model.*'beam'"):
        build_car(mbs, PARAMS, STRAIGHT, 30.0, 0.0, wheelset_model="beam")
    with pytest.raises(ParameterError, match=r"wheelset_max_frequency must be > 0 \[Hz\], got 0"):
        build_car(mbs, PARAMS, STRAIGHT, 30.0, 0.0, wheelset_model="flexible", wheelset_max_frequency=0.0)
    basis = np.zeros((2, 6, 3))
    with pytest.raises(ValueError, match="modal_node and rim_basis go together"):
        WheelsetHandle(node=0, marker=0, modal_node=1)
    with pytest.raises(ValueError, match=r"rim_basis must have shape \(2, 6, n_modes >= 1\), got \(6, 2"):
        WheelsetHandle(node=0, marker=0, modal_node=1, rim_basis=np.zeros((6, 2, 3)))
    bad = basis.copy()
    bad[1, 2, 0] = np.nan
    with pytest.raises(ValueError, match="rim_basis must be finite"):
        WheelsetHandle(node=0, marker=0, modal_node=1, rim_basis=bad)
    with pytest.raises(ValueError, match="modal_node must be a node number >= 0, got -1"):
        WheelsetHandle(node=0, marker=0, modal_node=-1, rim_basis=basis)
    with pytest.raises(ValueError, match="the car has rigid wheelsets"):
        static_modal_coordinates(build_car(exu.SystemContainer().AddSystem(), PARAMS, STRAIGHT, 30.0, 0.0))
    handle = WheelsetHandle(node=0, marker=0, modal_node=1, rim_basis=basis)
    assert handle.n_modes == 3 and not handle.rim_basis.flags.writeable


def test_motor_inertia_option_adds_the_reflected_rotor_at_the_gear():
    """vehicle.wheelset_motor_inertia: the car's FE wheelset with the rotor's reflected inertia J i^2 at the
    gear: the spin inertia grows by exactly that (mass, roll and yaw unchanged) and the first torsion mode,
    gear and wheels against each other, drops (75.0 -> 72.4 Hz, docs/wheelset_fe.md)."""
    args = (PARAMS.wheelset.mass, tuple(PARAMS.wheelset.inertia), PARAMS.wheel_radius, 1000.0)
    plain = _flexible_wheelset_model(*args)[0]
    motor = _flexible_wheelset_model(*args, True)[0]
    a, b = plain.mass_properties(), motor.mass_properties()
    added = plain.params.motor_reflected_inertia
    assert added > 0.0
    assert b["mass"] == pytest.approx(a["mass"], rel=1e-12)
    assert b["spin"] - a["spin"] == pytest.approx(added, rel=1e-9)
    assert b["roll"] == pytest.approx(a["roll"], rel=1e-12) and b["yaw"] == pytest.approx(a["yaw"], rel=1e-12)
    f_plain = plain.modes(200.0)[0]
    f_motor = motor.modes(200.0)[0]
    first = lambda f: float(f[f > 1.0][0])  # noqa: E731 - the lowest elastic mode (torsion)
    assert first(f_plain) == pytest.approx(75.0, abs=0.3)
    assert first(f_motor) == pytest.approx(72.4, abs=0.3)
