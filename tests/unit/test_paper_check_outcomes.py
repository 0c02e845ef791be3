"""`cosim check` rows with FIXED inputs of known outcome (issue 15).

Each case writes a ``summary.json`` whose one value is chosen inside or outside the row's published
tolerance (cosim.paper_check: Sec. 4.1 / Fig. 6a, Sec. 5 / Fig. 8) and asserts the status that value
must get.  The expected status is written down here, not recomputed from the rule, so a wrong paper
value, a wrong tolerance or a wrong comparison in the check fails these tests.
"""

from __future__ import annotations

import json
import math

import pytest

from cosim.check_report import FAIL, PASS
from cosim.paper_check import check

SPEED = 50.0 / 3.6  # [m/s] the paper's 50 km/h
# values inside every tolerance of the R = 200 m case (paper: 202 Hz, max G_c 3.83e-3, 0.117 mm after
# 10,000 vehicles, 71 mm wear wavelength)
GOOD = {"primary_frequency_hz": 202.0, "max_growth": 3.83e-3, "depth_per_vehicle_m": 0.117e-3 / 1e4,
        "wear_wavelength_m": 0.071}


def _summary(primary_frequency_hz, max_growth, depth_per_vehicle_m, wear_wavelength_m, radius=200.0):
    return {
        "radius_m": radius,
        "speed_m_s": SPEED,
        "sleeper_spacing_m": 0.6,
        "growth": {"general": {"primary_frequency_hz": primary_frequency_hz,
                               "wavelength_m": SPEED / primary_frequency_hz, "max_growth": max_growth}},
        "wear": {"rails": {
            "left": {"rail": "inner", "max_depth_per_vehicle_m": depth_per_vehicle_m,
                     "spectrum_peak_wavelength_m": wear_wavelength_m},
            "right": {"rail": "outer", "max_depth_per_vehicle_m": 0.5 * depth_per_vehicle_m,
                      "spectrum_peak_wavelength_m": wear_wavelength_m},
        }},
    }


def _status(tmp_path, quantity: str, **change) -> str:
    values = {**GOOD, **change}
    folder = tmp_path / "radius_R200"
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "summary.json").write_text(json.dumps(_summary(**values)))
    rows = [r for r in check(tmp_path, compute_track=False).rows if r.quantity.startswith(quantity)]
    assert len(rows) == 1, quantity
    return rows[0].status


# (row, changed input, expected status): the published tolerance (cosim.paper_check) and a value on each
# side of it, away from the edge by more than float rounding
CASES = [
    # G_c primary frequency, 202 Hz +-5 %: 211 Hz (+4.5 %) passes, 213 Hz (+5.4 %) and 190 Hz (-5.9 %) fail
    ("G_c primary frequency, R = 200 m", {"primary_frequency_hz": 211.0}, PASS),
    ("G_c primary frequency, R = 200 m", {"primary_frequency_hz": 213.0}, FAIL),
    ("G_c primary frequency, R = 200 m", {"primary_frequency_hz": 190.0}, FAIL),
    # max G_c 3.83e-3 within one decade: 3.0e-2 (x 7.8) and 4.0e-4 (/ 9.6) pass, 4.0e-2 (x 10.4) and
    # 3.5e-4 (/ 10.9) fail
    ("max G_c, R = 200 m", {"max_growth": 3.0e-2}, PASS),
    ("max G_c, R = 200 m", {"max_growth": 4.0e-4}, PASS),
    ("max G_c, R = 200 m", {"max_growth": 4.0e-2}, FAIL),
    ("max G_c, R = 200 m", {"max_growth": 3.5e-4}, FAIL),
    # wear depth after 10,000 vehicles 0.117 mm within a factor 2 (single pass x 10,000): 0.22 mm and
    # 0.06 mm pass, 0.24 mm and 0.055 mm fail
    ("inner-rail wear depth after 10,000 vehicles, R = 200 m", {"depth_per_vehicle_m": 0.22e-3 / 1e4}, PASS),
    ("inner-rail wear depth after 10,000 vehicles, R = 200 m", {"depth_per_vehicle_m": 0.06e-3 / 1e4}, PASS),
    ("inner-rail wear depth after 10,000 vehicles, R = 200 m", {"depth_per_vehicle_m": 0.24e-3 / 1e4}, FAIL),
    ("inner-rail wear depth after 10,000 vehicles, R = 200 m", {"depth_per_vehicle_m": 0.055e-3 / 1e4}, FAIL),
    # primary wear wavelength 71 mm within one 1/3-octave band (factor 10^0.1 = 1.259): 88 mm (x 1.24)
    # passes, 91 mm (x 1.28) and 55 mm (/ 1.29) fail
    ("primary wear wavelength, R = 200 m", {"wear_wavelength_m": 0.088}, PASS),
    ("primary wear wavelength, R = 200 m", {"wear_wavelength_m": 0.091}, FAIL),
    ("primary wear wavelength, R = 200 m", {"wear_wavelength_m": 0.055}, FAIL),
]


@pytest.mark.parametrize(("quantity", "change", "expected"), CASES)
def test_check_row_status_of_a_fixed_input(tmp_path, quantity, change, expected):
    assert _status(tmp_path, quantity, **change) == expected


def test_check_rows_of_values_inside_every_tolerance_all_pass(tmp_path):
    folder = tmp_path / "radius_R200"
    folder.mkdir()
    (folder / "summary.json").write_text(json.dumps(_summary(**GOOD)))
    report = check(tmp_path, compute_track=False)
    r200 = [r for r in report.rows if r.quantity.endswith("R = 200 m") and r.status in (PASS, FAIL)]
    assert {r.quantity.split(",")[0] for r in r200} >= {"G_c primary frequency", "max G_c",
                                                         "primary wear wavelength"}
    assert all(r.status == PASS for r in r200), [(r.quantity, r.status) for r in r200]
    assert report.passed is True


def test_check_row_values_are_the_summary_values_in_the_rows_units(tmp_path):
    folder = tmp_path / "radius_R200"
    folder.mkdir()
    (folder / "summary.json").write_text(json.dumps(_summary(**GOOD)))
    rows = {r.quantity: r for r in check(tmp_path, compute_track=False).rows}
    # mm in the table: 0.117 mm after 10,000 vehicles, 71 mm wavelength (float rounding only)
    depth = rows["inner-rail wear depth after 10,000 vehicles, R = 200 m"]
    assert depth.our_value == pytest.approx(0.117, rel=1e-12) and depth.unit == "mm"
    assert rows["primary wear wavelength, R = 200 m"].our_value == pytest.approx(71.0, rel=1e-12)
    assert math.isclose(rows["G_c primary frequency, R = 200 m"].our_value, 202.0, rel_tol=1e-12)
