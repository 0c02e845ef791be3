"""Rail modes are reproducible: the same track gives bit-identical modes in every process.

Before the fixed ARPACK start vector (track_models/rail_modes.py), two runs of the same flexible
scenario differed by up to 2e-9 Hz in the rail frequencies and ~1e-13 m in the logged rail motion
(ARPACK starts from a random vector), so run logs could not be compared bit for bit
(docs/status.md, "Structure"). Two fresh processes are compared, because the random start differs
between processes.
"""

import os
import subprocess
import sys

_PROBE = """
import hashlib, numpy as np
from track_models import DiscreteTrack
modes = DiscreteTrack(n_bays=40, radius=300.0).modes(2500.0)
h = hashlib.sha256(np.ascontiguousarray(modes.frequencies).tobytes())
h.update(np.ascontiguousarray(modes.shapes).tobytes())
print(len(modes.frequencies), h.hexdigest())
"""


def _modes_digest() -> str:
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    out = subprocess.run([sys.executable, "-c", _PROBE], capture_output=True, text=True, env=env,
                         check=True, timeout=300)
    return out.stdout.strip()


def test_rail_modes_are_bit_identical_in_two_processes():
    first, second = _modes_digest(), _modes_digest()
    assert int(first.split()[0]) > 100  # enough modes that the shift-invert Lanczos path is used
    assert first == second
