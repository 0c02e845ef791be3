"""Property (issue 13): every generated scenario is either run or refused with one line
`cosim: error: ...`; none ends in a traceback or hangs (a time limit per case).

The default version (20 examples) drives the whole command line -- TOML parsing, validation, the
physics and size limits of `cosim.limits`, the output folder -- with a stand-in for the simulation;
the slow one (`-m slow`, 25 examples; more with COSIM_PROPERTY_EXAMPLES=N) builds the real model and
integrates its first steps.
"""
from __future__ import annotations

import math
import os
import signal
import sys
import types

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from cosim.cli import main
from tests.helpers import synthetic_run

CASE_SECONDS = 120  # [s] a case running longer counts as a hang
SMOKE = os.path.join(os.path.dirname(__file__), "..", "..", "scenarios", "smoke.toml")
#: examples per run: 20 (default suite), more with COSIM_PROPERTY_EXAMPLES=N
EXAMPLES = int(os.environ.get("COSIM_PROPERTY_EXAMPLES", "20"))

floats = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=1e-300, max_value=1e300),
    st.sampled_from([0.0, -1.0, 1e-300, 1e300, 2.0**64]),
)
KEYS = {
    "operation.speed_kmh": st.one_of(st.floats(1.0, 120.0), floats),
    "operation.friction": st.one_of(st.floats(0.05, 0.6), floats),
    "solver.time_step": st.one_of(st.floats(1e-5, 2e-4), st.floats(1e-16, 1e-2), floats),
    "solver.duration": st.one_of(st.floats(0.001, 0.01), floats),
    "track.radius": st.one_of(st.floats(150.0, 5000.0), floats),
    "track.cant_mm": st.one_of(st.floats(0.0, 150.0), floats),
    "track.sleeper_spacing": st.one_of(st.floats(0.5, 0.8), floats),
    "track.irregularity_seed": st.one_of(st.integers(0, 2**80), st.integers(-5, 5)),
    "track.rail_modes_max_frequency": st.one_of(st.floats(500.0, 3000.0), floats),
    "track.flexible": st.booleans(),
    "solver.log_every": st.one_of(st.integers(1, 10), st.integers(-3, 2**70)),
}


def _toml(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    return str(value)


scenarios = st.dictionaries(st.sampled_from(sorted(KEYS)), st.just(None), max_size=5).flatmap(
    lambda chosen: st.fixed_dictionaries({k: KEYS[k] for k in chosen}))


def _alarm(signum, frame):
    raise TimeoutError("case took too long")


def _outcome(tmp_path, overrides, capsys) -> tuple[int, list[str]]:
    out = tmp_path / "out"
    argv = ["run", SMOKE, "--out", str(out), "--no-post", "-q"]
    for key, value in overrides.items():
        argv += ["--set", f"{key}={_toml(value)}"]
    if "solver.duration" not in overrides:
        argv += ["--set", "solver.duration=0.005"]  # the first steps only
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(CASE_SECONDS)
    try:
        status = main(argv)
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    err = [line for line in capsys.readouterr().err.splitlines() if not line.startswith("WARNING ")]
    return status, err


def _assert_ran_or_refused(status, err, overrides):
    event("ran" if status == 0 else "refused")  # counts with --hypothesis-show-statistics
    assert status in (0, 2), (status, overrides)
    if status == 0:
        assert err == [], (err, overrides)
    else:
        assert len(err) == 1 and err[0].startswith("cosim: error: "), (err, overrides)  # no traceback


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(overrides=scenarios)
def test_every_scenario_is_run_or_refused_in_one_line(tmp_path, capsys, monkeypatch, overrides):
    module = types.ModuleType("cosim.simulation")

    def run(scenario, out, **kw):  # as cosim.simulation.run up to the build: the limits, then a log
        from cosim.limits import check

        check(scenario, out.parent)
        return synthetic_run(out, n_steps=10, scenario=scenario)

    module.run = run
    monkeypatch.setitem(sys.modules, "cosim.simulation", module)
    status, err = _outcome(tmp_path, overrides, capsys)
    _assert_ran_or_refused(status, err, overrides)


@pytest.mark.slow
@settings(max_examples=max(EXAMPLES, 25), deadline=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(overrides=scenarios)
def test_every_scenario_runs_its_first_steps_or_is_refused(tmp_path, capsys, overrides):
    status, err = _outcome(tmp_path, overrides, capsys)
    assert not any("case took too long" in line for line in err), overrides  # no hang
    _assert_ran_or_refused(status, err, overrides)
