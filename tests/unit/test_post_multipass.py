"""Multi-pass evolution (cosim.post.evolution, Sec. 3.2, Eq. 35) with a fake runner writing logs; its file
(cosim.post.multipass_file)."""

from __future__ import annotations

import h5py
import numpy as np
import pytest

from cosim.errors import ContactLossError, MultipassStopped
from cosim.post.evolution import (
    MultipassParams,
    corrugation_amplitude,
    high_pass,
    multipass,
    peak_amplitude,
)
from cosim.post.multipass_file import read_multipass
from cosim.scenario import Scenario
from tests.helpers import synthetic_run

# 2e-4 s steps (2.8 mm of travel at 50 km/h) keep the fake logs small; the wear sweep integration is
# exact for any travel per step (tests/unit/test_post_wear.py)
SCENARIO = Scenario.from_dict({"name": "multipass_test", "solver": {"time_step": 2e-4}})
PARAMS = MultipassParams(
    max_vehicles=3000,
    initial_vehicles=10,
    update_absolute=2e-9,
    resimulate_absolute=6e-9,
    store_profiles="all",
)


class FakeRunner:
    """Writes a synthetic log whose normal-force ripple (200 Hz, lambda = 69 mm) grows with the
    rail's corrugation amplitude: a feedback loop like the real one, in a fraction of a second."""

    def __init__(self, n_steps=6500, fail_on_call=None, error=None):
        self.calls = []
        self.n_steps = n_steps
        self.fail_on_call = fail_on_call
        self.error = error or RuntimeError("simulated solver failure")

    def __call__(self, scenario, out, rail_vertical_profile=None):
        if self.fail_on_call is not None and len(self.calls) == self.fail_on_call:
            raise self.error
        amplitude = 0.0
        if rail_vertical_profile is not None:
            s, z_left, _ = rail_vertical_profile
            inner = slice(1, -1)  # the two held end points of runner_profile excluded
            amplitude = corrugation_amplitude(z_left[inner], s[2] - s[1], 1.0)
        ripple = min(0.5, 0.05 + 2e5 * amplitude)
        self.calls.append({"profile": rail_vertical_profile, "ripple": ripple})
        return synthetic_run(
            out, n_steps=self.n_steps, scenario=scenario, ripple=ripple, ripple_frequency=200.0
        )


@pytest.fixture(scope="module")
def evolved(tmp_path_factory):
    runner = FakeRunner()
    out = tmp_path_factory.mktemp("multipass")
    result = multipass(SCENARIO, out, PARAMS, runner=runner, progress=False)
    return result, runner, out


def _passes(path):
    with h5py.File(path, "r") as f:
        keys = sorted(f["passes"], key=int)
        return [
            {
                "attrs": dict(f["passes"][k].attrs),
                **{name: f["passes"][k][name][...] for name in f["passes"][k]},
            }
            for k in keys
        ]


def test_reaches_the_requested_vehicles_and_reuses_histories(evolved):
    result, runner, _ = evolved
    assert result.cumulative_vehicles[-1] == PARAMS.max_vehicles
    assert result.n_simulations == len(runner.calls)
    # reuse: fewer simulations than updates, and the first update is always simulated
    assert result.simulated[0] and 1 < result.n_simulations < result.simulated.size
    # later simulations received the worn profile (s, z_left, z_right), the first none
    assert runner.calls[0]["profile"] is None
    s, z_left, z_right = runner.calls[-1]["profile"]
    assert s.shape == z_left.shape == z_right.shape and np.all(z_left <= 0)  # wear lowers the rail


def test_profile_is_the_superposition_of_the_updates(evolved):
    # Eq. (35): z_r(n) = z_r(n - 1) - d, with d = n_k x (wear per vehicle of the pass it came from)
    result, _, _ = evolved
    passes = _passes(result.path)
    wear_of = {}
    z = {"left": np.zeros_like(result.s), "right": np.zeros_like(result.s)}
    for k, p in enumerate(passes):
        if p["attrs"]["simulated"]:
            wear_of[k] = {side: p[f"wear_{side}"] for side in z}
        source = int(p["attrs"]["source_pass"])
        for side in z:
            z[side] = z[side] - int(p["attrs"]["vehicles"]) * wear_of[source][side]
            np.testing.assert_allclose(p[f"z_{side}"], z[side], rtol=1e-12, atol=1e-18)  # same arithmetic
    np.testing.assert_allclose(result.profile["left"], z["left"], rtol=1e-12, atol=1e-18)


def test_update_sizes_respect_the_threshold_and_grow(evolved):
    result, _, _ = evolved
    passes = _passes(result.path)
    amplitude_before = 0.0
    previous = None
    for p in passes:
        a = p["attrs"]
        threshold = max(PARAMS.update_relative * amplitude_before, PARAMS.update_absolute)
        # an update larger than one vehicle never changes the profile by more than the threshold
        if a["vehicles"] > 1:
            assert a["max_change_m"] <= threshold * (1 + 1e-9)
        if previous is not None:
            assert a["vehicles"] <= int(np.ceil(previous * PARAMS.growth_factor))
        previous = a["vehicles"]
        amplitude_before = max(a["peak_amplitude_left_m"], a["peak_amplitude_right_m"])
        assert a["peak_amplitude_left_m"] >= a["amplitude_left_m"] / np.sqrt(2)  # peak >= RMS


def test_file_layout_and_band_levels(evolved):
    result, _, out = evolved
    assert result.path == out / "multipass.h5" and not (out / "multipass.h5.partial").exists()
    with h5py.File(result.path, "r") as f:
        n_updates = result.cumulative_vehicles.size
        assert f["summary/band_level_left"].shape == (n_updates, f["bands/centre_wavelength"].size)
        np.testing.assert_array_equal(f["summary/cumulative_vehicles"][...], result.cumulative_vehicles)
        assert f["grid/s"].attrs["units"] == "m"
        assert f.attrs["n_simulations"] == result.n_simulations
    # the corrugation grade in the 63 mm band (the fake runner's 69 mm ripple) grows with traffic
    cg = result.corrugation_grade(0.069, "left")
    assert cg[-1] - cg[0] > 20.0  # > 100 x the amplitude after 300 x the vehicles (feedback on)
    assert np.all(np.diff(cg) > 0)


def test_only_the_last_run_log_is_kept(evolved):
    _, _, out = evolved
    assert len(list((out / "runs").glob("*.h5"))) == 1


def test_high_pass_removes_uniform_wear():
    s = np.arange(0.0, 10.0, 1e-3)
    z = -5e-6 - 1e-7 * s + 1e-8 * np.sin(2 * np.pi * s / 0.069)
    # the running mean over 1 m removes the offset and trend; the 69 mm component stays (A = 1e-8 m)
    assert corrugation_amplitude(z, 1e-3, 1.0) == pytest.approx(1e-8, rel=0.02)  # edge effects of the filter
    assert np.max(np.abs(high_pass(np.full_like(s, 3e-6), 1e-3, 1.0))) < 1e-18


def test_peak_amplitude_of_a_sinusoid_and_of_a_spot():
    s = np.arange(0.0, 100.0, 1e-3)
    wave = 1e-8 * np.sin(2 * np.pi * s / 0.069)
    # the filter's padded edges (up to 1.5 A with "nearest") are left out of the peak; the 1 m running
    # mean of a 69 mm wave leaks up to A lambda / (pi L) = 2.2 % of it
    assert peak_amplitude(wave, 1e-3, 1.0) == pytest.approx(1e-8, rel=0.03)
    # the same corrugation confined to 4 m of the 100 m: the peak stays, the sqrt(2) RMS drops ~5x
    spot = np.where(np.abs(s - 62.0) < 2.0, wave, 0.0)
    assert peak_amplitude(spot, 1e-3, 1.0) == pytest.approx(1e-8, rel=0.03)
    assert corrugation_amplitude(spot, 1e-3, 1.0) == pytest.approx(1e-8 * np.sqrt(4.0 / 100.0), rel=0.05)


def test_runner_failure_leaves_no_result_file(tmp_path):
    runner = FakeRunner(fail_on_call=1)
    with pytest.raises(RuntimeError, match="simulated solver failure"):
        multipass(SCENARIO, tmp_path, PARAMS, runner=runner, progress=False)
    assert not (tmp_path / "multipass.h5").exists()
    # the partial file stays as the checkpoint of the one completed update (issue 13: nothing done is
    # lost, `multipass(resume=True)` continues it); it is no result file
    from cosim.post.multipass_file import read_checkpoint

    kept = read_checkpoint(tmp_path / "multipass.h5.partial")  # the updates before the 2nd simulation
    assert kept["cumulative"][0] == PARAMS.initial_vehicles and kept["simulated"] == [True] + [False] * (
        len(kept["simulated"]) - 1)


def test_a_simulation_error_part_way_keeps_the_updates_done(tmp_path):
    # a ContactLossError on the worn rail of the 3rd simulation: the done updates are kept, marked
    # incomplete, under a name no reader takes for a finished run; a stale result is removed
    (tmp_path / "multipass.h5").write_bytes(b"an earlier run")
    (tmp_path / "runs").mkdir()
    (tmp_path / "runs" / "pass_0074.h5").write_bytes(b"an earlier run's pass log")
    loss = ContactLossError(4.438, 61.6, 1, "left", -1e-6, "unloaded for 10.08 ms > 10 ms")
    runner = FakeRunner(fail_on_call=2, error=loss)
    with pytest.raises(MultipassStopped, match=r"multi-pass stopped at \d+ of 3000 vehicles: wheelset 1 "
                                               r"left lost contact .*unloaded for 10\.08 ms.*incomplete\.h5"):
        multipass(SCENARIO, tmp_path, PARAMS, runner=runner, progress=False)
    assert not (tmp_path / "multipass.h5").exists() and not (tmp_path / "multipass.h5.partial").exists()
    assert not (tmp_path / "runs" / "pass_0074.h5").exists()
    with h5py.File(tmp_path / "multipass.incomplete.h5", "r") as f:
        assert not f.attrs["complete"] and "lost contact" in f.attrs["stopped_by"]
        done = f["summary/cumulative_vehicles"][...]
        assert f.attrs["n_simulations"] == 2 and 0 < done[-1] < 3000
        assert f["summary/band_level_left"].shape[0] == done.size == len(f["passes"])
        last = f["passes"][sorted(f["passes"], key=int)[-1]]
        assert "z_left" in last and "z_right" in last  # the profile it stopped on
    again = read_multipass(tmp_path / "multipass.incomplete.h5")
    assert again.cumulative_vehicles[-1] == done[-1]


def test_an_interrupt_during_a_simulation_keeps_the_updates_done(tmp_path):
    runner = FakeRunner(fail_on_call=2, error=KeyboardInterrupt())
    with pytest.raises(MultipassStopped, match=r"interrupted \(KeyboardInterrupt\) during a simulation"):
        multipass(SCENARIO, tmp_path, PARAMS, runner=runner, progress=False)
    with h5py.File(tmp_path / "multipass.incomplete.h5", "r") as f:
        assert not f.attrs["complete"] and f.attrs["n_simulations"] == 2


def test_read_multipass_gives_back_the_result(evolved, tmp_path):
    result, _, _ = evolved
    again = read_multipass(result.path)
    np.testing.assert_array_equal(again.cumulative_vehicles, result.cumulative_vehicles)
    np.testing.assert_array_equal(again.band_level["left"], result.band_level["left"])
    np.testing.assert_array_equal(again.profile["right"], result.profile["right"])
    assert again.n_simulations == result.n_simulations
    (tmp_path / "bad.h5").write_bytes(b"no hdf5")
    with pytest.raises(ValueError, match=r"bad\.h5: not a readable multi-pass result"):
        read_multipass(tmp_path / "bad.h5")


def test_a_complete_run_is_marked_complete(evolved):
    result, _, _ = evolved
    with h5py.File(result.path, "r") as f:
        assert f.attrs["complete"] and f.attrs["stopped_by"] == ""


def test_bad_parameters_raise():
    with pytest.raises(ValueError, match="max_vehicles must be an integer >= 1"):
        MultipassParams(max_vehicles=0)
    with pytest.raises(ValueError, match="growth_factor must be >= 1"):
        MultipassParams(growth_factor=0.5)
    with pytest.raises(ValueError, match="update_absolute must be > 0"):
        MultipassParams(update_absolute=0.0)
    with pytest.raises(ValueError, match="store_profiles must be"):
        MultipassParams(store_profiles="some")


def test_post_multipass_writes_the_corrugation_grade(evolved, tmp_path):
    from cosim.post.report import post_multipass

    result, _, _ = evolved
    grade = post_multipass(result, tmp_path)
    assert (tmp_path / "figures" / "corrugation_grade.png").is_file()
    assert (tmp_path / "figures" / "profile.png").is_file()
    assert (tmp_path / "table_corrugation_grade.csv").read_text().count(
        "\n"
    ) == result.cumulative_vehicles.size + 1
    # default band: the highest final level, here the 63 mm band of the fake runner's 69 mm ripple
    assert grade["wavelength_m"] == pytest.approx(0.0631, abs=1e-4)
    assert grade["cg_left_db"][-1] == pytest.approx(result.band_level["left"][-1].max(), abs=1e-9)
    # with the speed, the band of v/100 Hz (the paper's Fig. 9 reading) as well: 13.9 m/s -> 139 mm
    with_ref = post_multipass(result, tmp_path / "ref", speed=50 / 3.6)
    assert with_ref["reference_wavelength_m"] == pytest.approx(0.1389, abs=1e-4)
    np.testing.assert_array_equal(with_ref["cg_reference_left_db"], result.corrugation_grade(0.1389, "left"))
    header = (tmp_path / "ref" / "table_corrugation_grade.csv").read_text().splitlines()[0]
    assert header.split(",")[3:5] == ["cg_reference_left_db_re_1um", "cg_reference_right_db_re_1um"]
    with pytest.raises(ValueError, match=r"speed must be > 0 \[m/s\], got 0.0"):
        post_multipass(result, tmp_path / "bad", speed=0.0)


def test_runner_profile_holds_the_edge_values_beyond_the_run():
    from cosim.post.evolution import PROFILE_PAD, runner_profile

    s = 10.0 + np.arange(1000) * 1e-3
    z = -1e-4 + 1e-8 * np.sin(2 * np.pi * s / 0.07)
    s_ext, z_left, z_right = runner_profile(SCENARIO, s, z, 2 * z)
    # from -PROFILE_PAD to the run's distance (the alignment, 160 m) + PROFILE_PAD, edges held: the
    # worn rail continues instead of stepping back to z = 0 (contact.model's value outside the grid)
    assert s_ext[0] == -PROFILE_PAD and s_ext[-1] == SCENARIO.run_distance + PROFILE_PAD
    assert z_left[0] == z[0] and z_left[-1] == z[-1] and z_right[-1] == 2 * z[-1]
    np.testing.assert_array_equal(s_ext[1:-1], s)


def test_feedback_window_keeps_curve_wear_and_smooths_elsewhere():
    """MultipassParams.feedback = "curve": full wear on the curve body, only its 1 m running mean outside."""
    from cosim.post.evolution import _fed_back, feedback_weight

    scenario = Scenario.from_dict({"name": "window", "track": {"tangent_length": 10.0,
                                   "transition_length": 20.0, "curve_length": 40.0}})
    s = np.arange(0.0, 80.0, 1e-3)
    weight = feedback_weight(scenario, s, taper=2.0)
    # Curve body 30-70 m: weight 1 from 32 to 68 m, 0 outside 30-70 m, raised cosine between.
    assert np.all(weight[(s >= 32.0) & (s <= 68.0)] == 1.0)
    assert np.all(weight[(s <= 30.0) | (s >= 70.0)] == 0.0)
    assert weight[np.argmin(np.abs(s - 31.0))] == pytest.approx(0.5, abs=1e-3)
    # A 5 mm wear spike at the transition end (s = 30 m) is smeared to its 1 m mean (x 5e-3); the same
    # spike inside the curve (s = 50 m) is kept whole.
    per_vehicle = np.full_like(s, 1e-8)
    for at in (30.0, 50.0):
        per_vehicle[np.abs(s - at) < 2.5e-3] += 1e-8
    fed = _fed_back(per_vehicle, weight, 1e-3, 1.0)
    assert fed[np.argmin(np.abs(s - 50.0))] == pytest.approx(2e-8, rel=1e-9)
    assert fed[np.argmin(np.abs(s - 30.0))] == pytest.approx(1e-8 * (1 + 5e-3), rel=1e-3)
    # Long-wave (mean) wear is fed back everywhere: the mean depth is preserved away from the ends.
    assert fed[(s > 5) & (s < 75)].mean() == pytest.approx(per_vehicle[(s > 5) & (s < 75)].mean(), rel=1e-3)


def test_feedback_option_is_validated():
    with pytest.raises(ValueError, match="feedback must be one of 'curve', 'all', got 'rails'"):
        MultipassParams(feedback="rails")
    with pytest.raises(ValueError, match=r"feedback_taper must be > 0 \[m\]"):
        MultipassParams(feedback_taper=0.0)
