"""Unit tests of the rail sections, the discrete-track FE (mesh, matrices, eigen-solver), the modal rail."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import scipy.linalg

from track_models import DEFAULT_TRACK, DiscreteTrack, SecondLayerParams, sections
from track_models.modal import ModalRail
from track_models.plots import plot_receptance
from track_models.rail_mesh import (
    ELEMENTS_PER_BENDING_WAVELENGTH,
    ELEMENTS_PER_TORSION_WAVELENGTH,
    bending_wavelength,
    elements_per_bay_for,
    torsional_wavelength,
)
from track_models.rail_modes import eigenpairs_below
from track_models.sections import CHN60, UIC60, RailSection

# A short track keeps the unit tests fast; physics checks on the 60 m track are in tests/reference.
SHORT = {"n_bays": 12}


# --------------------------------------------------------------------------------------------------
# sections
# --------------------------------------------------------------------------------------------------
def test_chn60_values_match_the_cited_sources(shared_data):
    # shared/data/rail_section_properties.txt (CHN60 block): 60.64 kg/m, Iv 3217 cm^4, Il 524 cm^4,
    # J 210.4 cm^4, I0 3741 cm^4, A 77.45 cm^2, E 2.059e11 Pa. Exact transcription: tolerance 1e-12.
    text = (shared_data / "rail_section_properties.txt").read_text()
    for token in ("60.64 kg/m", "3217 cm4", "524 cm4", "210.4 cm4", "3741 cm4", "77.45 cm2", "2.059e11 Pa"):
        assert token in text
    assert CHN60.mass_per_length == pytest.approx(60.64, rel=1e-12)
    assert CHN60.I_vertical == pytest.approx(3217e-8, rel=1e-12)
    assert CHN60.I_lateral == pytest.approx(524e-8, rel=1e-12)
    assert CHN60.torsion_constant == pytest.approx(210.4e-8, rel=1e-12)
    assert CHN60.polar_moment == pytest.approx(3741e-8, rel=1e-12)
    assert CHN60.area == pytest.approx(77.45e-4, rel=1e-12)
    assert CHN60.E == pytest.approx(2.059e11, rel=1e-12)
    # G = E / (2 (1 + nu)) with nu = 0.3 (no source gives G): 7.919e10 Pa.
    assert CHN60.G == pytest.approx(2.059e11 / 2.6, rel=1e-12)
    # EI_v = 6.624e6 N m^2, the factor in the paper's Eq. (33) (data-file header); rounding of 4 digits.
    assert CHN60.bending_stiffness_vertical == pytest.approx(6.624e6, rel=1e-4)
    assert "GB 2585" in CHN60.source["standard"]


def test_uic60_values_and_estimated_torsion_constant_are_labelled(shared_data):
    # EN 13674-1 row "UIC60" of shared/data/rail_section_properties.txt: A 76.86 cm^2, 60.34 kg/m,
    # Iv 3055 cm^4, Il 512.9 cm^4, It_xc 186.7 cm^4 (approximate, computed by xcfem/xc).
    row = next(
        line
        for line in (shared_data / "rail_section_properties.txt").read_text().splitlines()
        if line.startswith("UIC60")
    )
    fields = row.split()
    assert UIC60.area == pytest.approx(float(fields[1]) * 1e-4, rel=1e-12)
    assert UIC60.mass_per_length == pytest.approx(float(fields[2]), rel=1e-12)
    assert UIC60.I_vertical == pytest.approx(float(fields[3]) * 1e-8, rel=1e-12)
    assert UIC60.I_lateral == pytest.approx(float(fields[4]) * 1e-8, rel=1e-12)
    assert UIC60.torsion_constant == pytest.approx(float(fields[11]) * 1e-8, rel=1e-12)
    assert "ESTIMATE" in UIC60.source["torsion_constant"]


def _section(**changes) -> RailSection:
    # dataclasses.replace re-runs RailSection.__post_init__, so the validation under test still applies.
    return dataclasses.replace(CHN60, **changes)


@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"area": -1.0}, r"area of rail section CHN60 must be > 0 \[m\^2\], got -1.0"),
        ({"E": float("nan")}, r"E of rail section CHN60 must be finite \[Pa\], got nan"),
        ({"I_lateral": 0.0}, "I_lateral"),
        ({"polar_moment": 1e-6}, "polar_moment of rail section CHN60"),
        ({"area": 77.45}, "check the units"),  # cm^2 entered as m^2
        ({"G": 3e11}, "G of rail section CHN60"),
        ({"name": ""}, "name must be a non-empty string"),
    ],
)
def test_rail_section_rejects_bad_values(changes, match):
    with pytest.raises(ValueError, match=match):
        _section(**changes)


def test_section_lookup_by_name():
    assert sections.by_name("chn60") is CHN60
    with pytest.raises(ValueError, match="unknown rail section 'U71'; known sections: CHN60, UIC60"):
        sections.by_name("U71")
    with pytest.raises(ValueError, match="poisson_ratio"):
        sections.shear_modulus_from_poisson(2e11, 0.6)


# --------------------------------------------------------------------------------------------------
# DiscreteTrack input validation
# --------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"sleeper_spacing": 0.0}, r"sleeper_spacing must be > 0 \[m\], got 0.0"),
        ({"sleeper_spacing": -0.6}, r"sleeper_spacing must be > 0 \[m\], got -0.6"),
        ({"kz": -1.0}, r"kz must be >= 0 \[N/m\], got -1.0"),
        ({"cz": -5.0}, r"cz must be >= 0 \[N s/m\], got -5.0"),
        ({"ky": float("nan")}, r"ky must be finite \[N/m\], got nan"),
        ({"cy": -1.0}, r"cy must be >= 0 \[N s/m\]"),
        ({"k_roll": -1.0}, r"k_roll must be >= 0 \[N m/rad\]"),
        ({"radius": 0.0}, r"radius must be > 0 \[m\], got 0.0"),
        ({"radius": -300.0}, r"radius must be > 0 \[m\], got -300.0"),
        ({"radius": -math.inf}, r"radius must be > 0 \[m\]"),
        ({"radius": float("nan")}, r"radius must be finite"),
        ({"n_bays": 1}, r"n_bays must be an integer >= 2, got 1"),
        ({"n_bays": 10.5}, r"n_bays must be an integer, got 10.5"),
        ({"loss_factor": -0.1}, r"loss_factor must be >= 0"),
        ({"elements_per_bay": 0}, r"elements_per_bay must be an integer >= 1"),
        (
            {"elements_per_bay": 2, "max_frequency": 2500.0},
            r"elements_per_bay=2 resolves .* use elements_per_bay >= 8",
        ),
        ({"max_frequency": -1.0}, r"max_frequency must be > 0 \[Hz\]"),
        ({"section": "CHN60"}, r"section must be a RailSection"),
        ({"second_layer": {"sleeper_mass": 100}}, r"second_layer must be SecondLayerParams"),
    ],
)
def test_discrete_track_rejects_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        DiscreteTrack(**kwargs)


def test_default_support_and_from_track_are_the_default_track_params():
    # The fastener defaults are declared once, in track_models.params.DEFAULT_TRACK.
    track = DiscreteTrack(**SHORT)
    support = (track.sleeper_spacing, track.kz, track.cz, track.ky, track.cy, track.radius, track.loss_factor)
    assert support == dataclasses.astuple(DEFAULT_TRACK)
    assert DiscreteTrack.from_track(DEFAULT_TRACK, **SHORT) == track
    curved = dataclasses.replace(DEFAULT_TRACK, kz=60e6, radius=300.0, loss_factor=0.02)
    assert DiscreteTrack.from_track(curved, **SHORT) == DiscreteTrack(kz=60e6, radius=300.0, loss_factor=0.02,
                                                                       **SHORT)


def test_second_layer_rejects_bad_parameters():
    with pytest.raises(ValueError, match=r"second_layer.sleeper_mass must be > 0 \[kg\], got 0"):
        SecondLayerParams(sleeper_mass=0, kz=1e8, cz=1e4, ky=1e8, cy=1e4)
    with pytest.raises(ValueError, match=r"second_layer.cy must be >= 0 \[N s/m\], got -1"):
        SecondLayerParams(sleeper_mass=100, kz=1e8, cz=1e4, ky=1e8, cy=-1)


def test_methods_reject_bad_arguments():
    track = DiscreteTrack(max_frequency=1500.0, **SHORT)
    with pytest.raises(ValueError, match=r"frequency 2000.0 Hz exceeds the \d+ Hz the mesh resolves"):
        track.receptance([100.0, 2000.0], track.midspan_position())
    with pytest.raises(ValueError, match=r"f_max=3000 Hz exceeds"):
        track.modes(3000.0)
    with pytest.raises(ValueError, match=r"freqs must be >= 0 \[Hz\], got -5.0"):
        track.receptance([-5.0], 1.0)
    with pytest.raises(ValueError, match=r"x must lie on the rail, 0 <= x <= 7.2 m"):
        track.receptance([100.0], 8.0)
    with pytest.raises(ValueError, match=r"x must be finite"):
        track.point_stiffness(float("nan"))
    with pytest.raises(ValueError, match=r"direction must be one of 'lateral', 'vertical', 'torsional', got"):
        track.receptance([100.0], 1.0, direction="longitudinal")
    with pytest.raises(ValueError, match=r"f_max must be > 0 \[Hz\]"):
        track.natural_frequencies(0.0)
    with pytest.raises(ValueError, match=r"x must be a single position \[m\], got an array of shape \(2,\)"):
        track.receptance([100.0], [1.0, 2.0])
    with pytest.raises(ValueError, match=r"kind must be one of"):
        track.natural_frequencies(500.0, kind="bending")


# --------------------------------------------------------------------------------------------------
# mesh rule and element accuracy
# --------------------------------------------------------------------------------------------------
def test_default_mesh_follows_the_documented_rule():
    # Rule: h <= lambda_bending / 6 and h <= lambda_torsion / 4 at 2.5 kHz. For CHN60 the torsional
    # wave is shortest (0.30 m), so h <= 0.0755 m and a 0.6 m bay needs 8 elements.
    lam_b = bending_wavelength(2500.0, CHN60.bending_stiffness_lateral, CHN60.mass_per_length)
    lam_t = torsional_wavelength(2500.0, CHN60.torsional_stiffness, CHN60.torsional_inertia)
    assert lam_t < lam_b
    assert lam_t == pytest.approx(0.302, abs=0.001)  # sqrt(G J / (rho I0)) / f, hand value
    track = DiscreteTrack()
    h = track.mesh.element_length
    assert h <= lam_b / ELEMENTS_PER_BENDING_WAVELENGTH
    assert h <= lam_t / ELEMENTS_PER_TORSION_WAVELENGTH
    assert track.n_elements_per_bay == elements_per_bay_for(CHN60, 0.6, 2500.0) == 8
    assert track.resolved_frequency >= 2500.0


def _unsupported(n_bays=2, elements_per_bay=4, radius=math.inf) -> DiscreteTrack:
    return DiscreteTrack(
        kz=0,
        cz=0,
        ky=0,
        cy=0,
        k_roll=0,
        c_roll=0,
        n_bays=n_bays,
        elements_per_bay=elements_per_bay,
        radius=radius,
    )


def _block_eigenfrequencies(track: DiscreteTrack, direction: str) -> np.ndarray:
    block = track.block_matrices(direction).sparse
    lam = scipy.linalg.eigh(
        (block["K_rail"] + block["K_support"]).toarray(), block["M"].toarray(), eigvals_only=True
    )
    return np.sqrt(lam) / (2 * math.pi)


def test_element_frequency_error_at_the_mesh_rule_resolution():
    # Simply supported Euler-Bernoulli beam f_n = (n pi / L)^2 sqrt(EI/m) / (2 pi) and St-Venant shaft
    # f_n = n c_t / (2 L) (Blevins, Formulas for Natural Frequency and Mode Shape, Tables 8-1 and 8-19).
    # The rule's tolerances: Hermite bending at >= 6 elements per wavelength within 0.1 %, quadratic
    # torsion at 4 elements per wavelength within 0.5 % (both errors converge as h^4).
    track = _unsupported()
    length, h = track.length, track.mesh.element_length
    lateral = _block_eigenfrequencies(track, "lateral")
    vertical_torsion = _block_eigenfrequencies(track, "vertical")
    c_t = math.sqrt(CHN60.torsional_stiffness / CHN60.torsional_inertia)
    for n in (1, 2):  # 16 and 8 elements per wavelength
        f_lat = (
            (n * math.pi / length) ** 2
            * math.sqrt(CHN60.bending_stiffness_lateral / CHN60.mass_per_length)
            / (2 * math.pi)
        )
        assert lateral[n - 1] == pytest.approx(f_lat, rel=1e-3)
    n = 4  # torsion, 2 L / n / h = 4 elements per wavelength
    assert 2 * length / n / h == pytest.approx(ELEMENTS_PER_TORSION_WAVELENGTH)
    f_tor = n * c_t / (2 * length)
    nearest = vertical_torsion[np.argmin(np.abs(vertical_torsion - f_tor))]
    assert nearest == pytest.approx(f_tor, rel=5e-3)


def test_matrices_are_symmetric_and_supports_sum_to_the_fastener_stiffness():
    track = DiscreteTrack(radius=50.0, **SHORT)
    mats = track.matrices
    for name in ("K_rail", "K_support", "C", "M"):
        asym = abs(mats[name] - mats[name].T).max()
        assert asym <= 1e-9 * abs(mats[name]).max(), name
    # A rigid vertical translation (u_z = 1 everywhere) loads each of the n_bays - 1 fasteners by kz.
    shift = np.zeros(track.mesh.n_dofs)
    shift[track.mesh.node_dofs[:, 2]] = 1.0
    assert shift @ (mats["K_support"] @ shift) == pytest.approx((track.n_bays - 1) * track.kz, rel=1e-12)
    # ... and moves the rail mass m L (consistent mass, exact for a rigid motion).
    assert shift @ (mats["M"] @ shift) == pytest.approx(CHN60.mass_per_length * track.length, rel=1e-12)


def test_default_roll_stiffness_is_a_uniform_pad_under_the_foot():
    # k_roll = kz b^2 / 12 (rigid foot of width b on a uniform elastic layer): 40e6 * 0.15^2 / 12.
    track = DiscreteTrack(**SHORT)
    assert track.roll_stiffness == pytest.approx(40e6 * 0.15**2 / 12, rel=1e-12)
    assert track.roll_damping == pytest.approx(50e3 * 0.15**2 / 12, rel=1e-12)
    # Derived values follow a changed input (dataclasses.replace keeps k_roll=None, not a stale number).
    stiffer = dataclasses.replace(track, kz=80e6, sleeper_spacing=1.0)
    assert stiffer.roll_stiffness == pytest.approx(2 * track.roll_stiffness, rel=1e-12)
    assert stiffer.n_elements_per_bay == elements_per_bay_for(CHN60, 1.0, 2500.0)
    assert DiscreteTrack(k_roll=1e5, **SHORT).roll_stiffness == 1e5


# --------------------------------------------------------------------------------------------------
# eigen-solver
# --------------------------------------------------------------------------------------------------
def test_spectrum_slicing_matches_a_dense_eigensolver():
    # The sliced shift-invert eigsh (with inertia-count checks) must return exactly the dense
    # generalised eigenvalues below the cut-off; 1e-8 relative is far above round-off (1e-12).
    track = DiscreteTrack(n_bays=20, radius=300.0)
    block = track.block_matrices("vertical").sparse
    k = (block["K_rail"] + block["K_support"]).tocsc()
    m = block["M"].tocsc()
    lam_max = (2 * math.pi * 2500.0) ** 2
    vals, vecs = eigenpairs_below(k, m, lam_max, window=40)  # several windows
    dense = scipy.linalg.eigh(k.toarray(), m.toarray(), eigvals_only=True)
    dense = dense[dense <= lam_max]
    assert len(vals) == len(dense)
    np.testing.assert_allclose(vals, dense, rtol=1e-8)
    residual = k @ vecs - (m @ vecs) * vals
    assert np.max(np.abs(residual)) <= 1e-6 * np.max(np.abs(k @ vecs))


def test_modes_are_mass_normalised_and_classified():
    track = DiscreteTrack(**SHORT)
    mode_set = track.modes(2500.0)
    phi = mode_set.shapes
    gram = phi.T @ (track.matrices["M"] @ phi)
    np.testing.assert_allclose(gram, np.eye(len(mode_set)), atol=1e-8)  # orthonormal (round-off level)
    # Straight track: lateral, vertical and torsional motions are exactly uncoupled, so every mode is pure.
    assert mode_set.count("coupled") == 0
    assert mode_set.count("vertical") + mode_set.count("lateral") + mode_set.count("torsional") == len(
        mode_set
    )
    assert np.all(np.diff(mode_set.frequencies) >= 0)
    # The vertical mode with one half-wave per bay is the pinned-pinned mode sin(pi x / d).
    vertical = [i for i, k in enumerate(mode_set.kinds) if k == "vertical"]
    assert track.n_bays in mode_set.orders[vertical]
    np.testing.assert_array_equal(track.natural_frequencies(2500.0), mode_set.frequencies)
    vertical_only = track.natural_frequencies(2500.0, kind="vertical")
    np.testing.assert_array_equal(vertical_only, mode_set.frequencies[vertical])


def test_curvature_couples_vertical_bending_and_torsion_only():
    track = DiscreteTrack(radius=20.0, **SHORT)
    mode_set = track.modes(2500.0)
    fractions = mode_set.energy_fractions
    # In Vlasov's theory (Eqs. 16-17) lateral motion stays uncoupled: its fraction is 0 or 1.
    assert np.all((fractions[:, 0] < 1e-12) | (fractions[:, 0] > 1 - 1e-12))
    # Vertical-torsional modes now mix (R = 20 m makes the 1/R terms visible).
    mixed = (fractions[:, 1] > 1e-6) & (fractions[:, 2] > 1e-6)
    assert mixed.any()


def test_second_layer_adds_sleeper_dofs_and_lowers_the_on_pad_frequency():
    # A sleeper mass on a pad in series with the fastener: the in-phase mode is softer than the rail
    # on the fastener alone (series stiffness 1 / (1/kz + 1/k_pad)).
    layer = SecondLayerParams(sleeper_mass=100.0, kz=100e6, cz=50e3, ky=100e6, cy=50e3)
    single = DiscreteTrack(**SHORT)
    double = DiscreteTrack(second_layer=layer, **SHORT)
    assert double.mesh.n_dofs == single.mesh.n_dofs + 2 * (single.n_bays - 1)
    f_single = single.modes(400.0)
    f_double = double.modes(400.0)
    low_single = f_single.frequencies[[k == "vertical" for k in f_single.kinds]][0]
    low_double = f_double.frequencies[[k == "vertical" for k in f_double.kinds]][0]
    assert low_double < low_single
    assert double.point_stiffness(double.sleeper_position()) < single.point_stiffness(
        single.sleeper_position()
    )


# --------------------------------------------------------------------------------------------------
# modal rail: time-domain interface
# --------------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def short_modal():
    track = DiscreteTrack(n_bays=12, radius=300.0)
    return track, ModalRail.from_track(track, 2500.0)


def test_static_correction_restores_the_exact_static_flexibility(short_modal):
    # With the residual flexibility the modal model's static point flexibility equals the FE one
    # (by construction: r(x) = G_static(x, x) - sum phi^2 / w^2); 1e-9 relative = round-off margin.
    track, modal = short_modal
    for x in (track.midspan_position(), track.sleeper_position(), 1.234):
        for direction in ("vertical", "lateral"):
            fe = 1.0 / track.point_stiffness(x, direction)
            assert modal.receptance([0.0], x, direction)[0].real == pytest.approx(fe, rel=1e-9)
            assert modal.residual_flexibility([x], direction)[0] > 0.0


def test_set_static_then_step_holds_equilibrium(short_modal):
    # A constant load from its static state stays static (trapezoidal rule: the steady state is exact).
    track, modal = short_modal
    x = np.array([2.0, 4.1])
    force = np.array([-60e3, -50e3])
    modal.set_static(x, force)
    first = modal.step(7e-5, x, force)
    for _ in range(20):
        last = modal.step(7e-5, x, force)
    np.testing.assert_allclose(last.displacement, first.displacement, rtol=1e-10)
    np.testing.assert_allclose(last.velocity, 0.0, atol=1e-12)
    # Superposition of the FE point and transfer flexibilities. The modal model keeps only the point
    # residual flexibility (track_models.modal docstring); the truncated modes' cross flexibility
    # between loads 2.1 m apart was measured at 0.16 % of the deflection, hence 0.5 %.
    g = np.array([[np.real(track.receptance([0.0], xi, response_x=[xj])[0, 0]) for xj in x] for xi in x])
    np.testing.assert_allclose(last.displacement, g @ force, rtol=5e-3)
    modal.reset()


@pytest.mark.parametrize("damping", ["full", "diagonal"])
def test_modal_receptance_from_the_diagonalised_state_equals_the_direct_solve(short_modal, damping):
    # H(w) = S (K - w^2 I + i w C)^-1 S^T + r from the eigen-decomposition of the state matrix must
    # equal the direct dense solve (round-off times the eigenvector condition ~1e4: 1e-9 relative).
    track, full_model = short_modal
    model = full_model if damping == "full" else ModalRail.from_track(track, 2500.0, damping="diagonal")
    freqs = np.linspace(0.0, 2000.0, 25)
    for direction in ("vertical", "lateral"):
        x = 2.13
        s = model.shapes([x], direction)[0]
        c = model.damping_matrix
        k = np.diag(model.modal_stiffness)
        direct = np.array(
            [
                s @ np.linalg.solve(k - (2 * np.pi * f) ** 2 * np.eye(len(s)) + 2j * np.pi * f * c, s)
                for f in freqs
            ]
        )
        direct += model.residual_flexibility([x], direction)[0]
        np.testing.assert_allclose(model.receptance(freqs, x, direction), direct, rtol=1e-9)


def test_predict_is_the_affine_map_that_step_applies(short_modal):
    _, modal = short_modal
    modal.reset()
    dt = 7e-5
    x0 = np.array([3.0, 5.5])
    rng = np.random.default_rng(1)
    for i in range(5):
        x = x0 + 0.001 * i
        forces = np.column_stack([rng.normal(0, 5e3, 2), rng.normal(-60e3, 5e3, 2)])
        prediction = modal.predict(dt, x, "both")
        result = modal.step(dt, x, forces, "both")
        flat = forces.ravel()
        np.testing.assert_allclose(
            result.displacement.ravel(),
            prediction.displacement_free + prediction.displacement_compliance @ flat,
            rtol=1e-9,
            atol=1e-15,
        )
        np.testing.assert_allclose(
            result.velocity.ravel(),
            prediction.velocity_free + prediction.velocity_compliance @ flat,
            rtol=1e-9,
            atol=1e-12,
        )
    modal.reset()


def _dense_newmark(modal, dt, positions, forces):
    """Independent average-acceleration Newmark on q'' + C q' + K q = S(x)^T F (full C, dense)."""
    n = modal.n_modes
    c, k = modal.modal_damping_matrix, np.diag(modal.modal_stiffness)
    q, v, a = np.zeros(n), np.zeros(n), np.zeros(n)
    lhs = np.eye(n) + 0.5 * dt * c + 0.25 * dt**2 * k
    out = []
    residual_previous = None
    for x, f in zip(positions, forces, strict=True):
        s = modal.shapes(x, "vertical")
        f_modal = s.T @ f
        q_pred = q + dt * v + 0.25 * dt**2 * a
        v_pred = v + 0.5 * dt * a
        a = np.linalg.solve(lhs, f_modal - c @ v_pred - k @ q_pred)
        q = q_pred + 0.25 * dt**2 * a
        v = v_pred + 0.5 * dt * a
        residual = modal.residual_flexibility(x, "vertical") * f
        # residual velocity: backward difference, none on the first step (track_models.modal docstring)
        residual_velocity = 0.0 if residual_previous is None else (residual - residual_previous) / dt
        residual_previous = residual
        out.append((s @ q + residual, s @ v + residual_velocity))
    return out


def test_diagonalised_integrator_equals_newmark_on_the_coupled_modal_equations(short_modal):
    # The trapezoidal rule commutes with the modal-state similarity transform, so the diagonalised
    # integrator must equal a direct Newmark solve with the full damping matrix (to round-off,
    # amplified by the eigenvector condition number ~1e4; 1e-7 relative).
    _, modal = short_modal
    modal.reset()
    dt, speed = 7e-5, 50 / 3.6
    positions = [np.array([1.0 + speed * dt * (i + 1), 3.5 + speed * dt * (i + 1)]) for i in range(300)]
    forces = [np.array([-60e3 * (1 + 0.1 * math.sin(0.05 * i)), -55e3]) for i in range(300)]
    reference = _dense_newmark(modal, dt, positions, forces)
    scale = max(np.max(np.abs(u)) for u, _ in reference)
    scale_v = max(np.max(np.abs(v)) for _, v in reference)
    for (u_ref, v_ref), x, f in zip(reference, positions, forces, strict=True):
        result = modal.step(dt, x, f)
        assert np.max(np.abs(result.displacement - u_ref)) <= 1e-7 * scale
        assert np.max(np.abs(result.velocity - v_ref)) <= 1e-7 * scale_v
    modal.reset()


def test_undamped_free_vibration_conserves_energy():
    # Average-acceleration Newmark conserves the energy of an undamped linear system exactly.
    track = DiscreteTrack(cz=0, cy=0, c_roll=0, **SHORT)
    modal = ModalRail.from_track(track, 2500.0, static_correction=False)
    x = np.array([3.3])
    modal.step(1e-4, x, np.array([-1e5]))  # impulse-like start
    energies = []
    for _ in range(200):
        modal.step(1e-4, x, np.array([0.0]))
        q, v = modal.modal_coordinates()
        energies.append(0.5 * v @ v + 0.5 * q @ (modal.modal_stiffness * q))
    energies = np.array(energies)
    assert np.ptp(energies) <= 1e-9 * energies.mean()


def test_modal_rail_rejects_bad_input(short_modal):
    _, modal = short_modal
    with pytest.raises(ValueError, match=r"dt must be > 0 \[s\], got 0.0"):
        modal.step(0.0, [1.0], [-1e3])
    with pytest.raises(ValueError, match=r"forces must have shape \(1, 2\) for direction 'both'"):
        modal.step(1e-4, [1.0], [-1e3], "both")
    with pytest.raises(ValueError, match=r"positions must lie on the rail"):
        modal.step(1e-4, [100.0], [-1e3])
    with pytest.raises(ValueError, match=r"forces must be finite"):
        modal.step(1e-4, [1.0], [float("nan")])
    with pytest.raises(ValueError, match=r"direction must be one of 'vertical', 'lateral', 'both'"):
        modal.predict(1e-4, [1.0], "torsional")
    with pytest.raises(ValueError, match=r"damping must be one of 'full', 'diagonal', got 'rayleigh'"):
        ModalRail.from_track(DiscreteTrack(**SHORT), 500.0, damping="rayleigh")
    modal.reset()


def test_plot_receptance_writes_a_figure(tmp_path):
    track = DiscreteTrack(**SHORT)
    freqs = np.linspace(10, 2000, 50)
    path = plot_receptance(
        freqs,
        {"mid-span": track.receptance(freqs, track.midspan_position())},
        tmp_path / "fig" / "receptance.png",
    )
    assert path.exists() and path.stat().st_size > 1000
    assert not list((tmp_path / "fig").glob("*.partial*"))
    with pytest.raises(ValueError, match=r"curve 'bad' has shape \(3,\), expected \(50,\)"):
        plot_receptance(freqs, {"bad": np.ones(3)}, tmp_path / "bad.png")
    with pytest.raises(ValueError, match="at least one"):
        plot_receptance(freqs, {}, tmp_path / "empty.png")
    assert not (tmp_path / "bad.png").exists()
