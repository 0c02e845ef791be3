"""Benchmark of the compiled FASTSIM kernel: one evaluation of 8 wheel/rail contacts per time step.

Prints the median wall time (many repetitions, after warm-up) of ``contact.fastsim.fastsim_batch``
for 8 contacts at 10x10 and 20x20 cells, called from Python (as a coupling callback would) and from
inside compiled code (the kernel cost alone), plus the Python-level ``creep_forces()`` wrapper for
reference.  Targets (DESIGN Sec. 7): <= 10 us at 10x10 and <= 30 us at 20x20 per call.

Run: ``.venv/bin/python bench/contact.py`` (from the project root).
"""
from __future__ import annotations

import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from contact import kalker  # noqa: E402
from contact.fastsim import N_OUT, creep_forces, fastsim_batch  # noqa: E402


def _cpu_model() -> str:
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return platform.processor() or "unknown CPU"


def _contacts(n=8, seed=1):
    """8 plausible metro wheel/rail contacts: tread and flange, moderate to saturated creepage."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(3e-3, 8e-3, n)
    b = a / rng.uniform(0.5, 2.5, n)
    N = rng.uniform(2e4, 8e4, n)
    mu = np.full(n, 0.35)
    G = np.full(n, 8.0e10)
    c11, c22, c23, _ = kalker.coefficients(a / b, 0.28)
    xi = rng.uniform(-3e-3, 3e-3, n)
    eta = rng.uniform(-6e-3, 6e-3, n)
    phi = rng.uniform(-1.0, 1.0, n)
    speed = np.full(n, 13.9)
    columns = (a, b, N, mu, G, c11, c22, c23, xi, eta, phi, speed)
    return [np.ascontiguousarray(x, dtype=np.float64) for x in columns]


@njit(cache=True)
def _loop_kernel(args, nx, ny, out, reps):
    a, b, N, mu, G, c11, c22, c23, xi, eta, phi, speed = args
    for _ in range(reps):
        fastsim_batch(a, b, N, mu, G, c11, c22, c23, xi, eta, phi, speed, nx, ny, out, 0, 0)


def _median_python_call(args, nx, ny, out, n_rep=20000):
    fastsim_batch(*args, nx, ny, out, 0, 0)  # warm-up / compile
    times = np.empty(n_rep)
    clock = time.perf_counter_ns
    for k in range(n_rep):
        t0 = clock()
        fastsim_batch(*args, nx, ny, out, 0, 0)
        times[k] = clock() - t0
    return float(np.median(times)) * 1e-3


def _median_in_compiled(args, nx, ny, out, reps=20, n_rep=3000):
    tup = tuple(args)
    _loop_kernel(tup, nx, ny, out, 1)  # compile
    times = np.empty(n_rep)
    for k in range(n_rep):
        t0 = time.perf_counter_ns()
        _loop_kernel(tup, nx, ny, out, reps)
        times[k] = (time.perf_counter_ns() - t0) / reps
    return float(np.median(times)) * 1e-3


def _median_wrapper(args, nx, ny, n_rep=2000):
    a, b, N, mu, G, _, _, _, xi, eta, phi, speed = args
    creep_forces(a, b, N, mu, G, 0.28, xi, eta, phi, speed=speed, nx=nx, ny=ny)
    times = np.empty(n_rep)
    for k in range(n_rep):
        t0 = time.perf_counter_ns()
        creep_forces(a, b, N, mu, G, 0.28, xi, eta, phi, speed=speed, nx=nx, ny=ny)
        times[k] = time.perf_counter_ns() - t0
    return float(np.median(times)) * 1e-3


def main() -> None:
    args = _contacts()
    out = np.zeros((8, N_OUT))
    print(f"machine: {_cpu_model()}, 1 core (single-threaded kernel); numba, numpy {np.__version__}")
    print("FASTSIM, 8 contacts, 'weighted' flexibility, parabolic bound; median per evaluation of all 8:")
    for nx, ny, target in ((10, 10, 10.0), (20, 20, 30.0)):
        t_py = _median_python_call(args, nx, ny, out)
        t_jit = _median_in_compiled(args, nx, ny, out)
        t_wrap = _median_wrapper(args, nx, ny)
        print(f"  {nx}x{ny}: kernel called from Python {t_py:7.2f} us | kernel inside compiled loop "
              f"{t_jit:7.2f} us | creep_forces() wrapper {t_wrap:8.1f} us | target {target:.0f} us")


if __name__ == "__main__":
    main()
