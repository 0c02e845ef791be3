"""Benchmark of the post-processing of one 500 m single-pass run (issue #5 target: <= 10 s, <= 2 GB).

A synthetic run log with all 8 wheel contacts logged at dt = 7e-5 s over 500 m at 50 km/h
(500 / 13.889 / 7e-5 = 514,286 steps) is written once with `tests.helpers.synthetic_run` (normal-force
ripple at the sleeper-passing frequency so that the spectra are not trivial), then a fresh process
times, three times each:

    wear     `cosim.post.wear` of both rails on the 1 mm grid (4 wheels x 514k steps per rail)
    spectra  one-third-octave spectra of both wear profiles (curve body, ~440 m)
    growth   `cosim.post.growth` of the run (contact parameters from the log + periodic receptances)

and prints the medians and the process's peak resident memory (resource.getrusage ru_maxrss, which
for the measuring process includes reading the log).  The log is written in a separate process so
that its writer's memory is not counted.

Usage:  .venv/bin/python bench/post.py [--steps N] [--keep PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SPEED = 50.0 / 3.6  # [m/s]
TIME_STEP = 7e-5  # [s]
DISTANCE = 500.0  # [m]


def _scenario():
    from cosim.scenario import Scenario

    return Scenario.from_dict(
        {
            "name": "bench-post-500m",
            "track": {
                "radius": 300.0,
                "tangent_length": 20.0,
                "transition_length": 40.0,
                "curve_length": 440.0,
            },
            "solver": {"time_step": TIME_STEP},
        }
    )


def write_log(path: Path, n_steps: int) -> None:
    from tests.helpers import synthetic_run  # the test suite's synthetic log (not a library function)

    synthetic_run(path, n_steps=n_steps, scenario=_scenario(), ripple=0.05)


def measure(path: Path, repeats: int = 3) -> dict:
    import numpy as np

    from cosim.post import growth, spectrum, wear

    timings = {"wear": [], "spectra": [], "growth": [], "total": []}
    scenario = _scenario()
    lo = scenario.track.tangent_length + scenario.track.transition_length
    hi = lo + scenario.track.curve_length
    result = {}
    for _ in range(repeats):
        t0 = time.perf_counter()
        rails = {side: wear(path, rail=side) for side in ("left", "right")}
        t1 = time.perf_counter()
        spectra = {}
        for side, w in rails.items():
            part = w.crop(max(lo, w.x[0]), min(hi, w.x[-1]))
            spectra[side] = spectrum(part.x, part.depth)
        t2 = time.perf_counter()
        g = growth(path)
        t3 = time.perf_counter()
        timings["wear"].append(t1 - t0)
        timings["spectra"].append(t2 - t1)
        timings["growth"].append(t3 - t2)
        timings["total"].append(t3 - t0)
        result = {
            "cells": int(rails["left"].x.size),
            "mean_depth_m": float(np.mean(rails["left"].depth)),
            "primary_frequency_hz": g.primary_frequency,
        }
    peak_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux
    return {
        "median_s": {k: statistics.median(v) for k, v in timings.items()},
        "all_s": timings,
        "peak_rss_mb": peak_kib / 1024.0,
        **result,
    }


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=int(round(DISTANCE / SPEED / TIME_STEP)))
    parser.add_argument("--keep", type=Path, default=None, help="write/reuse the log at this path")
    parser.add_argument("--write", type=Path, default=None, help=argparse.SUPPRESS)
    parser.add_argument("--measure", type=Path, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.write is not None:
        write_log(args.write, args.steps)
        return 0
    if args.measure is not None:
        print(json.dumps(measure(args.measure)))
        return 0

    with tempfile.TemporaryDirectory() as tmp:
        path = args.keep if args.keep is not None else Path(tmp) / "bench_post_run.h5"
        env = dict(os.environ, PYTHONPATH=str(ROOT))
        if not path.exists():
            t0 = time.perf_counter()
            subprocess.run(
                [sys.executable, __file__, "--steps", str(args.steps), "--write", str(path)],
                check=True,
                env=env,
            )
            print(
                f"wrote synthetic log: {args.steps} steps x 8 contacts, {path.stat().st_size / 1e6:.0f} MB, "
                f"{time.perf_counter() - t0:.1f} s"
            )
        # warm the numba cache of the wear kernel so that compilation is not timed
        warm = (
            "import numpy as np; from cosim.post.wear_depth import deposit_wear; "
            "deposit_wear(np.arange(10) * 1e-3, [4e-3], [5e-3], [1e-3], [1e-6], [1e-12])"
        )
        subprocess.run([sys.executable, "-c", warm], check=True, env=env)
        out = subprocess.run(
            [sys.executable, __file__, "--measure", str(path)],
            check=True,
            env=env,
            capture_output=True,
            text=True,
        )
        report = json.loads(out.stdout.strip().splitlines()[-1])
    m = report["median_s"]
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, {platform.platform()}"
    )
    print(
        f"grid cells per rail: {report['cells']}, mean depth per vehicle {report['mean_depth_m']:.3e} m, "
        f"G_c primary {report['primary_frequency_hz']:.0f} Hz"
    )
    print(
        f"median of 3 [s]: wear both rails {m['wear']:.2f}, spectra {m['spectra']:.2f}, "
        f"G_c {m['growth']:.2f}, total {m['total']:.2f}   (target <= 10 s)"
    )
    print(
        f"peak resident memory of the measuring process: {report['peak_rss_mb']:.0f} MB   (target <= 2048 MB)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
