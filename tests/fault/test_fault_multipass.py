"""Fault injection on `cosim multipass` (issue 13, item 3): SIGINT/SIGTERM/SIGKILL during the loop keep
every completed update; a new multi-pass does not delete them unasked; `--resume` continues them to the
same result as an uninterrupted loop. Stand-in simulation (`tests.fault.fake_cosim`, a synthetic log of
6500 steps per simulation)."""
from __future__ import annotations

import hashlib
import signal
import time

import numpy as np
import pytest

import cosim.post.multipass_file as multipass_file
from tests.fault.test_fault_outdir import cosim, one_line, start

ARGS = ["--vehicles", "1000", "--initial-vehicles", "10", "--update-floor-um", "0.002",
        "--resimulate-floor-um", "0.006", "-q"]
STEPS = {"FAKE_STEPS": 6500}


@pytest.fixture(scope="module")
def scenario(tmp_path_factory):
    path = tmp_path_factory.mktemp("scenario") / "mp.toml"
    # 2e-4 s steps keep the stand-in logs small (as tests/unit/test_post_multipass.py)
    path.write_text('name = "mp"\n[solver]\ntime_step = 2e-4\n')
    return path


@pytest.fixture(scope="module")
def uninterrupted(scenario, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("straight")
    status, err = cosim(["multipass", scenario, "--out", tmp / "out", *ARGS], tmp, **STEPS)
    assert status == 0, err
    return multipass_file.read_multipass(tmp / "out" / "multipass.h5")


@pytest.mark.parametrize("sig", [signal.SIGTERM, pytest.param(signal.SIGKILL, marks=pytest.mark.slow)])
def test_a_stopped_multipass_keeps_its_updates_and_resumes(tmp_path, scenario, uninterrupted, sig):
    out = tmp_path / "out"
    process, err = start(["multipass", scenario, "--out", out, *ARGS], tmp_path, "mp", FAKE_RUN_SLEEP=1,
                         **STEPS)
    end = time.monotonic() + 60
    while err.read_text().count("fake: run started") < 2:  # inside the second simulation
        assert process.poll() is None and time.monotonic() < end, err.read_text()
        time.sleep(0.02)
    process.send_signal(sig)
    status = process.wait(timeout=30)
    kept = out / ("multipass.h5.partial" if sig == signal.SIGKILL else "multipass.incomplete.h5")
    if sig == signal.SIGKILL:
        assert status == -signal.SIGKILL
    else:
        assert status == 128 + sig
        assert "interrupted (SIGTERM)" in one_line(err.read_text(), "cosim: interrupted")
    state = multipass_file.read_checkpoint(kept)
    first = list(uninterrupted.cumulative_vehicles[:len(state["cumulative"])])
    assert state["cumulative"] == first and len(first) >= 1  # the updates before the 2nd simulation
    digest = hashlib.sha256(kept.read_bytes()).hexdigest()
    # a new multi-pass into the folder refuses to delete them
    status, text = cosim(["multipass", scenario, "--out", out, *ARGS], tmp_path, "again", **STEPS)
    assert status == 2 and "--resume" in one_line(text, "cosim: error: ")
    assert hashlib.sha256(kept.read_bytes()).hexdigest() == digest
    status, text = cosim(["multipass", scenario, "--out", out, *ARGS, "--resume"], tmp_path, "resume",
                         **STEPS)
    assert status == 0, text
    resumed = multipass_file.read_multipass(out / "multipass.h5")
    # the same loop as without the interruption: updates, simulations and final profile (the stand-in
    # runs are deterministic, the resumed state is rebuilt exactly from the file's Eq. 35 record)
    np.testing.assert_array_equal(resumed.cumulative_vehicles, uninterrupted.cumulative_vehicles)
    np.testing.assert_array_equal(resumed.simulated, uninterrupted.simulated)
    for side in ("left", "right"):
        np.testing.assert_allclose(resumed.profile[side], uninterrupted.profile[side], rtol=0,
                                   atol=1e-12 * np.max(np.abs(uninterrupted.profile[side])))


def test_an_interrupt_between_simulations_keeps_every_completed_update(tmp_path, monkeypatch):
    """Item 3: Ctrl-C outside a simulation (here in the spectrum of the 4th update) kept nothing
    before; now the three completed updates are published as multipass.incomplete.h5, and a new
    multi-pass without --resume/--restart refuses to delete them."""
    import cosim.post.evolution as evolution
    from cosim.errors import CosimError, MultipassStopped
    from cosim.post.evolution import MultipassParams, multipass
    from cosim.scenario import Scenario
    from tests.helpers import synthetic_run

    scenario = Scenario.from_dict({"name": "mp", "solver": {"time_step": 2e-4}})
    params = MultipassParams(max_vehicles=1000, initial_vehicles=10, update_absolute=2e-9,
                             resimulate_absolute=6e-9)
    calls = []
    real_spectrum = evolution.spectrum

    def spectrum(*args, **kw):
        calls.append(1)
        if len(calls) == 7:  # two sides per update: the 4th update's first spectrum
            raise KeyboardInterrupt
        return real_spectrum(*args, **kw)

    monkeypatch.setattr(evolution, "spectrum", spectrum)

    def runner(scenario, out, rail_vertical_profile=None):
        return synthetic_run(out, n_steps=6500, scenario=scenario, ripple=0.05, ripple_frequency=200.0)

    with pytest.raises(MultipassStopped, match="between simulations"):
        multipass(scenario, tmp_path, params, runner=runner, progress=False)
    kept = multipass_file.read_checkpoint(tmp_path / "multipass.incomplete.h5")
    assert len(kept["cumulative"]) == 3 and not (tmp_path / "multipass.h5.partial").exists()
    monkeypatch.setattr(evolution, "spectrum", real_spectrum)
    with pytest.raises(CosimError, match="--resume"):
        multipass(scenario, tmp_path, params, runner=runner, progress=False)
    result = multipass(scenario, tmp_path, params, runner=runner, progress=False, resume=True)
    assert result.cumulative_vehicles[-1] == 1000 and result.cumulative_vehicles[:3].tolist() == \
        kept["cumulative"]
