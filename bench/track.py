"""Benchmarks of the track models: FE harmonic receptance sweep, modal extraction, modal time step.

Run from the project root: `python bench/track.py` (or `make bench`). Each measured item is one
function returning its median time, so further items (e.g. the periodic generalised-wavenumber
receptance of track_models.periodic) can be added beside them. Targets (issue #3): a 2000-frequency FE
harmonic sweep <= 10 s, modal extraction of the 60 m track to 2.5 kHz <= 20 s.
"""

from __future__ import annotations

import os

# Single-threaded BLAS unless the caller chose otherwise: on the shared 2-core machines a
# multi-threaded OpenBLAS under oversubscription made the same ARPACK extraction take 2-20 s.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import platform  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without install

from track_models import DiscreteTrack  # noqa: E402
from track_models.modal import ModalRail  # noqa: E402

REPEATS = 3


def machine() -> str:
    """CPU model name (lscpu), core count and Python version."""
    model = platform.processor() or "unknown CPU"
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True, timeout=10).stdout
        for line in out.splitlines():
            if line.startswith("Model name:"):
                model = line.split(":", 1)[1].strip()
                break
    except (OSError, subprocess.SubprocessError):
        pass
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "default")
    return (
        f"{model}, {os.cpu_count()} logical CPUs, OPENBLAS_NUM_THREADS={threads}, "
        f"Python {platform.python_version()}"
    )


def _median_time(function, repeats: int = REPEATS) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def bench_fe_receptance(n_freqs: int = 2000) -> float:
    """Median time [s] of a 2000-frequency vertical FE harmonic receptance sweep, 10-2000 Hz, 60 m track."""
    track = DiscreteTrack()
    freqs = np.linspace(10.0, 2000.0, n_freqs)
    x = track.midspan_position()
    track.receptance(freqs[:2], x)  # assembly and banded storage are built once per track
    return _median_time(lambda: track.receptance(freqs, x))


def bench_fe_receptance_curved_lateral(n_freqs: int = 2000) -> float:
    """Same sweep, lateral direction, R = 300 m (the curved case of the paper's Fig. 5)."""
    track = DiscreteTrack(radius=300.0)
    freqs = np.linspace(10.0, 2000.0, n_freqs)
    x = track.midspan_position()
    track.receptance(freqs[:2], x, "lateral")
    return _median_time(lambda: track.receptance(freqs, x, "lateral"))


def bench_modal_extraction(f_max: float = 2500.0) -> tuple[float, int]:
    """Median time [s] of modes(2.5 kHz) for the 60 m track (100 bays at 0.6 m), fresh track each time."""
    counts = []

    def run():
        counts.append(len(DiscreteTrack(radius=300.0).modes(f_max)))

    return _median_time(run), counts[-1]


def bench_modal_model_build(f_max: float = 2500.0) -> float:
    """Median time [s] of ModalRail.from_track(2.5 kHz) after modes: damping, residual, diagonalisation."""
    track = DiscreteTrack(radius=300.0)
    track.modes(f_max)
    return _median_time(lambda: ModalRail.from_track(track, f_max))


def bench_modal_step(radius: float = 300.0, direction: str = "vertical", n_steps: int = 5000) -> float:
    """Median time [us] of one ModalRail.step with 4 wheel loads (60 m, modes to 2.5 kHz, full damping)."""
    model = ModalRail.from_track(DiscreteTrack(radius=radius), 2500.0)
    dt, speed = 7e-5, 50.0 / 3.6
    x0 = np.array([15.0, 17.5, 30.0, 32.5])
    force = (
        np.full(4, -70e3)
        if direction == "vertical"
        else np.column_stack([np.full(4, 5e3), np.full(4, -70e3)])
    )
    model.set_static(x0, force, direction)
    model.step(dt, x0, force, direction)  # compile the numba kernels outside the timing

    def run():
        for i in range(n_steps):
            model.step(dt, x0 + speed * dt * (i + 1), force, direction)

    return _median_time(run) / n_steps * 1e6


def bench_modal_predict(n_calls: int = 2000) -> float:
    """Median time [us] of one ModalRail.predict (4 wheels, both directions, straight 60 m track)."""
    model = ModalRail.from_track(DiscreteTrack(), 2500.0)
    x0 = np.array([15.0, 17.5, 30.0, 32.5])
    model.predict(7e-5, x0, "both")

    def run():
        for _ in range(n_calls):
            model.predict(7e-5, x0, "both")

    return _median_time(run) / n_calls * 1e6


def main() -> None:
    print(f"machine: {machine()}")
    t = bench_fe_receptance()
    print(
        f"FE harmonic receptance, 2000 frequencies, vertical, 60 m:    median {t:6.2f} s   (target <= 10 s)"
    )
    t = bench_fe_receptance_curved_lateral()
    print(f"FE harmonic receptance, 2000 frequencies, lateral, R=300 m:  median {t:6.2f} s")
    t, n = bench_modal_extraction()
    print(
        f"modal extraction to 2.5 kHz, 60 m, R=300 m ({n} modes):       median {t:6.2f} s   (target <= 20 s)"
    )
    t = bench_modal_model_build()
    print(f"modal model build (damping, residual, diagonalisation):     median {t:6.2f} s")
    for radius, direction in ((300.0, "vertical"), (float("inf"), "vertical"), (float("inf"), "both")):
        t = bench_modal_step(radius, direction)
        print(f"ModalRail.step, 4 loads ({direction:8s}), R={radius:<5g} m, full damping: median {t:6.1f} us")
    t = bench_modal_predict()
    print(f"ModalRail.predict, 4 loads (both), straight:                 median {t:6.1f} us")


if __name__ == "__main__":
    main()
