"""Co-simulation: scenarios, the vehicle-track-contact coupling loop, the HDF5 contact log and the
post-processing into corrugation growth, wear, spectra and the superharmonic analysis.

Public face (DESIGN Sec. 5): ``cosim.Scenario`` and ``cosim.run(scenario, out)``; the run itself lives
in ``cosim.simulation`` (imported only when a run starts, so ``import cosim`` stays light).
"""

import os as _os

from cosim.version import __version__ as __version__  # (re-export; declared in cosim.version)

# One BLAS thread unless the user chose otherwise: on 2-core machines multi-threaded OpenBLAS made the
# rail mode extraction ~10x slower (42 s vs 3 s, measured). Takes effect only if numpy is not yet loaded.
_os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
_os.environ.setdefault("OMP_NUM_THREADS", "1")

from cosim.scenario import Scenario as Scenario  # noqa: E402  (re-export)


def run(scenario, out, **kw):
    """Run one scenario and write its log; returns the path of ``run.h5`` (``cosim.simulation.run``)."""
    from cosim.simulation import run as _run

    return _run(scenario, out, **kw)
