"""Exception types of the co-simulation: bad scenarios, bad run logs and result files, failures of a run.

Every cosim error derives from `CosimError` so a caller (the command line) can catch them all and print
one line instead of a traceback. The input errors are also `ValueError`s, as the code standards ask for
bad input:

    CosimError (RuntimeError)
    +-- ScenarioError (also ValueError)   bad scenario / sweep file, key or value
    +-- RunLogError (also ValueError)     missing, corrupt, incomplete or wrong-version run log
    +-- ResultsError (also ValueError)    corrupt or incomplete result file (summary.json, multipass.h5,
                                          sweep.json), or one for another case than expected
    +-- ContactLossError                  a wheel left the rail during a run
    +-- DerailmentError                   a derailment criterion was exceeded during a run
    +-- MultipassStopped                  a multi-pass run stopped early (its done part is kept)
"""
from __future__ import annotations

import math


class CosimError(RuntimeError):
    """Base class of every error raised by `cosim`."""


class ScenarioError(CosimError, ValueError):
    """A scenario or sweep file (or dict) is malformed: unknown key, wrong type, value out of range."""


class RunLogError(CosimError, ValueError):
    """A run log (HDF5) is missing, unreadable, incomplete, of another schema version or lacks a dataset."""


class ResultsError(CosimError, ValueError):
    """A results file (summary.json, multipass.h5, sweep.json) is corrupt, incomplete or for another case."""


class _WheelEvent(CosimError):
    """An event at one wheel during a run: where and when it happened and the value that triggered it.

    Fields (the first constructor arguments of every subclass)
    ------
    time : float  Simulation time of the event [s].
    s : float  Arc length of the wheelset along the track [m].
    wheelset : int  Wheelset number, 1..4 from the front.
    side : str  "left" or "right".
    value : float  The value that triggered the event (unit: see the subclass).
    """

    def _locate(self, time: float, s: float, wheelset: int, side: str, value: float) -> tuple[str, str]:
        """Store the event's fields; return ("wheelset 2 left", "at t=1.832 s (s=25.4 m)")."""
        self.time = float(time)
        self.s = float(s)
        self.wheelset = int(wheelset)
        self.side = str(side)
        self.value = float(value)
        return f"wheelset {self.wheelset} {self.side}", f"at t={self.time:.3f} s (s={self.s:.1f} m)"


class ContactLossError(_WheelEvent):
    """A wheel lost contact with its rail during a run.

    Parameters
    ----------
    time, s, wheelset, side : when and where (`_WheelEvent`).
    value : float  Normal penetration at the event [m] (negative = gap).
    detail : str  Why the loss counts (e.g. how long the wheel was unloaded), appended after "; ".

    The message reads e.g. ``wheelset 2 left lost contact at t=1.832 s (s=25.4 m): penetration -0.31 mm``.
    """

    def __init__(self, time: float, s: float, wheelset: int, side: str, value: float, detail: str = ""):
        who, when = self._locate(time, s, wheelset, side, value)
        self.detail = str(detail)
        extra = f"; {self.detail}" if self.detail else ""
        super().__init__(f"{who} lost contact {when}: penetration {self.value * 1e3:.2f} mm{extra}")

    def __reduce__(self):
        # Exceptions pickle through their args; keep the fields so a sweep worker can send this back.
        return (type(self), (self.time, self.s, self.wheelset, self.side, self.value, self.detail))


class DerailmentError(_WheelEvent):
    """A derailment criterion was exceeded during a run.

    Parameters
    ----------
    time, s, wheelset, side : when and where (`_WheelEvent`).
    value : float  Value of the criterion at the event, in `unit`.
    quantity : str  Name of the criterion, default the Nadal derailment quotient "Y/Q".
    limit : float  The limit that was exceeded (NaN if not given), in `unit`.
    unit : str  Unit of `value` and `limit` ("" for a ratio; "mm" for a lateral flange climb).

    The message reads e.g. ``wheelset 1 right exceeded the derailment limit at t=2.100 s (s=29.2 m):
    Y/Q 1.34 > 1.2``.
    """

    def __init__(self, time: float, s: float, wheelset: int, side: str, value: float,
                 quantity: str = "Y/Q", limit: float = math.nan, unit: str = ""):
        who, when = self._locate(time, s, wheelset, side, value)
        self.quantity = str(quantity)
        self.limit = float(limit)
        self.unit = str(unit)
        unit_text = f" {self.unit}" if self.unit else ""
        limit_text = "" if math.isnan(self.limit) else f" > {self.limit:.4g}{unit_text}"
        super().__init__(f"{who} exceeded the derailment limit {when}: "
                         f"{self.quantity} {self.value:.4g}{unit_text}{limit_text}")

    def __reduce__(self):
        return (type(self), (self.time, self.s, self.wheelset, self.side, self.value,
                             self.quantity, self.limit, self.unit))


class MultipassStopped(CosimError):
    """A multi-pass corrugation run stopped before its last vehicle because a simulation failed.

    Parameters
    ----------
    vehicles : int  Cumulative vehicles applied before the failure [-].
    target : int  Vehicles the run was asked for [-].
    path : str  File holding the updates done so far (``multipass.incomplete.h5``), or "" if none.
    cause : str  The failing simulation's error message.
    """

    def __init__(self, vehicles: int, target: int, path: str, cause: str):
        self.vehicles = int(vehicles)
        self.target = int(target)
        self.path = str(path)
        self.cause = str(cause)
        kept = f"; the {self.vehicles} vehicles done are in {self.path}" if self.path else ""
        head = f"multi-pass stopped at {self.vehicles} of {self.target} vehicles"
        super().__init__(f"{head}: {self.cause}{kept}")

    def __reduce__(self):
        return (type(self), (self.vehicles, self.target, self.path, self.cause))
