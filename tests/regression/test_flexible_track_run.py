"""The car on the flexible, discretely supported rails (track.flexible = true): stability, static
deflection and the sleeper-passing excitation that the paper's thesis rests on (Sec. 4.2).

B-type car (``btype_guangzhou``, AW2), S1002 on CHN60 1:40, fasteners 40 MN/m / 50 kN s/m vertical and
15 MN/m / 50 kN s/m lateral at d_f = 0.6 m (paper Sec. 3.3, scenario defaults), 50 km/h, dt = 7e-5 s,
rail modes to 2.5 kHz with static correction and full modal damping (track_models.flexible_rail).

References:
* static deflection: the FE static point stiffness of the same DiscreteTrack
  (``DiscreteTrack.point_stiffness``), and the FE static superposition of the wheels on the rail
  (``DiscreteTrack.receptance`` at 0 Hz), the bogie's other wheel 2.3 m away lifting the rail by 4.0 % of
  the point deflection;
* sleeper-passing line: a wheel rolling over a rail whose static point compliance c(x) varies over the
  bay moves vertically by Q c(vt); its first harmonic, Q c_1 = 2.46 um for the FE compliance of this
  track, accelerates the wheelset (half mass m_u = 770 kg per wheel), giving a wheel-load line of
  m_u (2 pi v / d_f)^2 Q c_1 = 40.0 N at v/d_f = 23.1 Hz (quasi-static: no P2 resonance, no neighbour
  wheel); on rigid track the line is absent.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

pytest.importorskip("exudyn")

from contact.kernels import C_N, C_S, C_TZ, W_S  # noqa: E402
from cosim.assembly import build_simulation  # noqa: E402
from cosim.log import open_run  # noqa: E402
from cosim.recording import ContactRecorder  # noqa: E402
from cosim.scenario import Scenario  # noqa: E402
from cosim.simulation import run  # noqa: E402
from cosim.timeloop import integrate  # noqa: E402

SPEED_KMH = 50.0
SLEEPER_SPACING = 0.6  # [m] scenario default = paper Sec. 4.2
GRAVITY = 9.81


def _tangent(flexible: bool, duration: float = 1.0) -> Scenario:
    return Scenario.from_dict({
        "name": "flexible_tangent" if flexible else "rigid_tangent",
        "track": {"radius": "straight", "cant": 0.0, "tangent_length": 20.0, "transition_length": 0.0,
                  "curve_length": 0.0, "flexible": flexible},
        "operation": {"speed_kmh": SPEED_KMH},
        "solver": {"start": "steady", "duration": duration}})


def _curve(duration: float, cant: float = 0.0, transition: float = 5.0, curve: float = 40.0) -> Scenario:
    return Scenario.from_dict({
        "name": "flexible_R300",
        "track": {"radius": 300.0, "cant": cant, "tangent_length": 0.0, "transition_length": transition,
                  "curve_length": curve, "flexible": True},
        "operation": {"speed_kmh": SPEED_KMH},
        "solver": {"start": "steady", "duration": duration}})


def _line(signal: np.ndarray, time: np.ndarray, frequency: float) -> float:
    """Amplitude [signal unit] of the sinusoid at ``frequency`` [Hz] (Hann-windowed single-bin DFT,
    normalised so that a pure sinusoid of amplitude A at that frequency gives A)."""
    window = np.hanning(signal.size)
    centred = signal - signal.mean()
    return float(abs(np.sum(centred * window * np.exp(-2j * math.pi * frequency * time))) * 2 / window.sum())


def _superposed_deflection(track, x: np.ndarray, loads: np.ndarray) -> np.ndarray:
    """FE static vertical deflection [m] under each of the wheels at beam coordinates x [m] on one rail
    carrying vertical loads ``loads`` [N] (down positive), averaged over the wheels' positions in a bay
    (12 shifts of d_f / 12): -mean_shift sum_j H_0(x_i, x_j) Q_j, H_0 the 0 Hz receptance."""
    out = np.zeros(len(x))
    for shift in SLEEPER_SPACING * np.arange(12) / 12:
        xs = x + shift
        for i in range(len(x)):
            compliance = np.real(track.receptance([0.0], float(xs[i]), "vertical", response_x=xs))[0]
            out[i] -= compliance @ loads / 12
    return out


def _alternating(x: np.ndarray) -> float:
    """Mean |x_n - (x_{n-1} + x_{n+1}) / 2|: the step-to-step (Nyquist, 7.1 kHz) part of a signal."""
    return float(np.mean(np.abs(x[1:-1] - 0.5 * (x[:-2] + x[2:]))))


@pytest.fixture(scope="module")
def tangent_runs(tmp_path_factory):
    """1 s on tangent track through cosim.simulation.run (with its log), flexible and rigid."""
    out = {}
    for flexible in (True, False):
        path = run(_tangent(flexible), tmp_path_factory.mktemp("flexible" if flexible else "rigid"),
                   progress=False)
        log = open_run(path)
        normal = np.stack([log.contact(i, side)["normal_force"].sum(axis=1)
                           for i in (1, 2, 3, 4) for side in ("left", "right")], axis=1)
        data = {"time": log.time, "speed": log.vehicle()["speed"], "normal_force": normal,
                "wheel_load": float(log.dataset("params/static_wheel_load")), "path": path}
        if flexible:
            for name in ("rail_displacement_vertical", "rail_displacement_lateral", "rail_velocity_lateral"):
                data[name] = log.dataset(f"track/{name}")
                data[name + "_units"] = log.units(f"track/{name}")
            data["s"] = np.stack([log.contact(i, side)["s"][:, 0] for i in (1, 2, 3, 4)
                                  for side in ("left", "right")], axis=1)
            data["lateral_force_on_rail"] = -np.stack([_lateral_track_force(log, i, side)
                                                       for i in (1, 2, 3, 4) for side in ("left", "right")],
                                                      axis=1)
            data["rail_origin"] = float(log.dataset("track/rail_origin"))
            data["rail_length"] = float(log.dataset("track/rail_length"))
            data["point_stiffness"] = log.dataset("track/left/point_stiffness")
        log.close()
        out[flexible] = data
    return out


def _lateral_track_force(log, wheelset: int, side: str) -> np.ndarray:
    """Track-plane lateral force on the wheel (+ left) [N] from the logged normal and creep forces."""
    c = log.contact(wheelset, side)
    sigma = 1.0 if side == "left" else -1.0
    gamma = c["contact_angle"]
    lateral = -sigma * np.sin(gamma) * c["normal_force"] + np.cos(gamma) * c["creep_force"][..., 1]
    return lateral.sum(axis=1)


@pytest.fixture(scope="module")
def tangent_track(tangent_runs):
    """(DiscreteTrack of the tangent run's rails, their origin s [m]): the FE reference, the scenario's
    default section and fasteners (track_models.flexible_rail builds the same), no modes needed."""
    from track_models.discrete import DiscreteTrack

    data = tangent_runs[True]
    # the logged rail (the window's initial placement with track.rail_model = "window") plus 30 m: the
    # wheels stay far from its ends while the window follows them (track_models.rail_window); the
    # fasteners are on the same grid
    track = DiscreteTrack(n_bays=int(round(data["rail_length"] / SLEEPER_SPACING)) + 50, radius=math.inf)
    return track, data["rail_origin"]


# ------------------------------------------------------------------------------------------------
# stability
# ------------------------------------------------------------------------------------------------
def test_flexible_tangent_run_is_stable(tangent_runs):
    flexible = tangent_runs[True]
    n = flexible["normal_force"]
    # the whole second was logged (cosim.simulation.run raises on any failed step or check)
    assert flexible["time"].size == _tangent(True).n_logged_steps
    # no growth: the wheel-load fluctuation of the last quarter second is no larger than that of the
    # second quarter (a growth rate of 1.6 1/s would give a ratio of 1.5; DESIGN Sec. 7 measured
    # +35 1/s for a staggered rigid-rail coupling)
    quarter = n.shape[0] // 4
    rms = [np.std(n[k * quarter:(k + 1) * quarter], axis=0) for k in range(4)]
    assert np.all(rms[3] < 1.5 * rms[1])
    # no step-to-step (Nyquist) oscillation: measured 0.006 N with the implicit solve, +-50 N with the
    # creep forces held from the rail velocity before the solve (contact.kernels.flexible_contact_kernel)
    assert max(_alternating(n[:, j]) for j in range(8)) < 1.0
    # the wheel loads still carry the car: the mean of the 8 equals the static wheel load within 0.5 %
    assert n.mean() == pytest.approx(flexible["wheel_load"], rel=5e-3)


def test_flexible_curve_run_is_stable():
    # R = 300 m without cant (a_nc = 0.64 m/s^2), 5 m clothoid: the leading wheelset enters the circular
    # curve after 0.36 s; 1.2 s at dt = 7e-5 s
    scenario = _curve(1.2)
    sim = build_simulation(scenario, settle_time=0.2)
    recorder = ContactRecorder()
    stats = integrate(sim, scenario.run_duration, writer=recorder)
    assert stats["rail"]["not_converged"] == 0
    assert stats["rail"]["max_residual"] < sim.options.rail_tolerance
    n = recorder.contacts[..., C_N].sum(axis=3).reshape(-1, 8)
    # the curve loads the outer wheel of the leading wheelset (right) more than the inner one
    last = slice(-int(0.2 / 7e-5), None)
    assert n[last, 1].mean() > n[last, 0].mean()
    assert max(_alternating(n[:, j]) for j in range(8)) < 1.0  # as on tangent track
    rail = recorder.rail  # (n, 4, 2, 4): u_y, u_z, v_y, v_z
    assert np.all(np.isfinite(rail))
    # the flanging outer wheel pushes its rail outwards (right = -y); the lateral rail velocity has no
    # step-to-step oscillation (it would be +-0.05 m/s with held creep forces)
    assert rail[last, 0, 1, 0].mean() < -1e-4
    assert _alternating(rail[:, 0, 1, 2]) < 1e-3


# ------------------------------------------------------------------------------------------------
# static deflection
# ------------------------------------------------------------------------------------------------
def _bays_window(data, bays: int):
    """Steps covering a whole number of bays for the leading wheel (from the end of the run)."""
    s = data["s"][:, 0]
    start = np.searchsorted(s, s[-1] - bays * SLEEPER_SPACING)
    return slice(start, None)


def test_mean_rail_deflection_is_the_static_point_compliance(tangent_runs, tangent_track):
    data = tangent_runs[True]
    q = data["wheel_load"]
    window = _bays_window(data, 22)  # 22 bays = 13.2 m of the 13.9 m run
    deflection = data["rail_displacement_vertical"][window].mean(axis=0)  # 8 wheels
    assert data["rail_displacement_vertical_units"] == "m"
    k_mid, k_sleeper = data["point_stiffness"]
    # brief: Q / k with k the FE point stiffness, the mean of mid-span and above a fastener (they differ
    # by 0.85 %); 5 % covers the 4.0 % lift by the bogie's other wheel 2.3 m away (module docstring)
    single = -q * 0.5 * (1.0 / k_mid + 1.0 / k_sleeper)
    np.testing.assert_allclose(deflection, single, rtol=0.05)
    # FE superposition of all four wheels of the rail, averaged over a bay (12 positions): 1 % covers the
    # dynamic wheel-load part (its mean is Q within 0.1 %) and the moving load's dynamic amplification
    # at 13.9 m/s, (v / v_critical)^2 < 0.1 % for a rail on 40 MN/m fasteners
    track, origin = tangent_track
    x = data["s"][window].mean(axis=0)[0::2] - origin  # the four wheelsets' mean contact positions
    expected = _superposed_deflection(track, x, np.full(4, q))
    np.testing.assert_allclose(deflection.reshape(4, 2), np.repeat(expected[:, None], 2, axis=1), rtol=0.01)


def test_mean_lateral_rail_deflection_follows_the_lateral_contact_force(tangent_runs, tangent_track):
    data = tangent_runs[True]
    window = _bays_window(data, 22)
    u_y = data["rail_displacement_lateral"][window].mean(axis=0)
    force = data["lateral_force_on_rail"][window].mean(axis=0)
    # the 1:40 tread pushes each rail outwards (left rail + y, right rail - y)
    assert np.all(u_y[0::2] > 0.0) and np.all(u_y[1::2] < 0.0)
    # FE static lateral compliance of this rail, superposed over the four wheels of each side at the
    # wheels' mean positions; 5 %: the lateral force (~0.25 kN) is the small difference of the normal
    # force's lateral component and the spin-induced lateral creep force (1.2 and 1.0 kN), and its
    # sleeper-passing part is larger in relative terms than the vertical one
    track, origin = tangent_track
    x = data["s"][window].mean(axis=0)[0::2] - origin
    for side in range(2):
        expected = [sum(force[2 * j + side] * np.real(track.receptance([0.0], float(x[j]), "lateral",
                                                                        response_x=[x[i]]))[0, 0]
                        for j in range(4)) for i in range(4)]
        np.testing.assert_allclose(u_y[side::2], expected, rtol=0.05)


# ------------------------------------------------------------------------------------------------
# sleeper-passing excitation
# ------------------------------------------------------------------------------------------------
def test_sleeper_passing_line_and_harmonics_in_the_wheel_load(tangent_runs, tangent_track):
    flexible, rigid = tangent_runs[True], tangent_runs[False]
    f_sleeper = float(np.mean(flexible["speed"])) / SLEEPER_SPACING
    assert f_sleeper == pytest.approx(SPEED_KMH / 3.6 / 0.6, rel=5e-3)  # 23.1 Hz (paper Sec. 4.2)
    lines = {}
    for name, data in (("flexible", flexible), ("rigid", rigid)):
        t = data["time"]
        lines[name] = np.array([[_line(data["normal_force"][:, j], t, k * f_sleeper) for j in range(8)]
                                for k in (1, 2, 3)])  # (harmonic, wheel)
    # quasi-static estimate m_u w^2 Q c_1 (module docstring) from the FE compliance over one bay
    track, _ = tangent_track
    x0 = track.sleeper_position()
    compliance = np.array([1.0 / track.point_stiffness(x0 + SLEEPER_SPACING * k / 24) for k in range(24)])
    c1 = 2.0 * abs(np.fft.rfft(compliance)[1]) / compliance.size
    unsprung = 1539.0 / 2  # [kg] half a wheelset (btype_guangzhou parameter set)
    estimate = unsprung * (2 * math.pi * f_sleeper) ** 2 * flexible["wheel_load"] * c1
    # measured 38-40 N against 40.0 N: 25 % allows the P2 resonance of the wheelset on the track
    # (~60 Hz, amplification up to 1.2 at 23 Hz) and the neighbouring wheel's share
    np.testing.assert_allclose(lines["flexible"][0], estimate, rtol=0.25)
    # harmonics 2 v/d_f and 3 v/d_f present (measured ~18 N and ~4.5 N; the 2nd is amplified by the
    # P2 resonance): at least 1 N
    assert np.all(lines["flexible"][1:] > 1.0)
    # rigid track: no sleepers, no line; measured < 1e-3 N against ~40 N
    assert np.all(lines["rigid"] < 1e-3 * lines["flexible"][0].min())
    assert np.all(lines["rigid"] < 0.05)


# ------------------------------------------------------------------------------------------------
# long runs
# ------------------------------------------------------------------------------------------------
def _canted_curve(flexible: bool, creep_update: str = "per_step") -> Scenario:
    # R = 300 m, 100 mm cant, 20 m clothoid, 60 m circular curve: 4 s (55.6 m), the whole car 1.35 s in the
    # circular curve.  Bare linear cant ramp (cant_ramp_vertical_radius = 0): with the default 5000 m
    # rounding the full cant is reached only 6.25 m into the curve, and the window below would either
    # include the rounding's end (whose quasi-static load change leaks 0.12 N into the 23 Hz line of the
    # rigid run) or be shorter than the 1 s the line estimate needs
    return _curve(4.0, cant=0.100, transition=20.0, curve=60.0).with_overrides(
        {"solver.creep_update": creep_update, "track.flexible": flexible,
         "track.cant_ramp_vertical_radius": 0.0})


def _run_canted_curve(flexible: bool, creep_update: str = "per_step"):
    scenario = _canted_curve(flexible, creep_update)
    sim = build_simulation(scenario)
    recorder = ContactRecorder()
    stats = integrate(sim, scenario.run_duration, writer=recorder)
    window = recorder.wheelsets[:, -1, W_S] > 20.0 + 2.0  # the whole car in the circular curve
    return sim, recorder, stats, window


@pytest.fixture(scope="module")
def rigid_canted_curve():
    _, recorder, _, window = _run_canted_curve(False)
    return recorder, window


@pytest.mark.slow
@pytest.mark.parametrize("creep_update", ["per_step", "residual"])
def test_flexible_run_through_a_canted_300m_curve(creep_update, rigid_canted_curve):
    sim, recorder, stats, window = _run_canted_curve(True, creep_update)
    assert stats["rail"]["not_converged"] == 0
    assert np.count_nonzero(window) * 7e-5 > 1.0
    n = recorder.contacts[..., C_N].sum(axis=3).reshape(-1, 8)
    assert max(_alternating(n[window, j]) for j in range(8)) < 1.0  # as on tangent track
    # the sleeper-passing line in the curve: per wheel it ranges from ~1 N (leading inner wheel) to
    # ~120 N (leading outer wheel, flange root), as the wheelset's lateral and roll response adds to or
    # subtracts from the vertical parametric excitation on the two sides; the rms over the 8 wheels is
    # of the order of the tangent estimate 40 N (module docstring), measured 66 N: within 20..100 N;
    # on the rigid curve it is absent (measured < 0.05 N)
    def rms_line(recorder_, window_):
        t = recorder_.time[window_]
        f = float(np.mean(recorder_.speed[window_])) / SLEEPER_SPACING
        normal = recorder_.contacts[window_][..., C_N].sum(axis=3).reshape(-1, 8)
        return math.sqrt(np.mean([_line(normal[:, j], t, f) ** 2 for j in range(8)]))

    flexible_line = rms_line(recorder, window)
    rigid_line = rms_line(*rigid_canted_curve)
    assert 20.0 < flexible_line < 100.0
    assert rigid_line < 1e-3 * flexible_line
    # static equilibrium of each rail: the mean vertical deflection under each wheel is the FE static
    # superposition of the mean wheel loads on that rail (1 %, as on tangent track; measured 0.3 %)
    contacts = recorder.contacts[window]
    u_z = recorder.rail[window][..., 1].mean(axis=0)  # (wheelset, side)
    load = contacts[..., C_TZ].sum(axis=3).mean(axis=0)  # track-normal wheel load [N]
    s = contacts[..., 0, C_S].mean(axis=0)
    for side in range(2):
        # the full-length rail of the run's params (the window's fasteners are on its grid)
        track = dataclasses.replace(sim.rail.tracks[side], n_bays=sim.rail.params.n_bays)
        expected = _superposed_deflection(track, s[:, side] - sim.rail.params.origin, load[:, side])
        np.testing.assert_allclose(u_z[:, side], expected, rtol=0.01)


# ------------------------------------------------------------------------------------------------
# the rail window that follows the car against the full-length rails (track.rail_model)
# ------------------------------------------------------------------------------------------------
def test_window_rails_give_the_full_length_rails_wheel_loads_and_lateral_rail_motion():
    # R = 300 m, 100 mm cant, 0.12 s after a 0.05 s settling run: the wheel loads and the lateral rail
    # displacements at the 8 wheels on the rings that follow the car (track.rail_model = "window",
    # track_models.rail_window) against the full-length rails.  Tolerances, looser than the 2 % of the
    # 80 m comparison (docs, issue 10) because this run is short and mostly settling: the RMS difference
    # over the 8 wheels below 2 % of the RMS dynamic part (signal minus its mean per wheel), and per
    # wheel below 10 % of its own dynamic part (the rear bogie, still on the tangent, has only ~100 N
    # of sleeper-passing dynamics: the two models' different mode sets make their transients differ by
    # a few N).  Measured 2026-12-17: over the wheels 0.06 % (wheel load) and 0.06 % (lateral
    # displacement), per wheel up to 2.5 % and 0.7 % (rear bogie)
    results = {}
    for model in ("full", "window"):
        scenario = _curve(0.12, cant=0.1).with_overrides({"track.rail_model": model})
        sim = build_simulation(scenario, settle_time=0.05)
        recorder = ContactRecorder()
        stats = integrate(sim, scenario.run_duration, writer=recorder)
        assert stats["rail"]["not_converged"] == 0
        results[model] = {"wheel load": recorder.contacts[..., C_N].sum(axis=3).reshape(-1, 8),
                          "lateral rail displacement": recorder.rail[..., 0].reshape(-1, 8)}
    for quantity, full in results["full"].items():
        window = results["window"][quantity]
        dynamic = np.mean((full - full.mean(axis=0)) ** 2, axis=0)
        difference = np.mean((window - full) ** 2, axis=0)
        assert math.sqrt(difference.mean() / dynamic.mean()) < 0.02, quantity
        assert np.all(np.sqrt(difference / dynamic) < 0.10), quantity
