"""Vehicle models: the B-type metro car in Exudyn. The only package that builds Exudyn items.

Importing the package selects Exudyn's compiled module once per process, before anything imports
``exudyn``: ``exudynCPPfast`` (no range checks, AVX2), unless the environment sets
``COSIM_EXUDYN_CHECKED=1`` or exudyn was already imported (then the module already loaded stays).
Measured 2026-12-17 on the 2-core AMD EPYC (rigid track, R = 300 m, back to back, median of 3): the car
alone 55 -> 48 us a step, a whole step 115 -> 105 us; results agree with the range-checked module to
rounding (wheel loads within 2e-6 N over 0.35 s).  Exudyn's import notice is kept off stdout.
"""
import contextlib as _contextlib
import io as _io
import os as _os
import sys as _sys

if "exudyn" not in _sys.modules and _os.environ.get("COSIM_EXUDYN_CHECKED", "") != "1":
    _sys.exudynFast = True
    try:
        with _contextlib.redirect_stdout(_io.StringIO()):
            import exudyn as _exudyn  # noqa: F401
    except ImportError:  # no Exudyn here: the modules that build models say so when they import it
        pass
