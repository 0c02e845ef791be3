"""The shipped smoke scenario end to end, and interrupts of the real Exudyn run (issue 13, items 2, 4, 8).

Exudyn reports a KeyboardInterrupt raised in a Python user function as a generic solver error; these
tests check that SIGINT/SIGTERM still end `cosim run` as an interrupt (status 130/143, one line), and
that the previous complete results of the folder are kept byte-identical.
"""
from __future__ import annotations

import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cosim.files import read_summary
from tests.fault.test_fault_outdir import ENV, ROOT, assert_consistent, digest, one_line

SMOKE = ROOT / "scenarios" / "smoke.toml"


def cosim_real(out: Path, err: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "cosim", "run", str(SMOKE), "--out", str(out), "-q"],
                            cwd=ROOT, env=ENV, stdout=subprocess.DEVNULL, stderr=open(err, "w"))


def wait_for_file(path: Path, process: subprocess.Popen, timeout: float = 120.0) -> None:
    end = time.monotonic() + timeout
    while not path.exists():
        assert process.poll() is None, f"process ended before {path} appeared"
        assert time.monotonic() < end
        time.sleep(0.02)


def interrupt(out: Path, tmp_path: Path, sig: int, when: Path, delay: float) -> None:
    """Start a re-run into `out`, send `sig` `delay` s after `when` appears; it must end at once with
    one line and leave the previous results byte-identical."""
    before = digest(out)
    err = tmp_path / f"{sig}.err"
    process = cosim_real(out, err)
    wait_for_file(when, process)
    time.sleep(delay)
    t0 = time.monotonic()
    process.send_signal(sig)
    status = process.wait(timeout=60)
    # prompt: the handler runs between Python bytecodes, so one long compiled call (an eigen-solve, a
    # figure) delays it; 10 s allows that on a loaded 2-core machine (typically < 1 s measured)
    waited = time.monotonic() - t0
    assert waited < 10.0, f"took {waited:.1f} s to stop"
    assert status == 128 + sig
    assert f"interrupted ({signal.Signals(sig).name})" in one_line(err.read_text(), "cosim: interrupted")
    assert digest(out) == before  # nothing of the interrupted re-run is left, nothing old is lost
    assert_consistent(out)


def test_smoke_scenario_runs_and_an_interrupted_rerun_keeps_it(tmp_path):
    """Item 8: scenarios/smoke.toml completes with its post-processing (it lost contact at 0.15 s on a
    1:20 cant ramp); items 2/4: SIGINT in the middle of the real simulation of a re-run."""
    out = tmp_path / "smoke"
    err = tmp_path / "first.err"
    assert cosim_real(out, err).wait(timeout=300) == 0, err.read_text()
    summary = read_summary(out / "summary.json")
    inner = [r for r in summary.get("wear", "rails").values() if r["rail"] == "inner"]
    assert len(inner) == 1 and inner[0]["max_depth_per_vehicle_m"] > 0  # the curve wears its inner rail
    assert_consistent(out)
    interrupt(out, tmp_path, signal.SIGINT, out / ".staging" / "run.h5.partial", delay=0.5)


@pytest.mark.slow
def test_sigterm_during_the_real_post_processing_keeps_the_old_results(tmp_path):
    """Item 2: SIGTERM (a batch scheduler) while `cosim run` post-processes (was: exit 134, a new log
    beside the old summary)."""
    out = tmp_path / "smoke"
    first = cosim_real(out, tmp_path / "first.err")
    # how long the post-processing takes on this machine (from the finished log to the exit), so that
    # the signals land inside it on a quiet machine too (a fixed 2.5 s missed it on a fast one)
    wait_for_file(out / ".staging" / "run.h5", first, timeout=300)
    t_log = time.monotonic()
    assert first.wait(timeout=300) == 0
    post = time.monotonic() - t_log
    assert post > 0.5, f"post-processing took only {post:.2f} s: too short to interrupt reliably"
    for fraction in (0.1, 0.4, 0.7):
        interrupt(out, tmp_path, signal.SIGTERM, out / ".staging" / "run.h5", fraction * post)
