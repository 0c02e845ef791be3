"""Parameter plumbing of the rigid-track run: profiles, curve, cant, speed and friction reach the models.

Every key is set to a NON-default value and checked against a reference built in the test from the
number itself (issue 15):

* rail_profile (uic60 instead of chn60): the assembled contact tables against tables built here from
  ``contact.profiles.uic60()`` (the static Hertz approach under a wheel load, which differs by 7 % between
  the two rail heads);
* wheel_profile (a profile FILE, the only non-default the scenario accepts): the same comparison;
* radius and cant: the quasi-static lateral acceleration of the assembled track, from the track frame
  (heading change and tilt of the track plane, computed here) against a_q = v^2/R - g h/(2 b0)
  (EN 13803, 2 b0 = 1.5 m rail-centre distance);
* friction and speed: a short rigid run in a 250 m curve: the leading inner wheel saturates, so its
  creep force is |F| = mu N of the scenario's mu (FASTSIM's full sliding bound, Kalker 1982), and the
  logged speed is the scenario's (the speed controller's 0.5 % band, cosim.assembly).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import cosim
from contact import profiles
from contact.tables import build_contact_tables
from cosim import Scenario
from cosim.assembly import build_simulation
from cosim.log import open_run
from vehicle_models.parameter_sets import by_name

RADIUS, CANT, SPEED, FRICTION = 250.0, 0.12, 40.0 / 3.6, 0.20  # defaults: 300 m, 0.1 m, 50 km/h, 0.35
GRAVITY = 9.80665  # [m/s^2] standard gravity
RAIL_CENTRES = 1.5  # [m] 2 b0 (track_models.alignment)
WHEEL_LOAD = 60e3  # [N] a static wheel load of the car (AW2: 61.8 kN)


def _curve(**track) -> dict:
    return {
        "name": "plumbing_curve",
        "track": {"tangent_length": 0.0, "transition_length": 8.0, "curve_length": 20.0, "radius": RADIUS,
                  "cant": CANT, **track},
        "operation": {"friction": FRICTION, "speed": SPEED},
        # 1e-4 s steps (1.1 mm of travel): the rigid run resolves the creep forces' saturation; 2e-4 s fails
        # at the end of this short transition (measured)
        "solver": {"start": "steady", "distance": 10.0, "time_step": 1e-4},
    }


def _reference_tables(scenario: Scenario, wheel, rail):
    wheel_radius = by_name(scenario.vehicle.parameter_set, scenario.vehicle.load_case).wheel_radius
    return build_contact_tables(wheel, rail, rail_inclination=scenario.track.rail_inclination,
                                gauge=scenario.track.gauge, wheel_radius=wheel_radius,
                                young_modulus=scenario.contact.young_modulus,
                                poisson_ratio=scenario.contact.poisson_ratio)


@pytest.fixture(scope="module")
def uic60_curve():
    scenario = Scenario.from_dict(_curve(rail_profile="uic60"))
    return scenario, build_simulation(scenario)


def test_contact_tables_follow_scenario_rail_profile(uic60_curve):
    scenario, sim = uic60_curve
    uic = _reference_tables(scenario, profiles.s1002(), profiles.uic60())
    chn = _reference_tables(scenario, profiles.s1002(), profiles.chn60())
    built = sim.tables.static_penetration(WHEEL_LOAD)
    # the same profiles through the same table builder: equal to float rounding (1e-9)
    assert built == pytest.approx(uic.static_penetration(WHEEL_LOAD), rel=1e-9)
    # and the rail head matters: the default chn60 gives a 7 % different static approach (measured)
    assert abs(chn.static_penetration(WHEEL_LOAD) / built - 1.0) > 0.03


def test_contact_tables_follow_scenario_wheel_profile_file(tmp_path):
    # the only non-default wheel profile the scenario accepts is a file: S1002 with its flange back moved
    # by 2 mm (the same curve, another datum, contact.profiles.s1002), written as y z in mm
    wheel = profiles.s1002(flange_back_to_taping=0.072)
    path = tmp_path / "s1002_shifted.txt"
    path.write_text("\n".join(f"{y * 1e3:.6f} {z * 1e3:.6f}" for y, z in zip(wheel.y, wheel.z, strict=True)))
    scenario = Scenario.from_dict({**_curve(), "contact": {"wheel_profile": str(path)}})
    assert scenario.contact.wheel_profile != "s1002"
    sim = build_simulation(scenario)
    reference = _reference_tables(scenario, profiles.load(path, kind="wheel"), profiles.chn60())
    assert sim.tables.static_penetration(WHEEL_LOAD) == pytest.approx(
        reference.static_penetration(WHEEL_LOAD), rel=1e-9)


def test_assembled_track_gives_the_quasi_static_lateral_acceleration_of_scenario_radius_and_cant(
    uic60_curve,
):
    scenario, sim = uic60_curve
    s = 8.0 + np.array([5.0, 5.1])  # in the circular curve, past the 8 m transition
    _, rotation = sim.alignment.frame(s)
    along, normal = rotation[..., 0], rotation[..., 2]
    # curvature from the turn of the track tangent over 0.1 m, cant angle from the tilt of the plane
    curvature = math.asin(float(np.cross(along[0], along[1])[2])) / (s[1] - s[0])
    cant_angle = math.asin(float(normal[0] @ np.cross([0.0, 0.0, 1.0], along[0])))  # tilt towards the left
    lateral = sim.speed**2 * curvature * math.cos(cant_angle) - GRAVITY * math.sin(cant_angle)
    # EN 13803 a_q = v^2/R - g h / (2 b0); the exact track-plane value carries cos(phi) = 0.997 on v^2/R:
    # 1 % covers that and the 0.1 m finite difference
    assert sim.speed == pytest.approx(SPEED, rel=1e-12)
    assert curvature == pytest.approx(1.0 / RADIUS, rel=1e-3)
    assert math.sin(cant_angle) == pytest.approx(CANT / RAIL_CENTRES, rel=1e-6)
    assert lateral == pytest.approx(SPEED**2 / RADIUS - GRAVITY * CANT / RAIL_CENTRES, rel=1e-2)


def test_rigid_curve_run_saturates_at_scenario_friction_and_runs_at_scenario_speed(tmp_path):
    log = open_run(cosim.run(Scenario.from_dict(_curve()), tmp_path / "run", progress=False))
    contact = log.contact(1, "left")  # leading wheelset, inner wheel of the left-hand curve
    body = contact["s"][:, 0] > 8.5  # in the circular curve
    normal = contact["normal_force"][body, 0]
    creep = np.linalg.norm(contact["creep_force"][body, 0], axis=-1)
    # the leading inner tread slides in a 250 m curve at mu = 0.2 (measured 0.19999 mu N): FASTSIM's full
    # sliding force is mu N exactly (contact.fastsim); 0.1 % covers the per-step creep update's lag of N
    assert np.max(creep / normal) == pytest.approx(FRICTION, rel=1e-3)
    for wheelset in range(1, 5):
        for side in ("left", "right"):
            c = log.contact(wheelset, side)
            loaded = c["normal_force"] > 1e3
            ratio = np.linalg.norm(c["creep_force"], axis=-1)[loaded] / c["normal_force"][loaded]
            assert np.all(ratio <= FRICTION * (1 + 1e-3))  # Coulomb bound of the scenario's mu
    # the speed controller holds the scenario's speed within 0.5 % (cosim.assembly)
    speed = log.vehicle()["speed"]
    assert np.mean(speed) == pytest.approx(SPEED, rel=5e-3)
    log.close()
