"""Fault injection on the output folder (issue 13, items 1 and 2): two writers, failed, interrupted and
killed re-runs, stale results, bad --out. Subprocesses of `cosim` with a fast stand-in simulation
(`tests.fault.fake_cosim`), so each case takes about a second."""
from __future__ import annotations

import hashlib
import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

import cosim.files as files
from cosim.errors import ResultsError
from cosim.log import open_run


def read_manifest(folder):  # looked up at call time, so the file imports on the pre-issue-13 code too
    return files.read_manifest(folder)


def read_summary(path):
    return files.read_summary(path)

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "scenarios" / "smoke.toml"
ENV = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "PYTHONPATH": str(ROOT)}


def start(args, tmp_path: Path, name: str, **env) -> tuple[subprocess.Popen, Path]:
    """Start the stand-in `cosim ARGS`; its stderr goes to tmp_path/name.err (polled by `wait_for`)."""
    err = tmp_path / f"{name}.err"
    process = subprocess.Popen([sys.executable, "-m", "tests.fault.fake_cosim", *map(str, args)], cwd=ROOT,
                               env={**ENV, **{k: str(v) for k, v in env.items()}},
                               stdout=subprocess.DEVNULL, stderr=open(err, "w"))
    return process, err


def cosim(args, tmp_path: Path, name: str = "cmd", **env) -> tuple[int, str]:
    process, err = start(args, tmp_path, name, **env)
    return process.wait(timeout=60), err.read_text()


def wait_for(err: Path, text: str, process: subprocess.Popen, timeout: float = 30.0) -> None:
    end = time.monotonic() + timeout
    while text not in err.read_text():
        assert process.poll() is None, f"process ended before {text!r}: {err.read_text()}"
        assert time.monotonic() < end, f"no {text!r} within {timeout} s"
        time.sleep(0.02)


def digest(folder: Path) -> dict[str, str]:
    """SHA-256 of every result file of a folder (lock file excluded)."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file() and p.name != ".cosim.lock"}


def assert_consistent(folder: Path) -> None:
    """The folder's manifest names the run.h5 beside it and every listed file exists."""
    manifest = read_manifest(folder)
    assert manifest is not None, f"{folder}: no manifest"
    assert manifest["run_log"] == files.run_identity(folder / "run.h5")  # the results belong to this log
    for rel in manifest["files"]:
        assert (folder / rel).is_file(), rel
    if "summary.json" in manifest["files"]:
        read_summary(folder / "summary.json")


def one_line(err: str, prefix: str) -> str:
    lines = [line for line in err.splitlines() if not line.startswith("fake: ")]
    assert len(lines) == 1 and lines[0].startswith(prefix), err  # one line, no traceback
    return lines[0]


def test_a_second_writer_is_refused_and_the_first_run_is_intact(tmp_path):
    """Item 1: the second `cosim run` on a folder in use fails at once; the first completes unharmed."""
    out = tmp_path / "out"
    # 4 s inside the run: the second command must start within it (python start-up on a loaded machine)
    first, first_err = start(["run", SMOKE, "--out", out, "-q"], tmp_path, "first", FAKE_RUN_SLEEP=4)
    wait_for(first_err, "fake: run started", first)
    status, err = cosim(["run", SMOKE, "--out", out, "-q"], tmp_path, "second")
    assert status == 2
    assert "in use by another cosim process" in one_line(err, "cosim: error: ")
    assert first.wait(timeout=60) == 0, first_err.read_text()
    with open_run(out / "run.h5") as run:
        assert run.n_steps == 50  # the stand-in run's 50 rows, none lost to the second writer
    assert_consistent(out)


def test_a_failed_rerun_keeps_the_previous_results(tmp_path):
    """Item 2: a re-run that fails leaves the earlier run.h5, summary and manifest byte-identical."""
    out = tmp_path / "out"
    assert cosim(["run", SMOKE, "--out", out, "-q"], tmp_path)[0] == 0
    before = digest(out)
    status, err = cosim(["run", SMOKE, "--out", out, "-q"], tmp_path, "rerun", FAKE_RUN_FAIL=1)
    assert status == 2 and "lost contact" in one_line(err, "cosim: error: ")
    assert digest(out) == before
    assert_consistent(out)


@pytest.mark.parametrize("sig, moment", [
    (signal.SIGINT, "run started"), (signal.SIGTERM, "post started"),
    pytest.param(signal.SIGKILL, "run started", marks=pytest.mark.slow), (signal.SIGKILL, "post started")])
def test_an_interrupted_rerun_keeps_the_previous_results(tmp_path, sig, moment):
    """Items 2 and 3: SIGINT/SIGTERM/SIGKILL during a re-run's simulation or post-processing: the old
    results stay complete and byte-identical; SIGINT/SIGTERM end with one line and status 128+signal."""
    out = tmp_path / "out"
    assert cosim(["run", SMOKE, "--out", out, "-q"], tmp_path)[0] == 0
    before = digest(out)
    process, err = start(["run", SMOKE, "--out", out, "-q"], tmp_path, "rerun",
                         FAKE_RUN_SLEEP=5 if moment == "run started" else 0, FAKE_POST_SLEEP=5)
    wait_for(err, f"fake: {moment}", process)
    t0 = time.monotonic()
    process.send_signal(sig)
    status = process.wait(timeout=30)
    assert time.monotonic() - t0 < 3.0  # prompt: well before the 5 s the stand-in would still sleep
    if sig == signal.SIGKILL:
        assert status == -signal.SIGKILL
    else:
        assert status == 128 + sig
        assert "interrupted" in one_line(err.read_text(), "cosim: interrupted (")
    after = digest(out)
    after.pop(".staging/run.h5.partial", None)  # SIGKILL leaves its staging area; the next run removes it
    assert {k: v for k, v in after.items() if not k.startswith(".staging")} == before
    assert_consistent(out)
    assert cosim(["run", SMOKE, "--out", out, "-q"], tmp_path, "again")[0] == 0  # takes the folder over
    assert not (out / ".staging").exists()
    assert_consistent(out)


def test_signals_at_random_moments_never_lose_or_mix_results(tmp_path):
    """SIGINT/SIGTERM/SIGKILL at random times (seeded) of a re-run: afterwards the folder holds either
    the old or the new complete result set, consistent with its manifest, or (SIGKILL inside the
    commit's few renames) no manifest at all, which the readers refuse."""
    rng = random.Random(13)
    out = tmp_path / "out"
    assert cosim(["run", SMOKE, "--out", out, "-q"], tmp_path)[0] == 0
    for k in range(4):
        sig = rng.choice([signal.SIGINT, signal.SIGTERM, signal.SIGKILL])
        process, _ = start(["run", SMOKE, "--out", out, "-q"], tmp_path, f"r{k}", FAKE_RUN_SLEEP=0.2,
                           FAKE_POST_SLEEP=0.2)
        time.sleep(rng.uniform(0.3, 1.3))  # from start-up through the run, post and commit
        process.send_signal(sig)
        status = process.wait(timeout=30)
        assert status in (0, 128 + sig, -sig), status
        if read_manifest(out) is None:
            assert sig == signal.SIGKILL and status == -sig
            with pytest.raises(ResultsError, match="no manifest.json"):
                read_summary(out / "summary.json")
            assert cosim(["run", SMOKE, "--out", out, "-q"], tmp_path)[0] == 0
        assert_consistent(out)


def test_a_summary_of_another_run_is_refused(tmp_path):
    """Item 2: a summary.json left beside a newer run.h5 is not read as its result."""
    a, b = tmp_path / "a", tmp_path / "b"
    assert cosim(["run", SMOKE, "--out", a, "-q"], tmp_path)[0] == 0
    assert cosim(["run", SMOKE, "--out", b, "-q", "--set", "track.radius=400"], tmp_path)[0] == 0
    stale = tmp_path / "c"  # a log and a summary of another run, no manifest
    stale.mkdir()
    (stale / "run.h5").write_bytes((a / "run.h5").read_bytes())
    (stale / "summary.json").write_bytes((b / "summary.json").read_bytes())
    with pytest.raises(ResultsError, match="no manifest.json"):
        read_summary(stale / "summary.json")
    # the manifest of the R = 400 m run beside the R = 300 m log: another input hash
    (a / "manifest.json").write_bytes((b / "manifest.json").read_bytes())
    with pytest.raises(ResultsError, match="another run log"):
        read_summary(a / "summary.json")


def test_a_rerun_without_post_removes_the_old_summary(tmp_path):
    """Item 2: `run --no-post` into a post-processed folder: the old summary goes with the old log."""
    out = tmp_path / "out"
    assert cosim(["run", SMOKE, "--out", out, "-q"], tmp_path)[0] == 0
    assert cosim(["run", SMOKE, "--out", out, "-q", "--no-post"], tmp_path)[0] == 0
    assert not (out / "summary.json").exists() and not (out / "table_growth.csv").exists()
    assert read_manifest(out)["files"] == ["run.h5"]
    assert_consistent(out)


def test_post_into_the_run_folder_commits_with_the_log(tmp_path):
    out = tmp_path / "out"
    assert cosim(["run", SMOKE, "--out", out, "-q", "--no-post"], tmp_path)[0] == 0
    log = digest(out)["run.h5"]
    assert cosim(["post", out / "run.h5"], tmp_path)[0] == 0
    assert digest(out)["run.h5"] == log  # the log is kept, not rewritten
    assert read_manifest(out)["files"] == ["run.h5", "summary.json", "table_growth.csv"]
    assert_consistent(out)


def test_bad_out_folders_are_one_line_errors(tmp_path):
    afile = tmp_path / "file"
    afile.write_text("not a folder")
    status, err = cosim(["run", SMOKE, "--out", afile, "-q"], tmp_path)
    assert status == 2 and "is a file, not a folder" in one_line(err, "cosim: error: ")
    status, err = cosim(["run", SMOKE, "--out", afile / "sub", "-q"], tmp_path, "under")
    assert status == 2 and "cannot create it" in one_line(err, "cosim: error: ")
    if os.geteuid() != 0:  # root writes into read-only folders
        readonly = tmp_path / "ro"
        readonly.mkdir(mode=0o555)
        status, err = cosim(["run", SMOKE, "--out", readonly, "-q"], tmp_path, "ro")
        assert status == 2 and "Permission denied" in one_line(err, "cosim: error: ")


def test_check_of_a_missing_folder_fails(tmp_path):
    """Item 6: `cosim check /no/such/dir` exits non-zero with one line (was: exit 0, 'passed')."""
    status, err = cosim(["check", tmp_path / "no" / "such" / "dir"], tmp_path)
    assert status == 2 and "results folder not found" in one_line(err, "cosim: error: ")


def test_the_manifest_hash_follows_the_inputs(tmp_path):
    """The manifest's input hash changes with the scenario (resolved TOML), not with the run time."""
    a, b = tmp_path / "a", tmp_path / "b"
    assert cosim(["run", SMOKE, "--out", a, "-q"], tmp_path)[0] == 0
    assert cosim(["run", SMOKE, "--out", b, "-q", "--set", "operation.friction=0.3"], tmp_path)[0] == 0
    ha = json.loads((a / "manifest.json").read_text())["run_log"]["input_hash"]
    hb = json.loads((b / "manifest.json").read_text())["run_log"]["input_hash"]
    assert ha != hb
