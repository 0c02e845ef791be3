"""`cosim` with a fast stand-in simulation and post-processing, for the fault-injection subprocess tests.

    python -m tests.fault.fake_cosim run SCENARIO --out DIR ...   (any `cosim` command line)

Environment: FAKE_STEPS logged steps of the stand-in run (default 50); FAKE_RUN_SLEEP [s] the
stand-in run waits this long with its log open (a long run to interrupt or to collide with);
FAKE_RUN_FAIL=1 it then fails with a ContactLossError; FAKE_WRAP=1 it reports an interrupt as a
CosimError, as Exudyn does with a KeyboardInterrupt raised in a user function; FAKE_POST_SLEEP [s]
the stand-in post-processing waits this long after writing part of its files; FAKE_REAL_POST=1 uses
the real `cosim.post.post_run`. Lines on stderr ("fake: run started <name>", "fake: post started")
tell the test when to send a signal.
"""
from __future__ import annotations

import json
import os
import sys
import time
import types
from pathlib import Path

import cosim.log
from cosim.errors import ContactLossError, CosimError
from tests.helpers import synthetic_run


def _note(text: str) -> None:
    sys.stderr.write(f"fake: {text}\n")
    sys.stderr.flush()


def _slow_run(scenario, out, rail_vertical_profile=None, progress=True, **kw):
    delay = float(os.environ.get("FAKE_RUN_SLEEP", "0"))
    fail = os.environ.get("FAKE_RUN_FAIL") == "1"
    original = cosim.log.RunLogWriter.extend

    def extend(self, block):  # the log is open (run.h5.partial exists) while the "simulation" runs
        _note(f"run started {scenario.name}")
        try:
            time.sleep(delay)
        except KeyboardInterrupt as e:
            if os.environ.get("FAKE_WRAP") == "1":
                raise CosimError(f"solver failed: {e!r}") from None
            raise
        if fail:
            raise ContactLossError(0.15, 2.1, 1, "right", -1e-4)
        original(self, block)

    cosim.log.RunLogWriter.extend = extend
    try:
        return synthetic_run(out, n_steps=int(os.environ.get("FAKE_STEPS", "50")), scenario=scenario,
                             ripple=0.05, ripple_frequency=200.0)
    finally:
        cosim.log.RunLogWriter.extend = original


def _post_run(run_h5, out_dir):
    if os.environ.get("FAKE_REAL_POST") == "1":
        from cosim.post.report import post_run

        _note("post started")
        return post_run(run_h5, out_dir, figures=False)
    with cosim.log.open_run(run_h5) as run:
        summary = {"name": run.scenario.name, "steps": run.n_steps, "created": run.metadata["created_utc"]}
    out = Path(out_dir)
    (out / "table_growth.csv").write_text("frequency_hz,g_c_general,g_c_eq15\n100,1,1\n")
    _note("post started")
    time.sleep(float(os.environ.get("FAKE_POST_SLEEP", "0")))
    (out / "summary.json").write_text(json.dumps(summary))
    return summary


def main() -> int:
    simulation = types.ModuleType("cosim.simulation")
    simulation.run = _slow_run
    sys.modules["cosim.simulation"] = simulation
    import cosim.post

    cosim.post.post_run = _post_run  # the real package (the multi-pass loop lives there), a fast post_run
    from cosim.cli import main as cosim_main

    return cosim_main(sys.argv[1:])


if __name__ == "__main__":
    sys.exit(main())
