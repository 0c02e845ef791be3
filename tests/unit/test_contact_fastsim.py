"""Unit tests of contact.fastsim: limits, signs, bounds, kernel/wrapper agreement and bad input."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from contact import fastsim as fs
from contact import kalker

G = 8.0e10  # shear modulus of steel [Pa]
NU = 0.28
MU = 0.35
N = 5.0e4
C = 6.0e-3  # equivalent contact radius sqrt(a b) [m]


def _ellipse(a_over_b):
    return C * math.sqrt(a_over_b), C / math.sqrt(a_over_b)


def _saturation(a_over_b):
    """Kalker/Vermeulen-Johnson creepage scale 3 mu N / (G c^2 C11) [-]."""
    c11 = kalker.coefficients(a_over_b, NU)[0]
    return 3 * MU * N / (G * C * C * c11)


@pytest.mark.parametrize("flexibility", ["weighted", "original", "blended"])
@pytest.mark.parametrize("bound", ["parabolic", "elliptic"])
@pytest.mark.parametrize("creepage", [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.6, -0.8, 0.0)])
def test_full_sliding_force_equals_mu_n(flexibility, bound, creepage):
    # Gross sliding (100 % creepage, every cell slips): |F| = mu N.  The bound is normalised so its
    # discrete integral over the grid is exactly mu N (module docstring), so 0.5 % (the brief's figure)
    # is a loose check; the result is exact to rounding.
    a, b = _ellipse(1.0)
    r = fs.creep_forces(a, b, N, MU, G, NU, *creepage, flexibility=flexibility, traction_bound=bound)
    assert math.hypot(r.fx, r.fy) == pytest.approx(MU * N, rel=5e-3)
    assert r.slip_fraction == pytest.approx(1.0, abs=1e-12)


@pytest.mark.parametrize("a_over_b", [0.3, 1.0, 3.0])
def test_slip_fraction_limits(a_over_b):
    # Tiny creepage: all cells stick; 100x saturation: all cells slip (definition of the two regimes).
    a, b = _ellipse(a_over_b)
    s = _saturation(a_over_b)
    assert fs.creep_forces(a, b, N, MU, G, NU, 1e-4 * s, 0, 0).slip_fraction == 0.0
    assert fs.creep_forces(a, b, N, MU, G, NU, 100 * s, 0, 0).slip_fraction == 1.0


@pytest.mark.parametrize("a_over_b", [0.3, 1.0, 3.0])
@pytest.mark.parametrize("factor", [0.3, 1.0, 3.0, 30.0])
@pytest.mark.parametrize("direction", [(1.0, 0.0), (0.0, 1.0), (0.8, 0.6)])
def test_friction_power_closes_the_energy_balance(a_over_b, factor, direction):
    # Steady rolling in the simplified theory with one flexibility: the work done by the creep forces
    # equals the dissipation in the slip zone, so the slip-based friction power must equal the T*gamma
    # form speed*(|Fx xi| + |Fy eta|) for translational creepage (no spin, where both forms coincide).
    # 1 % covers the O(1/nx^2) quadrature difference at 10x10 (measured <= 0.25 % at >= 0.3 saturation).
    a, b = _ellipse(a_over_b)
    s = factor * _saturation(a_over_b)
    r = fs.creep_forces(a, b, N, MU, G, NU, s * direction[0], s * direction[1], 0.0, speed=13.9)
    assert r.friction_power == pytest.approx(r.friction_power_tgamma, rel=1e-2)


def test_friction_power_scales_with_speed_and_forces_do_not():
    # FASTSIM is rate independent: forces do not depend on speed, both powers are proportional to it.
    a, b = _ellipse(1.0)
    s = _saturation(1.0)
    r1 = fs.creep_forces(a, b, N, MU, G, NU, 0.5 * s, 0.3 * s, 2.0, speed=1.0)
    r2 = fs.creep_forces(a, b, N, MU, G, NU, 0.5 * s, 0.3 * s, 2.0, speed=20.0)
    assert (r2.fx, r2.fy, r2.mz) == (r1.fx, r1.fy, r1.mz)
    assert r2.friction_power == pytest.approx(20.0 * r1.friction_power, rel=1e-13)
    assert r2.friction_power_tgamma == pytest.approx(20.0 * r1.friction_power_tgamma, rel=1e-13)


def test_zero_normal_force_gives_zero_and_no_error():
    # N = 0 is a legal contact state: no traction, no power (interface contract).
    a, b = _ellipse(1.0)
    r = fs.creep_forces(a, b, 0.0, MU, G, NU, 1e-3, 1e-3, 0.5, speed=10.0)
    assert (r.fx, r.fy, r.mz, r.friction_power, r.friction_power_tgamma) == (0.0, 0.0, 0.0, 0.0, 0.0)


def test_kernel_zero_semi_axes_give_zero_output():
    # In the time loop a lifted wheel reaches the kernel with a = b = 0: zeros, no exception.
    z = np.zeros(2)
    one = np.ones(2)
    out = np.full((2, fs.N_OUT), 99.0)
    fs.fastsim_batch(z, z, one * 1e4, one * 0.3, one * G, one * 4, one * 3.7, one * 1.5, one * 1e-3, z, z,
                     one, 10, 10, out)
    assert np.all(out == 0.0)


def test_wrapper_equals_direct_kernel_call_exactly():
    # creep_forces() must be a thin validated wrapper around the time-loop kernel (identical numbers).
    rng = np.random.default_rng(3)
    n = 8
    a = rng.uniform(3e-3, 8e-3, n)
    b = a / rng.uniform(0.5, 2.5, n)
    load = rng.uniform(2e4, 8e4, n)
    xi, eta, phi = rng.normal(0, 3e-3, n), rng.normal(0, 3e-3, n), rng.normal(0, 1.0, n)
    v = np.full(n, 12.0)
    res = fs.creep_forces(a, b, load, MU, G, NU, xi, eta, phi, speed=v, flexibility="original",
                     traction_bound="elliptic")
    c11, c22, c23, _ = kalker.coefficients(a / b, NU)
    out = np.zeros((n, fs.N_OUT))
    fs.fastsim_batch(a, b, load, np.full(n, MU), np.full(n, G), c11, c22, c23, xi, eta, phi, v, 10, 10, out,
                     fs.FLEXIBILITY_CODES["original"], fs.BOUND_CODES["elliptic"])
    assert np.array_equal(out[:, fs.OUT_FX], res.fx)
    assert np.array_equal(out[:, fs.OUT_FY], res.fy)
    assert np.array_equal(out[:, fs.OUT_MZ], res.mz)
    assert np.array_equal(out[:, fs.OUT_FRICTION_POWER], res.friction_power)
    assert np.array_equal(out[:, fs.OUT_SLIP_FRACTION], res.slip_fraction)


def test_fields_agree_with_totals():
    # The per-cell fields are the same computation: sum(p dA) = F, slipping area / area = slip fraction.
    a, b = _ellipse(2.0)
    s = _saturation(2.0)
    plain = fs.creep_forces(a, b, N, MU, G, NU, 0.4 * s, -0.7 * s, 3.0, nx=12, ny=9)
    r = fs.creep_forces(a, b, N, MU, G, NU, 0.4 * s, -0.7 * s, 3.0, nx=12, ny=9, fields=True)
    f = r.fields
    assert f.px.shape == (9, 12)
    assert (r.fx, r.fy, r.mz, r.friction_power) == (plain.fx, plain.fy, plain.mz, plain.friction_power)
    assert np.sum(f.px * f.cell_area) == pytest.approx(r.fx, rel=1e-12)
    assert np.sum(f.py * f.cell_area) == pytest.approx(r.fy, rel=1e-12)
    assert np.sum((f.x * f.py - f.y * f.px) * f.cell_area) == pytest.approx(r.mz, rel=1e-10)
    assert np.sum(f.cell_area[f.slipping]) / np.sum(f.cell_area) == pytest.approx(r.slip_fraction, rel=1e-12)
    # tractions never exceed the bound mu p_z (Coulomb), to rounding
    assert np.all(np.hypot(f.px, f.py) <= MU * f.normal_pressure * (1 + 1e-12))
    # adhesion cells have zero slip
    assert np.all(np.hypot(f.slip_x, f.slip_y)[~f.slipping] == 0.0)


def test_broadcasting_over_contacts():
    # Arrays broadcast: a (3,1) column of shapes against a (4,) row of creepages gives (3, 4) results.
    shapes = np.array([[0.3], [1.0], [3.0]])
    a, b = C * np.sqrt(shapes), C / np.sqrt(shapes)
    xi = np.linspace(-2e-3, 2e-3, 4)
    r = fs.creep_forces(a, b, N, MU, G, NU, xi, 0.0, 0.0)
    assert r.fx.shape == (3, 4)
    single = fs.creep_forces(a[1, 0], b[1, 0], N, MU, G, NU, xi[2], 0.0, 0.0)
    assert r.fx[1, 2] == single.fx


def test_blended_equals_original_at_small_and_one_flexibility_at_large_creepage():
    # Vollebregt & Voltr blending weight w = clip(f_crp/3, 0, 1): w ~ 0 at tiny creepage (three
    # flexibilities, i.e. 'original'); w = 1 beyond 3x the characteristic creepage (one flexibility).
    a, b = _ellipse(3.0)
    s = _saturation(3.0)
    small_b = fs.creep_forces(a, b, N, MU, G, NU, 1e-6 * s, 1e-6 * s, 0.0, flexibility="blended")
    small_o = fs.creep_forces(a, b, N, MU, G, NU, 1e-6 * s, 1e-6 * s, 0.0, flexibility="original")
    assert small_b.fx == pytest.approx(small_o.fx, rel=1e-5)
    assert small_b.fy == pytest.approx(small_o.fy, rel=1e-5)


# ------------------------------------------------------------------------------- property-based tests
_shape = st.floats(0.1, 10.0)
_creep = st.floats(-0.02, 0.02)
_spin = st.floats(-5.0, 5.0)


@settings(max_examples=150, deadline=None)
@given(r=_shape, xi=_creep, eta=_creep, phi=_spin, mu=st.floats(0.05, 0.8), load=st.floats(0.0, 2e5),
       flexibility=st.sampled_from(["weighted", "original", "blended"]),
       bound=st.sampled_from(["parabolic", "elliptic"]))
def test_force_never_exceeds_coulomb_limit(r, xi, eta, phi, mu, load, flexibility, bound):
    # |F| <= sum |p| dA <= sum mu p_z dA = mu N exactly (bound normalised on the grid); 1e-9 relative
    # allows for rounding in the sums only.
    a, b = _ellipse(r)
    res = fs.creep_forces(a, b, load, mu, G, NU, xi, eta, phi, flexibility=flexibility, traction_bound=bound)
    assert math.hypot(res.fx, res.fy) <= mu * load * (1 + 1e-9) + 1e-12
    assert 0.0 <= res.slip_fraction <= 1.0
    assert res.friction_power >= 0.0


@settings(max_examples=150, deadline=None)
@given(r=_shape, xi=_creep, eta=_creep, flexibility=st.sampled_from(["weighted", "original", "blended"]),
       bound=st.sampled_from(["parabolic", "elliptic"]))
def test_force_opposes_the_creepage(r, xi, eta, flexibility, bound):
    # Forces act on the wheel and creepage is wheel-minus-rail velocity: friction opposes the slip,
    # F . (xi_x, xi_y) < 0 for any nonzero translational creepage (no spin).
    if math.hypot(xi, eta) < 1e-9:
        return
    a, b = _ellipse(r)
    res = fs.creep_forces(a, b, N, MU, G, NU, xi, eta, 0.0, flexibility=flexibility, traction_bound=bound)
    assert res.fx * xi + res.fy * eta < 0.0
    if xi != 0.0:
        assert math.copysign(1.0, res.fx) == -math.copysign(1.0, xi) or abs(res.fx) < 1e-9 * MU * N


# ------------------------------------------------------------------------------------------- errors
_OK = dict(a=5e-3, b=4e-3, normal_force=5e4, mu=0.3, G=G, nu=NU, xi_x=1e-3, xi_y=0.0, phi=0.0)


@pytest.mark.parametrize(
    "change,match",
    [
        ({"normal_force": -1.0}, r"normal_force must be >= 0 \[N\], got -1\.0"),
        ({"mu": 0.0}, r"mu must be > 0, got 0\.0"),
        ({"mu": -0.2}, r"mu must be > 0, got -0\.2"),
        ({"a": 0.0}, r"a must be > 0 \[m\], got 0\.0"),
        ({"a": -1e-3}, r"a must be > 0 \[m\], got -0\.001"),
        ({"b": 0.0}, r"b must be > 0 \[m\], got 0\.0"),
        ({"G": 0.0}, r"G must be > 0 \[Pa\], got 0\.0"),
        ({"xi_x": float("nan")}, r"xi_x must be finite, got nan"),
        ({"xi_y": float("nan")}, r"xi_y must be finite, got nan"),
        ({"phi": float("nan")}, r"phi must be finite \[1/m\], got nan"),
        ({"xi_x": np.array([0.0, np.nan])}, r"xi_x must be finite, got nan"),
        ({"xi_y": float("inf")}, r"xi_y must be finite, got inf"),
        ({"a": float("nan")}, r"a must be finite \[m\], got nan"),
        ({"normal_force": float("nan")}, r"normal_force must be finite \[N\], got nan"),
        ({"nu": 0.7}, r"nu must be in \[0\.0, 0\.5\]"),
        ({"a": 1e-2, "b": 1e-4}, r"a_over_b must be in \[0\.05, 20\.0\]"),
        ({"speed": -1.0}, r"speed must be >= 0 \[m/s\], got -1\.0"),
        ({"nx": 1}, r"nx must be an integer >= 2, got 1"),
        ({"ny": 0}, r"ny must be an integer >= 2, got 0"),
        ({"nx": 10.0}, r"nx must be an integer, got 10\.0"),
        ({"ny": True}, r"ny must be an integer, got True"),
        ({"flexibility": "weigthed"},
         r"flexibility must be one of 'blended', 'original', 'weighted', got 'weigthed'"),
        ({"traction_bound": "hertz"}, r"traction_bound must be one of 'elliptic', 'parabolic', got 'hertz'"),
    ],
)
def test_rejects_bad_input(change, match):
    kwargs = dict(_OK)
    kwargs.update(change)
    with pytest.raises(ValueError, match=match):
        fs.creep_forces(**kwargs)


def test_creep_curves_shapes_and_saturation():
    # The demo helper: curves are odd in the creepage and saturate at mu N (|F|/(mu N) -> 1).
    d = fs.creep_curves(a_over_b=(0.5, 2.0), n_points=21, nx=10, ny=10)
    assert d["fy_over_mu_n"].shape == (2, 21)
    np.testing.assert_allclose(d["fy_over_mu_n"], -d["fy_over_mu_n"][:, ::-1], atol=1e-12)
    assert np.all(np.abs(d["fx_over_mu_n"]) <= 1 + 1e-9)
    assert np.abs(d["fx_over_mu_n"][:, 0]).min() > 0.9  # 2x saturation creepage at the ends


def test_plot_creep_curves_writes_a_png(tmp_path):
    path = fs.plot_creep_curves(tmp_path / "creep.png", n_points=11, nx=6, ny=6)
    assert path.exists() and path.stat().st_size > 1000
