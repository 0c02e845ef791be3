"""Reference values for the discrete-track FE and its modal model: beam closed forms and published formulas.

Track: CHN60 (shared/data/rail_section_properties.txt), d_f = 0.6 m, k_z = 40 MN/m (Hindawi ACE 2021/8847633,
the paper's slab-track fastener), 100 bays = 60 m, hinged ends.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from track_models import DiscreteTrack
from track_models.modal import ModalRail
from track_models.sections import CHN60

EI_V = CHN60.bending_stiffness_vertical  # 2.059e11 * 3.217e-5 = 6.624e6 N m^2
EI_L = CHN60.bending_stiffness_lateral
MASS = CHN60.mass_per_length  # 60.64 kg/m
SPACING = 0.6
KZ = 40e6

# Light pad damping for the resonance-location checks (the paper's 50 kN s/m over-damps the on-pad
# resonance: damping ratio ~0.65, no peak left).
LIGHT = {"cz": 5e3, "cy": 5e3}


@pytest.fixture(scope="module")
def light_track():
    return DiscreteTrack(**LIGHT)


@pytest.fixture(scope="module")
def paper_track():
    return DiscreteTrack()


# --------------------------------------------------------------------------------------------------
# closed forms the FE is checked against
# --------------------------------------------------------------------------------------------------
def winkler_point_stiffness(bending_stiffness: float, foundation_modulus: float) -> float:
    """Static point stiffness of an infinite Euler-Bernoulli beam on a Winkler foundation.

    K = 8 EI beta^3 = 2 k / beta with beta = (k / (4 EI))^(1/4) (Hetenyi, Beams on Elastic Foundation,
    1946, Sec. 2: deflection under a point load P is w(0) = P beta / (2 k)).

    Parameters
    ----------
    bending_stiffness : float  EI [N m^2].
    foundation_modulus : float  k = k_z / d_f, support stiffness per length [N/m^2].

    Returns
    -------
    float  Point stiffness [N/m].
    """
    beta = (foundation_modulus / (4.0 * bending_stiffness)) ** 0.25
    return 8.0 * bending_stiffness * beta**3


def pinned_pinned_frequency(bending_stiffness: float, mass_per_length: float, span: float) -> float:
    """First bending frequency of a span pinned at both ends, f = (pi / (2 d^2)) sqrt(EI / m) [Hz].

    It is w / (2 pi) with w = (pi / d)^2 sqrt(EI / m) (Euler-Bernoulli). On a periodically supported
    rail the mode sin(pi x / d) has nodes at every support, so it is exact for any support stiffness.

    Parameters
    ----------
    bending_stiffness : float  EI [N m^2].
    mass_per_length : float  m [kg/m].
    span : float  Support spacing d [m].
    """
    return math.pi / (2.0 * span**2) * math.sqrt(bending_stiffness / mass_per_length)


def on_pad_frequency(support_stiffness: float, sleeper_spacing: float, mass_per_length: float) -> float:
    """Rail-on-pad (cut-on) frequency f = sqrt(k / (d_f m)) / (2 pi) [Hz] of a rail on a rigid base.

    Parameters
    ----------
    support_stiffness : float  Fastener stiffness k [N/m].
    sleeper_spacing : float  d_f [m].
    mass_per_length : float  m [kg/m].
    """
    return math.sqrt(support_stiffness / (sleeper_spacing * mass_per_length)) / (2.0 * math.pi)


def _vertical_frequencies(track: DiscreteTrack, f_max: float) -> np.ndarray:
    mode_set = track.modes(f_max)
    return mode_set.frequencies[[k == "vertical" for k in mode_set.kinds]]


# --------------------------------------------------------------------------------------------------
# pinned-pinned resonance
# --------------------------------------------------------------------------------------------------
def test_pinned_pinned_formula_value():
    # f_pp = (pi / (2 d^2)) sqrt(EI / m) = w / (2 pi) with w = (pi / d)^2 sqrt(EI/m) (Euler-Bernoulli
    # span pinned at both ends; Thompson, Railway Noise and Vibration, 2009, Sec. 3.6). By hand:
    # 4.3633 * sqrt(6.6238e6 / 60.64) = 4.3633 * 330.50 = 1442.1 Hz; the brief's 1442 Hz, to rounding.
    assert pinned_pinned_frequency(EI_V, MASS, SPACING) == pytest.approx(1442.1, abs=0.1)


def test_pinned_pinned_mode_of_the_fe_track(light_track):
    # sin(pi x / d) has nodes at every support, so it is an eigenmode for any (point) support
    # stiffness; the FE reproduces it to its discretisation error (< 0.1 % at 8 elements per bay).
    mode_set = light_track.modes(1700.0)
    vertical = [i for i, k in enumerate(mode_set.kinds) if k == "vertical"]
    pp = [i for i in vertical if mode_set.orders[i] == light_track.n_bays]
    assert len(pp) == 1
    f_ref = pinned_pinned_frequency(EI_V, MASS, SPACING)
    assert mode_set.frequencies[pp[0]] == pytest.approx(f_ref, rel=1e-3)


def test_midspan_receptance_peak_and_sleeper_dip_at_pinned_pinned(light_track):
    # Mid-span point receptance peaks at f_pp; above a sleeper (a node of the pinned-pinned mode) the
    # receptance has its dip just above f_pp, in the stop band between f_pp and the first mode of the
    # second pass band (Thompson 2009, Sec. 3.6.3). Tolerance 2 % (brief; the dip sits 1.2 % above f_pp).
    f_ref = pinned_pinned_frequency(EI_V, MASS, SPACING)
    freqs = np.arange(1300.0, 1700.0, 0.5)
    mid = light_track.receptance(freqs, light_track.midspan_position())
    above = light_track.receptance(freqs, light_track.sleeper_position())
    f_peak = freqs[np.argmax(np.abs(mid))]
    f_dip = freqs[np.argmin(np.abs(above))]
    assert f_peak == pytest.approx(f_ref, rel=0.02)
    assert f_dip == pytest.approx(f_ref, rel=0.02)
    vertical = _vertical_frequencies(light_track, 1700.0)
    next_band = vertical[vertical > f_ref * 1.001][0]
    assert f_ref <= f_dip <= next_band
    # The peak is a mid-span phenomenon: there |U| exceeds the above-sleeper value by far.
    assert np.abs(mid).max() > 10 * np.abs(above)[np.argmax(np.abs(mid))]


# --------------------------------------------------------------------------------------------------
# rail-on-pad resonance
# --------------------------------------------------------------------------------------------------
def test_on_pad_resonance(light_track):
    # f_0 = sqrt(k_z / (d_f m)) / (2 pi) = sqrt(40e6 / (0.6 * 60.64)) / (2 pi) = 166.9 Hz: the cut-on of
    # a rail on a continuous foundation of modulus k_z / d_f (Thompson 2009, Sec. 3.3).
    f_ref = on_pad_frequency(KZ, SPACING, MASS)
    assert f_ref == pytest.approx(166.9, abs=0.05)
    # The longest-wave vertical mode is the on-pad mode; discreteness lowers it slightly (the rail
    # bends between supports): 1 % bound, measured -0.09 %.
    lowest = _vertical_frequencies(light_track, 400.0)[0]
    assert lowest == pytest.approx(f_ref, rel=0.01)
    # Point receptance with light pad damping peaks there; 5 % (brief).
    freqs = np.arange(100.0, 300.0, 0.5)
    for x in (light_track.midspan_position(), light_track.sleeper_position()):
        u = light_track.receptance(freqs, x)
        assert freqs[np.argmax(np.abs(u))] == pytest.approx(f_ref, rel=0.05)


# --------------------------------------------------------------------------------------------------
# static point stiffness
# --------------------------------------------------------------------------------------------------
def test_static_point_stiffness_against_winkler_beam(paper_track):
    # Infinite Euler-Bernoulli beam on a Winkler foundation k = k_z / d_f: K = 8 EI beta^3 = 2 k / beta,
    # beta = (k / (4 EI))^(1/4) (Hetenyi 1946): k = 6.667e7 N/m^2, beta = 1.2595 1/m, K = 1.0587e8 N/m.
    k_ref = winkler_point_stiffness(EI_V, KZ / SPACING)
    assert k_ref == pytest.approx(1.0587e8, rel=1e-4)
    # Discrete supports: stiffer above a sleeper, softer at mid-span; 5 % (brief); measured -0.6 % / +0.3 %.
    k_mid = paper_track.point_stiffness(paper_track.midspan_position())
    k_sleeper = paper_track.point_stiffness(paper_track.sleeper_position())
    assert k_mid == pytest.approx(k_ref, rel=0.05)
    assert k_sleeper == pytest.approx(k_ref, rel=0.05)
    assert k_mid < k_sleeper


# --------------------------------------------------------------------------------------------------
# continuous-support limit of the harmonic response
# --------------------------------------------------------------------------------------------------
def _continuous_point_receptance(freqs, bending_stiffness, mass, foundation):
    """Infinite EB beam on a damped Winkler foundation s* (complex, N/m^2): u(0)/F = 1 / (8 EI beta^3),
    beta = ((s* - m w^2) / (4 EI))^(1/4) on the principal branch (|arg beta| <= pi/4, decaying waves)."""
    w = 2 * np.pi * np.asarray(freqs)
    beta = ((foundation - mass * w**2) / (4 * bending_stiffness) + 0j) ** 0.25
    return 1.0 / (8 * bending_stiffness * beta**3)


def test_dense_supports_reproduce_the_continuously_supported_beam():
    # Supports every 0.1 m carrying the same stiffness and damping per metre as the paper's track
    # (k_z / d_f, c_z / d_f): below 1 kHz the pinned-pinned frequency of a 0.1 m bay (52 kHz) is far
    # away, so the discrete track must match the continuous closed form. 30 m with c_z = 50 kN s/m/0.6 m
    # keeps end reflections negligible; 0.5 % covers the residual discreteness (measured < 0.1 %).
    d = 0.1
    scale = d / SPACING
    track = DiscreteTrack(
        sleeper_spacing=d,
        n_bays=300,
        kz=KZ * scale,
        cz=50e3 * scale,
        ky=15e6 * scale,
        cy=50e3 * scale,
        max_frequency=1000.0,
    )
    freqs = np.array([20.0, 100.0, 167.0, 300.0, 600.0, 1000.0])
    w = 2 * np.pi * freqs
    for direction, ei, k, c in (("vertical", EI_V, KZ, 50e3), ("lateral", EI_L, 15e6, 50e3)):
        fe = track.receptance(freqs, track.midspan_position(), direction)
        closed = _continuous_point_receptance(freqs, ei, MASS, (k + 1j * w * c) / SPACING)
        np.testing.assert_allclose(fe, closed, rtol=5e-3)


# --------------------------------------------------------------------------------------------------
# curvature coupling (Eqs. 16-17 with the torsion equation of the same curved-beam energy)
# --------------------------------------------------------------------------------------------------
def test_curved_simply_supported_beam_matches_the_vlasov_closed_form():
    # Without fasteners, u_z = A sin(k x), phi = B sin(k x) (k = n pi / L) solve the curved beam with
    # hinged ends exactly. From U = 1/2 int EI (u_z'' - phi/R)^2 + GJ (phi' + u_z'/R)^2 (whose Euler-
    # Lagrange equation for u_z is the paper's Eq. 17):
    #   [[EI k^4 + GJ k^2/R^2, (EI + GJ) k^2/R], [(EI + GJ) k^2/R, EI/R^2 + GJ k^2]] - w^2 diag(m, rho I0)
    # and lateral (Eq. 16): m w^2 = EI_l (k^4 - k^2/R^2). R = 5 m makes the coupling large.
    # Tolerance 1e-3: FE discretisation at >= 10 elements per wavelength (< 0.01 % for bending).
    radius = 5.0
    track = DiscreteTrack(kz=0, cz=0, ky=0, cy=0, k_roll=0, c_roll=0, n_bays=5, radius=radius)
    length = track.length
    gj, rho_i0 = CHN60.torsional_stiffness, CHN60.torsional_inertia
    mode_set = track.modes(1000.0)
    fe_vt = mode_set.frequencies[mode_set.energy_fractions[:, 0] < 0.5]
    fe_lat = mode_set.frequencies[mode_set.energy_fractions[:, 0] > 0.5]
    expected_vt, expected_lat = [], []
    for n in range(1, 40):
        k = n * math.pi / length
        stiff = np.array(
            [
                [EI_V * k**4 + gj * k**2 / radius**2, (EI_V + gj) * k**2 / radius],
                [(EI_V + gj) * k**2 / radius, EI_V / radius**2 + gj * k**2],
            ]
        )
        lam = np.linalg.eigvals(np.diag([1 / MASS, 1 / rho_i0]) @ stiff).real
        expected_vt += list(np.sqrt(lam) / (2 * math.pi))
        expected_lat.append(math.sqrt(EI_L * (k**4 - k**2 / radius**2) / MASS) / (2 * math.pi))
    expected_vt = np.sort([f for f in expected_vt if f <= 1000.0])
    expected_lat = np.sort([f for f in expected_lat if f <= 1000.0])
    assert len(fe_vt) == len(expected_vt) and len(fe_vt) >= 8
    np.testing.assert_allclose(fe_vt, expected_vt, rtol=1e-3)
    np.testing.assert_allclose(fe_lat, expected_lat, rtol=1e-3)
    # The coupling is real at this radius: the lowest out-of-plane mode carries > 1 % torsional energy.
    out_of_plane = np.flatnonzero(mode_set.energy_fractions[:, 0] < 0.5)
    assert mode_set.energy_fractions[out_of_plane[0], 2] > 0.01


def test_curvature_barely_changes_the_rail_receptance_at_metro_radii(paper_track):
    # (EI_v + GJ)/R = 2.3e4 N m and EI_l/R^2 = 12 N at R = 300 m, against k_y/d_f = 2.5e7 N/m^2: the
    # rail-beam curvature terms of Eqs. (16)-(17) are tiny. A 1 % bound documents that the paper's
    # Fig. 5 radius effect cannot come from these terms (measured well below 0.1 % with the paper's
    # damping, away from isolated veering points).
    curved = DiscreteTrack(radius=300.0)
    freqs = np.linspace(50.0, 1000.0, 20)
    x = paper_track.midspan_position()
    for direction in ("vertical", "lateral"):
        straight_u = paper_track.receptance(freqs, x, direction)
        curved_u = curved.receptance(freqs, x, direction)
        np.testing.assert_allclose(curved_u, straight_u, rtol=0.01)


# --------------------------------------------------------------------------------------------------
# modal model against the FE harmonic response
# --------------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def modal_errors(paper_track):
    """Relative receptance errors of the modal models (modes to 2.5 kHz) against the FE, 10-2000 Hz."""
    freqs = np.linspace(10.0, 2000.0, 100)
    models = {
        "full": ModalRail.from_track(paper_track, 2500.0, static_correction=True, damping="full"),
        "diagonal": ModalRail.from_track(paper_track, 2500.0, static_correction=True, damping="diagonal"),
    }
    errors = {}
    for x_name, x in (("mid", paper_track.midspan_position()), ("sleeper", paper_track.sleeper_position())):
        for direction in ("vertical", "lateral"):
            fe = paper_track.receptance(freqs, x, direction)
            for damping, model in models.items():
                with_correction = model.receptance(freqs, x, direction)
                # the static correction is the additive, frequency-independent r(x)
                without = with_correction - model.residual_flexibility([x], direction)[0]
                errors[(x_name, direction, damping, True)] = np.abs(with_correction - fe) / np.abs(fe)
                errors[(x_name, direction, damping, False)] = np.abs(without - fe) / np.abs(fe)
    return freqs, errors


def test_modes_below_2500_hz_of_the_60_m_track_snapshot(paper_track):
    """SNAPSHOT: the count 131 is this code's own earlier output (DESIGN Sec. 7), pinned to catch a change
    of the mesh or the eigensolver, not an independent reference."""
    # SNAPSHOT: DESIGN Sec. 7 measured 131 vertical modes below 2.5 kHz for a 60 m vertical rail; the first
    # band holds n_bays = 100 modes (on-pad to pinned-pinned), the second band starts above 1442 Hz.
    mode_set = paper_track.modes(2500.0)
    assert mode_set.count("vertical") == 131
    assert mode_set.count("coupled") == 0  # straight track


def test_modal_model_error_with_full_damping_and_static_correction(modal_errors):
    # Truncation at 2.5 kHz with the residual flexibility: below 1 kHz the modal receptance follows the
    # FE within 5 % (measured 1-4.8 % worst case), up to 2 kHz within 15 % (measured 12 %: the modes just
    # above the cut-off respond dynamically there, which a static correction cannot represent).
    freqs, errors = modal_errors
    low = freqs <= 1000.0
    for (x_name, direction, damping, static), err in errors.items():
        if damping == "full" and static:
            assert err[low].max() < 0.05, (x_name, direction)
            assert err.max() < 0.15, (x_name, direction)


def test_static_correction_reduces_the_truncation_error(modal_errors):
    # Without the residual flexibility the median error below 2 kHz is about twice as large.
    freqs, errors = modal_errors
    for x_name in ("mid", "sleeper"):
        for direction in ("vertical", "lateral"):
            with_sc = np.median(errors[(x_name, direction, "full", True)])
            without = np.median(errors[(x_name, direction, "full", False)])
            assert without > 1.3 * with_sc, (x_name, direction, with_sc, without)


def test_diagonal_modal_damping_is_a_poor_approximation_at_the_paper_damping(modal_errors):
    # Fastener dampers couple modes across the sleeper period; with c = 50 kN s/m (damping ratio ~0.65
    # on-pad) dropping that coupling costs tens of per cent (track_models.modal docstring). This test
    # pins the documented size (> 20 % somewhere below 1 kHz laterally; full damping stays < 5 %).
    freqs, errors = modal_errors
    low = freqs <= 1000.0
    assert errors[("mid", "lateral", "diagonal", True)][low].max() > 0.2
    assert errors[("mid", "lateral", "full", True)][low].max() < 0.05


# --------------------------------------------------------------------------------------------------
# time domain: modal rail against a direct Newmark integration of the FE rail
# --------------------------------------------------------------------------------------------------
def _fe_newmark_moving_load(track, x0, force, speed, dt, n_steps):
    """Average-acceleration Newmark on the full FE vertical block under a moving point load,
    started from static equilibrium; returns the rail deflection under the load at each step."""
    import scipy.sparse.linalg as spla

    block = track.block_matrices("vertical")
    s = block.sparse
    k = (s["K_rail"] + s["K_support"]).tocsc()
    c, m = s["C"], s["M"]

    def load(x):
        dofs, weights = track.mesh.interpolation([x], "vertical")
        local = np.searchsorted(block.dofs, dofs[0])
        f = np.zeros(k.shape[0])
        f[local] = weights[0] * force
        return f, local, weights[0]

    u = spla.spsolve(k, load(x0)[0])
    v = np.zeros_like(u)
    a = np.zeros_like(u)
    lu = spla.splu((m + 0.5 * dt * c + 0.25 * dt**2 * k).tocsc())
    out = np.empty(n_steps)
    for i in range(n_steps):
        f, local, weights = load(x0 + speed * dt * (i + 1))
        u_pred = u + dt * v + 0.25 * dt**2 * a
        v_pred = v + 0.5 * dt * a
        a = lu.solve(f - c @ v_pred - k @ u_pred)
        u = u_pred + 0.25 * dt**2 * a
        v = v_pred + 0.5 * dt * a
        out[i] = weights @ u[local]
    return out


@pytest.mark.parametrize(("cz", "bound"), [(50e3, 0.12), (5e3, 0.02)])
def test_modal_rail_follows_the_fe_rail_under_a_moving_load(cz, bound):
    # 70 kN moving at 50 km/h over 12 m of CHN60 (R = 300 m), dt = 7e-5 s (the paper's 1 mm per step).
    # The mean deflection must agree to 1e-5 (static correction exact for a single load; measured 1e-7).
    # The 23 Hz sleeper-passing fluctuation (2.1 um rms) is reproduced within 7.7 % rms at the paper's
    # c_z = 50 kN s/m and 0.8 % at 5 kN s/m (measured): the residual flexibility is undamped, so the
    # error scales with the fastener damping (track_models.modal docstring). Bounds: 12 % and 2 %.
    track = DiscreteTrack(n_bays=20, radius=300.0, cz=cz)
    model = ModalRail.from_track(track, 2500.0)
    dt, speed, force, x0 = 7e-5, 50 / 3.6, -70e3, 2.0
    n_steps = int(8.0 / speed / dt)
    fe = _fe_newmark_moving_load(track, x0, force, speed, dt, n_steps)
    model.set_static([x0], [force])
    modal = np.array(
        [model.step(dt, [x0 + speed * dt * (i + 1)], [force]).displacement[0] for i in range(n_steps)]
    )
    assert modal.mean() == pytest.approx(fe.mean(), rel=1e-5)
    fluctuation = np.std(fe - fe.mean())
    assert fluctuation > 1e-6  # the sleeper-passing signal is there to compare
    assert np.std(modal - fe) < bound * fluctuation
