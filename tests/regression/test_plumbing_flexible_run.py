"""The scenario's sleeper spacing in the wheel load of a flexible run (issue 15; slow tier, ~1 min).

A wheel rolling over a rail on discrete fasteners is excited at the sleeper-passing frequency v/d_f
(paper Sec. 4.2, Remark 4): its normal load varies periodically in the travelled distance with the
period d_f.  A short run on tangent flexible track at the NON-default d_f = 0.7 m must show that period
in the leading wheel's load, not the default's 0.6 m (the build-only checks of the same plumbing are
tests/unit/test_plumbing_flexible_rail.py, in the default suite).
"""

from __future__ import annotations

import numpy as np
import pytest

import cosim
from cosim import Scenario
from cosim.log import open_run

SPACING = 0.7  # [m] != the 0.6 m default


@pytest.mark.slow
def test_flexible_run_wheel_load_repeats_with_the_scenario_sleeper_spacing(tmp_path):
    scenario = Scenario.from_dict({
        "name": "plumbing_flexible_run",
        "track": {"tangent_length": 6.0, "transition_length": 0.0, "curve_length": 0.0, "radius": "straight",
                  "cant": 0.0, "flexible": True, "sleeper_spacing": SPACING, "rail_length_margin": 4.0},
        "solver": {"start": "steady", "distance": 4.5},
    })
    log = open_run(cosim.run(scenario, tmp_path / "run", progress=False))
    contact = log.contact(1, "left")
    s = contact["s"][:, 0]
    load = contact["normal_force"].sum(axis=1)
    keep = s > 0.3  # after the first 0.3 m (the last of the steady start's transient)
    s, load = s[keep], load[keep] - load[keep].mean()
    wavelengths = np.arange(0.50, 0.90001, 0.005)
    # amplitude of the wheel-load component of each spatial period over the ~4 m record
    amplitude = np.array([2.0 * abs(np.mean(load * np.exp(-2j * np.pi * s / w))) for w in wavelengths])
    # the strongest period is the sleeper spacing: the record holds 6 periods, so the peak is located to
    # a few per cent of d_f (measured at 0.70 m, 55 N, against 0.3 N at 0.6 m); 0.02 m bounds it
    assert wavelengths[np.argmax(amplitude)] == pytest.approx(SPACING, abs=0.02)
    at_default = amplitude[np.argmin(np.abs(wavelengths - 0.6))]
    assert at_default < 0.2 * amplitude.max()  # no 0.6 m period (the default spacing) in the load
    log.close()
