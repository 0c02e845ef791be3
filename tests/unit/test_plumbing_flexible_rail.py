"""Parameter plumbing of the flexible rail: the scenario's support reaches the rails in the loop (issue 15).

A scenario with every support key at a NON-default value (sleeper_spacing 0.7 m, fastener_kz 55 MN/m,
fastener_ky 20 MN/m, fastener_cz 120 kN s/m, fastener_cy 90 kN s/m, rail_section UIC60) is built by
``cosim.assembly.build_simulation`` (no time integration); the rails it puts into the loop
(``Simulation.rail``) are compared with references built here from the numbers themselves:

* statics: the static rail deflection under one wheel load, swept over a sleeper bay, against a
  ``track_models.DiscreteTrack`` built in this test with d_f = 0.7 m, k_z, k_y and UIC60 (its point
  stiffness at midspan and over a sleeper; the FE static solution, independent of the modal reduction
  and of the scenario-to-rail mapping under test).  A rail that kept the 0.6 m default spacing, or
  stretched the spacing by 5 %, changes these deflections by 12 % / 3.7 % (Winkler decay length
  ~ (k/d_f)^(-1/4)) and breaks their 0.7 m period.  Checked for both rail models of the scenario
  (track.rail_model: the default moving window of sleeper bays and the full-length rail);
* damping (full-length rail): the step compliance that the implicit contact solve uses depends on c_z,
  c_y (the trapezoidal rule's K + 2C/dt + 4M/dt^2); it is compared with a ``FlexibleRail`` built here
  from a ``FlexibleRailParams`` holding the scenario's numbers, and shown to differ from the default
  damping's.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim import Scenario
from cosim.assembly import build_simulation
from track_models import DiscreteTrack
from track_models.flexible_rail import FlexibleRail, FlexibleRailParams
from track_models.params import DEFAULT_TRACK
from track_models.sections import UIC60

SPACING, KZ, KY, CZ, CY = 0.7, 55e6, 20e6, 120e3, 90e3  # all != the defaults (track_models.params)
MARGIN = 3.0  # [m] rail beyond the wheels' path: > 3 decay lengths (0.8 m) from every load used here
WHEEL_LOAD, LATERAL_LOAD = 70e3, 20e3  # [N] a metro wheel load and a curving lateral force


def test_the_scenario_values_are_not_the_defaults():
    # the plumbing checks below only mean something if every value differs from its default
    defaults = (DEFAULT_TRACK.sleeper_spacing, DEFAULT_TRACK.kz, DEFAULT_TRACK.ky, DEFAULT_TRACK.cz,
                DEFAULT_TRACK.cy)
    assert all(v != d for v, d in zip((SPACING, KZ, KY, CZ, CY), defaults, strict=True))


def _scenario_rail(rail_model: str):
    scenario = Scenario.from_dict({
        "name": "plumbing_flexible",
        "track": {"tangent_length": 3.0, "transition_length": 0.0, "curve_length": 0.0, "radius": "straight",
                  "cant": 0.0, "flexible": True, "rail_section": "UIC60", "sleeper_spacing": SPACING,
                  "fastener_kz": KZ, "fastener_ky": KY, "fastener_cz": CZ, "fastener_cy": CY,
                  "rail_length_margin": MARGIN, "rail_model": rail_model},
        "solver": {"start": "rest", "distance": 1.0},
    })
    assert scenario.track.rail_section == "UIC60" and UIC60.name == "UIC60"
    return build_simulation(scenario).rail


@pytest.fixture(scope="module")
def rail():
    """The full-length rail (track.rail_model = "full"), as _reference_rail builds it (issue 10 H5)."""
    return _scenario_rail("full")


@pytest.fixture(scope="module", params=["window", "full"])
def any_rail(request):
    """Both rail models of the scenario: the default moving window of sleeper bays and the full rail."""
    return _scenario_rail(request.param)


@pytest.fixture(scope="module")
def reference_track():
    # 30 bays of 0.7 m: the load at the middle bay is 10 m (12 decay lengths) from the hinged ends
    return DiscreteTrack(section=UIC60, sleeper_spacing=SPACING, n_bays=30, kz=KZ, cz=CZ, ky=KY, cy=CY)


def _positions(rail, s_load: float) -> np.ndarray:
    """Wheel contacts (n_ws, 2): wheelset 1 at s_load, the others 2-3 m away (unloaded here; 2.5 decay
    lengths, and their zero force adds nothing anyway)."""
    s = s_load + np.array([0.0, 2.0, -2.0, -3.0])
    lo, hi = rail.s_range
    assert lo <= s.min() and s.max() <= hi  # on the rail (a wrong spacing also changes its length)
    return np.column_stack([s, s])


def _static_sweep(rail) -> tuple[np.ndarray, np.ndarray]:
    """Static vertical (left rail) and lateral (right rail) deflection under wheelset 1, at 41 positions
    0.035 m apart (two bays of 0.7 m)."""
    lo, hi = rail.s_range
    start = 0.5 * (lo + hi) - 0.7
    vertical, lateral = [], []
    for s in start + SPACING / 20.0 * np.arange(41):
        forces = np.zeros((4, 2, 2))  # on the rail, (F_y, F_z); a wheel load is a negative F_z
        forces[0, 0, 1] = -WHEEL_LOAD
        forces[0, 1, 0] = LATERAL_LOAD
        static = rail.set_static(_positions(rail, s), forces)
        vertical.append(static[0, 0, 1])
        lateral.append(static[0, 1, 0])
    return np.array(vertical), np.array(lateral)


@pytest.fixture(scope="module")
def sweep(any_rail):
    return _static_sweep(any_rail)


def test_flexible_rail_vertical_static_deflection_follows_scenario_sleeper_spacing_kz_and_section(
    sweep, reference_track
):
    vertical, _ = sweep
    midspan = -WHEEL_LOAD / reference_track.point_stiffness(reference_track.midspan_position())
    sleeper = -WHEEL_LOAD / reference_track.point_stiffness(reference_track.sleeper_position())
    # the sweep passes midspan (largest deflection) and the sleeper (smallest) within 0.0175 m, where the
    # deflection line is flat (quadratic, ~1e-4 relative); the modal rail with static correction is the
    # FE solution (1e-9 measured); 0.1 % bounds both, against 3.7 % for a 5 % wrong spacing
    assert vertical.min() == pytest.approx(midspan, rel=1e-3)
    assert vertical.max() == pytest.approx(sleeper, rel=1e-3)


def test_flexible_rail_lateral_static_deflection_follows_scenario_sleeper_spacing_ky_and_section(
    sweep, reference_track
):
    _, lateral = sweep
    midspan = LATERAL_LOAD / reference_track.point_stiffness(reference_track.midspan_position(), "lateral")
    sleeper = LATERAL_LOAD / reference_track.point_stiffness(reference_track.sleeper_position(), "lateral")
    # as above, 0.1 % (the lateral midspan/sleeper contrast is 5 %)
    assert lateral.max() == pytest.approx(midspan, rel=1e-3)
    assert lateral.min() == pytest.approx(sleeper, rel=1e-3)


def test_flexible_rail_static_deflection_repeats_with_the_scenario_sleeper_period(sweep):
    vertical, lateral = sweep
    for u in (vertical, lateral):
        contrast = u.max() - u.min()
        # u(s + 0.7 m) = u(s) for a rail on fasteners every 0.7 m (20 sweep points per bay); 1e-6 of the
        # midspan/sleeper contrast is float rounding of the modal sums; a 0.735 m spacing shifts the
        # pattern by 5 % of a period: ~15 % of the contrast
        assert np.max(np.abs(u[20:] - u[:21])) < 1e-6 * contrast
        assert contrast > 0.01 * np.max(np.abs(u))  # the support is discrete: a contrast to check


def _reference_rail(rail, cz: float, cy: float) -> FlexibleRail:
    lo, hi = rail.s_range
    params = FlexibleRailParams(section=UIC60, sleeper_spacing=SPACING, kz=KZ, cz=cz, ky=KY, cy=cy,
                                radius=math.inf, direction="left", s_start=lo + MARGIN, s_end=hi - MARGIN,
                                margin=MARGIN, time_step=7e-5)
    return FlexibleRail(params)


def test_flexible_rail_step_compliance_follows_scenario_fastener_damping(rail):
    lo, hi = rail.s_range
    positions = _positions(rail, 0.5 * (lo + hi))
    compliances = []
    for model in (rail, _reference_rail(rail, CZ, CY), _reference_rail(rail, DEFAULT_TRACK.cz,
                                                                       DEFAULT_TRACK.cy)):
        model.begin_step(positions)
        # rows du_y/dF_y (0) and du_z/dF_z (1) of the end-of-step response: the state-independent part of
        # the implicit rail-contact relation (track_models.flexible_rail)
        compliances.append(model.compliance[:, :2].copy())
    scenario, same, default = compliances
    # the same rail from the same numbers: identical up to float rounding (1e-9)
    np.testing.assert_allclose(scenario, same, rtol=1e-9, atol=0.0)
    # and the damping matters: the default c_z, c_y change the one-step compliance by ~3 % (measured)
    for row in range(2):
        change = np.max(np.abs(default[:, row] - same[:, row])) / np.max(np.abs(same[:, row]))
        assert change > 1e-2
