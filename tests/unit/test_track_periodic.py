"""Unit tests of the periodic (Floquet) rail receptance, the continuous closed form and the superharmonic
helpers: exact identities, limits, and every bad-input error path."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from track_models import analytic, periodic, superharmonic
from track_models.sections import CHN60

EI_V = CHN60.E * CHN60.I_vertical
M = CHN60.mass_per_length
D_F = 0.6


# --------------------------------------------------------------------------------------------------
# periodic.receptance: identities of the periodic structure
# --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("direction", ["vertical", "lateral"])
def test_receptance_is_periodic_and_mirror_symmetric_in_x(direction):
    # Straight rail on identical fasteners every d_f: invariant under x -> x + d_f and x -> d_f - x
    # (exact); 1e-9 allows for the 4x4 eigen-decomposition round-off.
    f = np.linspace(20.0, 2500.0, 50)
    u = periodic.receptance(f, 0.17, direction)
    assert np.allclose(periodic.receptance(f, 0.17 + 3 * D_F, direction), u, rtol=1e-9, atol=0)
    assert np.allclose(periodic.receptance(f, D_F - 0.17, direction), u, rtol=1e-9, atol=0)


@pytest.mark.parametrize("direction", ["vertical", "lateral"])
def test_receptance_is_passive(direction):
    # With exp(+i omega t), the power a point force puts in is -omega Im(U) |F|^2 / 2 >= 0 for a
    # damped structure, so Im(U) <= 0 at every frequency (tolerance: round-off of |U| ~ 1e-8 m/N).
    f = np.linspace(0.0, 3000.0, 301)
    for x in (0.0, 0.13, 0.3):
        u = periodic.receptance(f, x, direction, loss_factor=0.01)
        assert np.all(u.imag <= 1e-22)


def test_free_beam_limit_matches_closed_form():
    # With (almost) no fasteners the rail is a free infinite Euler beam, U = -(1 + i)/(4 EI beta^3)
    # (Thompson 2009, Ch. 3).  kz = 1e-3 N/m changes U by ~k/(EI beta^3) ~ 1e-12; the undamped case
    # is evaluated with omega (1 - 1e-8 i) (limiting absorption), which shifts U by 1.5e-8 relative:
    # tolerance 1e-7.
    f = np.array([50.0, 300.0, 2000.0])
    u = periodic.receptance(f, 0.21, kz=1e-3, cz=0.0)
    beta = (M * (2 * math.pi * f) ** 2 / EI_V) ** 0.25
    assert np.allclose(u, -(1 + 1j) / (4 * EI_V * beta**3), rtol=1e-7, atol=0)


def test_static_receptance_close_to_continuous_foundation():
    # At f = 0 the rail spreads the load over ~ pi/lambda = 2.8 m >> d_f, so the discretely supported
    # rail is within ~1 % of the Winkler beam with s = k/d_f (Hetenyi 1946: U = 1/(8 EI lambda^3));
    # mid-span is a little softer, above a sleeper a little stiffer.
    lam = (40e6 / D_F / (4 * EI_V)) ** 0.25
    winkler = 1 / (8 * EI_V * lam**3)
    mid = periodic.receptance(0.0, D_F / 2).real
    above = periodic.receptance(0.0, 0.0).real
    assert above < winkler < mid
    assert mid == pytest.approx(winkler, rel=0.01)
    assert above == pytest.approx(winkler, rel=0.01)


@pytest.mark.parametrize("x", [0.0, 0.11, 0.3])
def test_space_harmonic_sum_converges_to_closed_form(x):
    # The paper's Eq. (24) structure (harmonics -N..N, Brillouin-zone midpoint rule) and the
    # transfer-matrix closed form are the same receptance.  With N = 8 and 64 kappa points the
    # truncation (~N^-3) and quadrature errors are ~1e-4 below 1 kHz (measured 1.6e-4); 1e-3 bound.
    f = np.linspace(10.0, 1000.0, 100)
    exact = periodic.receptance(f, x)
    approx = periodic.receptance(f, x, n_harmonics=8, n_kappa=64)
    assert np.max(np.abs(approx - exact) / np.abs(exact)) < 1e-3


def test_space_harmonics_with_curvature_terms_match_closed_form():
    # Both evaluations must use the same sign of the odd curvature term: checked with an exaggerated
    # curvature (R = 5 m makes the 1/R terms ~1e-4 of U instead of ~1e-8) and tolerance 1e-4 < that effect.
    f = np.linspace(20.0, 1000.0, 40)
    exact = periodic.receptance(f, 0.3, radius=5.0)
    approx = periodic.receptance(f, 0.3, radius=5.0, n_harmonics=16, n_kappa=256)
    straight = periodic.receptance(f, 0.3)
    effect = np.max(np.abs(exact - straight) / np.abs(straight))
    assert effect > 5e-5
    assert np.max(np.abs(approx - exact) / np.abs(exact)) < 1e-5


def test_pinned_pinned_band_edge_is_the_simply_supported_span_frequency():
    # Mead 1970: at kappa = pi/d_f with fasteners at the nodes the bay is a simply supported span,
    # f_pp = (pi/d)^2 sqrt(EI/m)/(2 pi) = 1442.09 Hz for CHN60 at 0.6 m; exact, so 1e-8 (root finder).
    expected = (math.pi / D_F) ** 2 * math.sqrt(EI_V / M) / (2 * math.pi)
    assert periodic.pinned_pinned_frequency() == pytest.approx(expected, rel=1e-8)
    assert expected == pytest.approx(1442.09, abs=0.01)


def test_rail_on_pad_band_edge_slightly_below_continuous_value():
    # The rail bends between fasteners, which adds compliance in series with the pads: the kappa = 0
    # band edge lies below sqrt(k/(m d_f))/(2 pi) = 166.88 Hz, by (d_f/wavelength)^4-small terms
    # (measured 0.09 %); 0.5 % bound.
    continuous = math.sqrt(40e6 / (M * D_F)) / (2 * math.pi)
    edge = periodic.rail_on_pad_frequency()
    assert edge < continuous
    assert edge == pytest.approx(continuous, rel=0.005)


def test_propagation_constants_stop_and_pass_band():
    # Undamped rail (cz = 0): below the 166.7 Hz band edge every Floquet wave is evanescent (Re mu < 0
    # clearly); in the pass band above it one wave propagates, |Re mu| ~ 0 (limiting absorption 1e-8).
    mu = periodic.propagation_constants([100.0, 300.0], cz=0.0)
    assert mu.shape == (2, 2)
    assert mu[0, 0].real < -0.1
    assert abs(mu[1, 0].real) < 1e-6
    assert np.all(mu.real <= 0)


def test_beam_coefficients_transcribe_eqs_16_and_21():
    # Eq. (21): a3 = -(E I_y + M_s I_d)/R^3, a2 = -M_s I_d/R^2; Eq. (16): a2 = +E I_z/R^2.
    R = 300.0
    v = periodic.beam_coefficients(CHN60, "vertical", R)
    assert v.a4 == pytest.approx(EI_V)
    assert v.a3 == pytest.approx(-(EI_V + CHN60.G * CHN60.torsion_constant) / R**3)
    assert v.a2 == pytest.approx(-CHN60.G * CHN60.torsion_constant / R**2)
    lat = periodic.beam_coefficients(CHN60, "lateral", R, loss_factor=0.02)
    assert lat.a4 == pytest.approx(CHN60.E * CHN60.I_lateral * (1 + 0.02j))
    assert lat.a2 == pytest.approx(CHN60.E * CHN60.I_lateral * (1 + 0.02j) / R**2)
    alt = periodic.beam_coefficients(CHN60, "vertical", R, odd_term="eq17")
    assert alt.a3 == pytest.approx(-(EI_V + CHN60.G * CHN60.torsion_constant) / R**2)
    straight = periodic.beam_coefficients(CHN60, "vertical")
    assert straight.a3 == 0 and straight.a2 == 0


def test_section_like_object_is_accepted():
    # Any object with the six SI attributes works (duck typing); CHN60's own numbers give CHN60's result.
    like = SimpleNamespace(
        E=CHN60.E,
        G=CHN60.G,
        I_vertical=CHN60.I_vertical,
        I_lateral=CHN60.I_lateral,
        torsion_constant=CHN60.torsion_constant,
        mass_per_length=CHN60.mass_per_length,
    )
    f = np.array([100.0, 1000.0])
    assert np.allclose(periodic.receptance(f, 0.3, section=like), periodic.receptance(f, 0.3), rtol=1e-12)


# --------------------------------------------------------------------------------------------------
# periodic: bad input
# --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"freqs": [-1.0]}, r"freqs must be >= 0 \[Hz\], got -1.0"),
        ({"freqs": [np.nan]}, r"freqs must be finite \[Hz\], got nan"),
        ({"freqs": [[1.0, 2.0]]}, "freqs must be a scalar or 1-D array"),
        ({"freqs": "abc"}, "freqs must be a real number or array of real numbers"),
        ({"direction": "longitudinal"}, "direction must be one of 'vertical', 'lateral', got 'long"),
        ({"sleeper_spacing": 0.0}, r"sleeper_spacing must be > 0 \[m\]"),
        ({"kz": -40e6}, r"kz must be > 0 \[N/m\]"),
        ({"cz": -1.0}, r"cz must be >= 0 \[N s/m\]"),
        ({"direction": "lateral", "ky": 0.0}, r"ky must be > 0 \[N/m\]"),
        ({"direction": "lateral", "cy": -5.0}, r"cy must be >= 0 \[N s/m\]"),
        ({"radius": 0.0}, r"radius must be > 0 \[m\], got 0.0"),
        ({"radius": -300.0}, r"radius must be > 0 \[m\], got -300.0"),
        ({"loss_factor": -0.1}, "loss_factor must be >= 0, got -0.1"),
        ({"x": math.nan}, r"x must be finite \[m\], got nan"),
        ({"x": math.inf}, r"x must be finite \[m\], got inf"),
        ({"n_harmonics": 0}, "n_harmonics must be an integer >= 1, got 0"),
        ({"n_harmonics": 2.5}, "n_harmonics must be an integer, got 2.5"),
        ({"n_harmonics": True}, "n_harmonics must be an integer, got True"),
        ({"n_harmonics": 4, "n_kappa": 4}, "n_kappa must be an integer >= 8, got 4"),
        ({"odd_term": "R4"}, "odd_term must be one of 'paper', 'eq17', got 'R4'"),
        ({"section": SimpleNamespace(E=2e11)}, "lacks G, I_vertical"),
        (
            {
                "section": SimpleNamespace(
                    E=2e11,
                    G=-8e10,
                    I_vertical=3e-5,
                    I_lateral=5e-6,
                    torsion_constant=2e-6,
                    mass_per_length=60.0,
                )
            },
            r"section.G must be > 0 \[Pa\], got -8",
        ),
    ],
)
def test_receptance_bad_input(kwargs, match):
    kwargs = {"freqs": [100.0], **kwargs}
    freqs = kwargs.pop("freqs")
    with pytest.raises(ValueError, match=match):
        periodic.receptance(freqs, **kwargs)


def test_band_edge_bad_input():
    with pytest.raises(ValueError, match=r"f_max must be > 0 \[Hz\]"):
        periodic.band_edge_frequencies(-10.0)
    with pytest.raises(ValueError, match=r"resolution must be > 0 \[Hz\]"):
        periodic.band_edge_frequencies(100.0, resolution=0.0)
    with pytest.raises(ValueError, match="direction must be one of"):
        periodic.pinned_pinned_frequency("torsional")


# --------------------------------------------------------------------------------------------------
# analytic.continuous_receptance
# --------------------------------------------------------------------------------------------------
def test_continuous_static_value_is_hetenyi():
    # Hetenyi (1946): static point deflection of a Winkler beam P/(8 EI lambda^3), lambda^4 = s/(4 EI).
    s = 40e6 / D_F
    lam = (s / (4 * EI_V)) ** 0.25
    assert analytic.continuous_receptance(0.0, EI_V, M, s) == pytest.approx(
        1 / (8 * EI_V * lam**3), rel=1e-12
    )


def test_continuous_free_beam_is_thompson_closed_form():
    # s = 0: the free infinite Euler beam, U = -(1 + i)/(4 EI beta^3) (Thompson 2009, Ch. 3); exact.
    f = np.array([10.0, 500.0, 3000.0])
    beta = (M * (2 * math.pi * f) ** 2 / EI_V) ** 0.25
    u = analytic.continuous_receptance(f, EI_V, M, 0.0)
    assert np.allclose(u, -(1 + 1j) / (4 * EI_V * beta**3), rtol=1e-12, atol=0)


@pytest.mark.parametrize("frequency", [80.0, 166.0, 170.0, 400.0, 1500.0])
@pytest.mark.parametrize("distance", [0.0, 0.7])
def test_continuous_root_choice_matches_direct_fourier_integral(frequency, distance):
    # Independent check of the branch choice below and above f0 = 166.9 Hz: the integrand
    # 1/(EI xi^4 + s* - m w^2) is even and smooth on the real axis when damped, so
    # U(x) = (1/pi) int_0^inf cos(xi x)/(...) d xi, integrated numerically (QUADPACK QAGS/QAWO/QAWF).
    # quad's accuracy (~1e-10 relative here) sets the 1e-7 tolerance.
    from scipy.integrate import quad

    s, eta, c = 40e6 / D_F, 0.2, 10e3 / D_F
    w = 2 * math.pi * frequency
    s_star = s * (1 + 1j * eta) + 1j * w * c

    # Dimensionless variable q = xi / scale keeps the integrand O(1) for QUADPACK's absolute tolerances.
    scale = (abs(s_star - M * w**2) / EI_V) ** 0.25
    sigma = (s_star - M * w**2) / (EI_V * scale**4)

    def part(q, which):
        val = 1.0 / (q**4 + sigma)
        return val.real if which == 0 else val.imag

    total = 0j
    for which, unit in ((0, 1.0), (1, 1j)):
        if distance == 0.0:
            pieces = [0.0, 1.0, 3.0, 10.0, np.inf]
            value = sum(
                quad(part, a, b, args=(which,), limit=200, epsabs=1e-14, epsrel=1e-12)[0]
                for a, b in zip(pieces[:-1], pieces[1:], strict=True)
            )
        else:
            # QAWO over the resonant range q <= 4 (near-real pole at q ~ 1 above f0), QAWF for the tail.
            value = sum(
                quad(
                    part,
                    a,
                    b,
                    args=(which,),
                    weight="cos",
                    wvar=scale * distance,
                    limit=400,
                    epsabs=1e-14,
                    epsrel=1e-12,
                )[0]
                for a, b in ((0.0, 0.8), (0.8, 1.2), (1.2, 4.0))
            )
            value += quad(
                part,
                4.0,
                np.inf,
                args=(which,),
                weight="cos",
                wvar=scale * distance,
                limlst=200,
                epsabs=1e-14,
            )[0]
        total += unit * value
    expected = total / (math.pi * EI_V * scale**3)
    u = analytic.continuous_receptance(frequency, EI_V, M, s, eta=eta, c=c, distance=distance)
    assert abs(u - expected) / abs(expected) < 1e-7


def test_continuous_receptance_is_passive():
    # Im(U) <= 0 for a damped foundation (power input -omega Im(U)|F|^2/2 >= 0, exp(+i omega t)).
    f = np.linspace(0.0, 3000.0, 1001)
    u = analytic.continuous_receptance(f, EI_V, M, 40e6 / D_F, eta=0.1, c=1e4)
    assert np.all(u.imag <= 0)


@pytest.mark.parametrize(
    ("args", "kwargs", "match"),
    [
        (([-5.0], EI_V, M, 1e7), {}, r"freqs must be >= 0 \[Hz\], got -5.0"),
        (([np.nan], EI_V, M, 1e7), {}, r"freqs must be finite \[Hz\]"),
        (([10.0], 0.0, M, 1e7), {}, r"EI must be > 0 \[N m\^2\]"),
        (([10.0], EI_V, -1.0, 1e7), {}, r"m must be > 0 \[kg/m\]"),
        (([10.0], EI_V, M, -1e7), {}, r"s must be >= 0 \[N/m\^2\]"),
        (([10.0], EI_V, M, 1e7), {"eta": -0.1}, "eta must be >= 0, got -0.1"),
        (([10.0], EI_V, M, 1e7), {"c": -1.0}, r"c must be >= 0 \[N s/m\^2\]"),
        (([0.0], EI_V, M, 0.0), {}, "singular"),
    ],
)
def test_continuous_bad_input(args, kwargs, match):
    with pytest.raises(ValueError, match=match):
        analytic.continuous_receptance(*args, **kwargs)


# --------------------------------------------------------------------------------------------------
# superharmonic
# --------------------------------------------------------------------------------------------------
def test_sleeper_passing_frequency_and_harmonics():
    # Paper Sec. 4.2: 50 km/h over 0.6 m gives f = v/d_f = 23.1 Hz ("23 Hz").
    assert superharmonic.sleeper_passing_frequency(50 / 3.6, 0.6) == pytest.approx(23.148, abs=1e-3)
    h = superharmonic.harmonics(50 / 3.6, 0.6, 100.0)
    assert np.allclose(h, 23.148148 * np.arange(1, 5), rtol=1e-6)


def test_nearest_harmonic_sec6_field_case():
    # Paper Sec. 6: 60 km/h, d_f = 0.625 m -> 26.7 Hz; the 160 Hz mode is the 6th harmonic (exactly
    # 160.0 Hz with the unrounded f_p) and 75 Hz the 3rd (80 Hz, +6.7 %).
    m160 = superharmonic.nearest_harmonic(160.0, 60 / 3.6, 0.625)
    assert (m160.order, m160.harmonic_frequency) == (6, pytest.approx(160.0))
    m75 = superharmonic.nearest_harmonic(75.0, 60 / 3.6, 0.625)
    assert m75.order == 3
    assert m75.mismatch == pytest.approx(5.0)
    assert m75.mismatch_percent == pytest.approx(100 * 5 / 75)


def test_superharmonic_bad_input():
    with pytest.raises(ValueError, match=r"speed must be > 0 \[m/s\]"):
        superharmonic.sleeper_passing_frequency(0.0, 0.6)
    with pytest.raises(ValueError, match=r"sleeper_spacing must be > 0 \[m\]"):
        superharmonic.sleeper_passing_frequency(13.9, -0.6)
    with pytest.raises(ValueError, match=r"natural_frequency must be finite \[Hz\], got nan"):
        superharmonic.nearest_harmonic(math.nan, 13.9, 0.6)
    with pytest.raises(ValueError, match="must have the same length"):
        superharmonic.table(13.9, [0.5, 0.6], [200.0])
    with pytest.raises(ValueError, match="one value per sleeper spacing"):
        superharmonic.table(13.9, [0.5, 0.6], [200.0, 190.0], [208.0])
    with pytest.raises(ValueError, match=r"f_max must be > 0 \[Hz\]"):
        superharmonic.harmonics(13.9, 0.6, 0.0)


def test_radius_plot_is_written(tmp_path):
    # The Fig. 5 analogue writes a non-empty PNG and leaves no partial file behind.
    from track_models.studies import plot_radius_receptance

    out = plot_radius_receptance(
        tmp_path / "fig5.png", radii=(300.0, math.inf), freqs=np.linspace(10, 500, 50)
    )
    assert out.exists() and out.stat().st_size > 1000
    assert not list(tmp_path.glob("*.partial*"))
