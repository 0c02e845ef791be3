"""Rounded cant-ramp ends (track_models.alignment, track.cant_ramp_vertical_radius) on rigid track.

A bare linear cant ramp meets the level cant of the circular curve with a slope change of h / (2 L_t)
in each rail.  The wheel rolling over it at speed v gets a vertical velocity step v h / (2 L_t); on rigid
track it then rings on its Hertz contact spring (contact stiffness ~1.5e9 N/m against the ~1 t of
unsprung mass per wheel: ~150-200 Hz) with a force amplitude of about k_H v h / (2 L_t) / omega, some
tens of kN for R = 200 m, 120 mm cant over 40 m at 50 km/h.  In the multi-pass loop that ringing was
worn into the rail and grew into a corrugation spot at the curve entrance until the wheels hopped
(docs/status.md).  A parabolic vertical curve of radius R_v = 5000 m at each ramp end lowers the
vertical acceleration to v^2 / R_v = 0.04 m/s^2: the ringing must disappear.

The check here runs the same short curve entry twice and compares the wheel-load ripple (above ~10 Hz)
of the leading wheelset's inner wheel as it crosses the transition end.
"""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("exudyn")

from scipy.ndimage import uniform_filter1d  # noqa: E402

from contact.kernels import C_N, W_S  # noqa: E402
from cosim.assembly import build_simulation  # noqa: E402
from cosim.recording import ContactRecorder  # noqa: E402
from cosim.scenario import Scenario  # noqa: E402
from cosim.timeloop import integrate  # noqa: E402

# the R = 200 m case's ramp gradient (120 mm over 40 m) on a shorter entry: 60 mm over 20 m
TRACK = {"radius": 200.0, "cant_mm": 60.0, "tangent_length": 2.0, "transition_length": 20.0,
         "curve_length": 6.0}


def _ripple(vertical_radius: float) -> tuple[float, float]:
    """(peak wheel-load ripple within 3 m after the transition end, same on the tangent) [N]."""
    scenario = Scenario.from_dict({"name": "ramp_rounding", "track": {**TRACK,
                                   "cant_ramp_vertical_radius": vertical_radius},
                                   "operation": {"speed_kmh": 50.0}})
    sim = build_simulation(scenario)
    recorder = ContactRecorder()
    integrate(sim, scenario.run_duration, writer=recorder)
    load = recorder.contacts[:, 0, 0, :, C_N].sum(axis=1)  # wheelset 1, left (inner) wheel
    s = recorder.wheelsets[:, 0, W_S]
    steps_per_tenth = int(round(0.1 / scenario.solver.time_step))
    ripple = np.abs(load - uniform_filter1d(load, steps_per_tenth))  # above ~10 Hz
    end = TRACK["tangent_length"] + TRACK["transition_length"]
    at_kink = float(ripple[(s > end - 0.5) & (s < end + 3.0)].max())
    mid_ramp = float(ripple[(s > end - 10.0) & (s < end - 6.0)].max())
    return at_kink, mid_ramp


def test_rounded_ramp_end_does_not_ring_the_wheel():
    bare, bare_mid = _ripple(0.0)
    rounded, _ = _ripple(5000.0)
    # bare kink: v h / (2 L_t) = 13.9 * 0.06 / 40 = 21 mm/s; the wheel rings with several kN
    assert bare > 5e3 and bare > 20 * bare_mid
    # rounded: nothing left above the ramp's own ripple level
    assert rounded < 0.1 * bare
