"""Tests written to kill surviving mutants of `make mutate` (tools/mutate.py, issue 15).

Each test pins a documented behaviour of contact.hertz / contact.kalker that the mutation run showed no
other test pinning: the C33 extrapolation below g = 0.1 (contact.kalker docstring), the broadcasting and
scalar returns of the public functions, the record a HertzContact keeps, and the messages of the input
checks (quantities' one message form).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from contact import hertz, kalker
from contact.hertz import HertzContact


@pytest.mark.parametrize("a_over_b", [0.07, 1.0 / 0.07])
def test_kalker_c33_below_g_0_1_is_the_power_law_through_the_rows_0_1_and_0_2(a_over_b):
    # contact.kalker docstring: below g = 0.1, C33 follows the power law in g through the table rows
    # g = 0.1 and 0.2 (per tabulated nu); at the tabulated nu = 0.25 the nu-interpolation is the identity
    g = min(a_over_b, 1.0 / a_over_b)
    row = (lambda x: x) if a_over_b < 1.0 else (lambda x: 1.0 / x)  # a < b rows or b < a rows
    c33_01 = kalker.coefficients(row(0.1), 0.25)[3]
    c33_02 = kalker.coefficients(row(0.2), 0.25)[3]
    slope = math.log(c33_02 / c33_01) / math.log(2.0)
    # the same formula evaluated here; 1e-12: float rounding of the log-log line
    assert kalker.coefficients(a_over_b, 0.25)[3] == pytest.approx(c33_01 * (g / 0.1) ** slope, rel=1e-12)


def test_kalker_coefficients_broadcast_over_2d_arrays_as_scalar_calls():
    # inputs in and below the table (g < 0.1 uses the asymptotes), as a 2 x 2 array: the same numbers as
    # one call per element (exactly: the same arithmetic)
    ratios = np.array([[0.07, 0.5], [1.0 / 0.08, 3.0]])
    arrays = kalker.coefficients(ratios, 0.28)
    for k in range(4):
        assert arrays[k].shape == (2, 2)
        for i, j in np.ndindex(2, 2):
            assert arrays[k][i, j] == kalker.coefficients(float(ratios[i, j]), 0.28)[k]


def test_kalker_and_hertz_return_floats_for_scalar_inputs():
    # scalar in, Python/numpy float out (the time loop's tables and the report use them as numbers)
    assert all(isinstance(c, float) for c in kalker.coefficients(0.5, 0.28))
    contact = hertz.ellipse(1.19, 1.67, 70e3)
    for value in (contact.a, contact.b, contact.penetration, contact.p0, contact.normal_force,
                  contact.a_over_b):
        assert isinstance(value, float) and np.ndim(value) == 0
    arrays = hertz.ellipse(np.array([1.19, 2.0]), 1.67, 70e3)
    assert np.shape(arrays.a) == (2,) and np.shape(arrays.normal_force) == (2,)


def test_hertz_contact_records_its_gap_curvatures():
    for contact in (hertz.ellipse(1.19, 1.67, 70e3), hertz.from_penetration(1.19, 1.67, 1e-4)):
        assert contact.curvature_A == 1.19 and contact.curvature_B == 1.67


def test_hertz_contact_checks_its_fields():
    fields = dict(a=1e-3, b=1e-3, penetration=1e-5, p0=1e9, normal_force=1e3, curvature_A=1.0,
                  curvature_B=1.0)
    shapes = r"HertzContact fields must share one shape, got shapes \[\(\), \(2,\)\]"
    with pytest.raises(ValueError, match=shapes):
        HertzContact(**{**fields, "a": np.array([1e-3, 2e-3])}, e_star=1e11)
    with pytest.raises(ValueError, match=r"^e_star must be > 0 \[Pa\], got -1"):
        HertzContact(**fields, e_star=-1.0)
    assert HertzContact(**fields, e_star=math.inf).e_star == math.inf  # the rigid limit is allowed


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: kalker.coefficients(math.inf, 0.28), r"^a_over_b must be in \[0\.05, 20\.0\]"),
        (lambda: kalker.coefficients(0.5, math.inf), r"^nu must be in \[0\.0, 0\.5\]"),
        (lambda: hertz.hertz_coefficients(math.inf), r"^theta must be in \(0, pi/2\] rad"),
        (lambda: hertz.hertz_coefficients(math.nan), r"^theta must be .*\[rad\]"),
        (lambda: hertz.semi_axis_ratio(0.5), r"^curvature_ratio must be >= 1"),
        (lambda: hertz.ellipse(1.19, 1.67, 70e3, nu=np.array([0.28, 0.3])),
         r"^nu must be a scalar Poisson ratio, got array of shape \(2,\)"),
    ],
)
def test_input_checks_name_the_quantity_and_its_range(call, message):
    with pytest.raises(ValueError, match=message):
        call()
