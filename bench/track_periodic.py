"""Benchmark of the track receptance methods: a 2000-frequency sweep (10 Hz - 3 kHz) of the vertical
mid-span receptance of CHN60 at d_f = 0.6 m.

Cases:
  periodic, closed form        track_models.periodic.receptance, n_harmonics=None (Floquet transfer matrix)
  periodic, space harmonics    the same with n_harmonics=16, n_kappa=128 (the paper's Eq. 24 structure)
  continuous, closed form      track_models.analytic.continuous_receptance (s = k_z/d_f)
  FE rail, 100 bays            track_models.discrete.DiscreteTrack.receptance, 200 frequencies only
                               (one banded solve per frequency), for scale

Target (issue #3): the periodic sweep <= 0.5 s.  Run: ``.venv/bin/python bench/track_periodic.py``
(about 20 s).  Prints the median of repeated runs and the machine.
"""

from __future__ import annotations

import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from track_models import analytic, periodic  # noqa: E402
from track_models.discrete import DiscreteTrack  # noqa: E402
from track_models.sections import CHN60  # noqa: E402

FREQS = np.linspace(10.0, 3000.0, 2000)
D_F = 0.6
KZ, CZ = 40e6, 50e3


def _median_seconds(func, repeats: int) -> float:
    func()  # warm-up (imports, caches)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        func()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    cases = {
        "periodic, closed form (2000 f)": (
            lambda: periodic.receptance(FREQS, D_F / 2, "vertical", CHN60, D_F, KZ, CZ),
            7,
        ),
        "periodic, space harmonics N=16, 128 kappa (2000 f)": (
            lambda: periodic.receptance(
                FREQS, D_F / 2, "vertical", CHN60, D_F, KZ, CZ, n_harmonics=16, n_kappa=128
            ),
            5,
        ),
        "continuous, closed form (2000 f)": (
            lambda: analytic.continuous_receptance(
                FREQS, CHN60.E * CHN60.I_vertical, CHN60.mass_per_length, KZ / D_F, c=CZ / D_F
            ),
            21,
        ),
    }
    track = DiscreteTrack(section=CHN60, sleeper_spacing=D_F, n_bays=100, kz=KZ, cz=CZ, max_frequency=3000.0)
    few = FREQS[::10]
    cases["FE rail 100 bays (200 f)"] = (lambda: track.receptance(few, track.midspan_position()), 3)
    print(
        f"machine: {platform.node()} {platform.machine()} {platform.processor() or ''} "
        f"{os.cpu_count()} cpus, python {platform.python_version()}, numpy {np.__version__}"
    )
    for name, (func, repeats) in cases.items():
        seconds = _median_seconds(func, repeats)
        print(f"{name:55s} median {seconds * 1e3:9.1f} ms  ({repeats} runs)")


if __name__ == "__main__":
    main()
