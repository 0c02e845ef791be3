"""Run-time safety checks of a run: derailment (flange climb, Nadal's Y/Q), contact loss, non-finite states.

Checked every converged step by the compiled ``monitor`` (inside the time loop's post-step kernel; the
errors are raised by ``raise_failure``; ``check_contacts`` wraps both for single calls), errors from
``cosim.errors``:

* non-finite state or force -> ``CosimError`` naming time and position;
* a wheel without any contact force for longer than ``solver.max_airborne_time`` (default 10 ms),
  or lifted more than ``solver.max_wheel_lift`` (default 5 mm, the wheel-lift limit of EN 14363's
  twist test) -> ``ContactLossError`` (time, s, wheel, penetration, how long unloaded).  Shorter
  unloading is physical (a wheel hopping over a kink or a deep corrugation) and is counted: the run
  log's ``params/unloaded_steps`` and ``params/longest_unloaded_time`` say how often and how long;
* flange climb: a wheel run up its flange past the steepest part, to where the flange contact angle
  has dropped 10 deg below its maximum (``SafetyLimits.from_tables``; past the steep part the flange
  tip rides up, Nadal 1908) -> ``DerailmentError`` ("flange climb", mm beyond that offset);
* Nadal: the flanging wheel's Y/Q averaged over 2 m of running (EN 14363:2016, Sec. 7.6.3.2: sliding
  2 m mean) above Nadal's limit (tan g - mu)/(1 + mu tan g) at the profile's maximum flange angle g
  -> ``DerailmentError`` ("Y/Q").

The start-up checks of a scenario (radius, speed) are ``cosim.assembly``'s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

import quantities
from contact.kernels import C_DELTA_V, C_DY, C_N, C_TY, C_TZ, W_S
from contact.model import ContactModel
from contact.tables import ContactTables
from cosim.errors import ContactLossError, CosimError, DerailmentError
from cosim.schema import SIDES

__all__ = [
    "SafetyLimits",
    "check_contacts",
    "monitor",
    "monitor_state",
    "raise_failure",
    "nadal_limit",
    "airborne_steps",
    "FLANGE_CLIMB_ANGLE_DROP",
    "NADAL_WINDOW_DISTANCE",
    "MAX_AIRBORNE_TIME",
    "MAX_WHEEL_LIFT",
]

#: Drop of the flange contact angle below its maximum that marks a wheel climbing the flange [rad].
FLANGE_CLIMB_ANGLE_DROP = math.radians(10.0)
#: Running distance of the sliding Y/Q mean [m] (EN 14363:2016, Sec. 7.6.3.2).
NADAL_WINDOW_DISTANCE = 2.0
#: Default longest time a wheel may run unloaded before ContactLossError [s] (solver.max_airborne_time).
MAX_AIRBORNE_TIME = 0.01
#: Default largest wheel lift (gap at the contact) before ContactLossError [m]: the 5 mm wheel-lift limit
#: of the twist test (EN 14363:2016, Sec. 6.1), used here as the line between a hop and a wheel leaving.
MAX_WHEEL_LIFT = 5e-3


def nadal_limit(flange_angle: float, friction: float) -> float:
    """Nadal's wheel-climb limit Y/Q = (tan g - mu) / (1 + mu tan g) (Nadal 1908) [-].

    flange_angle : float  Maximum flange contact angle g [rad], 0 < g < pi/2.
    friction : float  Flange friction coefficient mu [-], >= 0.
    """
    quantities.number("flange_angle", flange_angle, "rad", minimum=0.0, maximum=0.5 * math.pi,
                      strict_minimum=True, strict_maximum=True)
    quantities.nonnegative("friction", friction)
    t = math.tan(flange_angle)
    return (t - friction) / (1.0 + friction * t)


@dataclass(frozen=True)
class SafetyLimits:
    """Derailment and contact limits used by ``check_contacts``.

    nadal : float  Y/Q limit of the sliding mean [-] (``nadal_limit``).
    flange_climb_offset : float  Lookup offset dy [m] (side-local) beyond which a wheel is climbing
        its flange (``from_tables``).
    window_steps : int  Steps of the sliding Y/Q mean (2 m of running) [-].
    airborne_steps : int  Longest run of consecutive unloaded steps a wheel may have [-], >= 0
        (0: the first unloaded step is a ContactLossError).
    max_lift : float  Largest gap at an unloaded wheel's contact [m], > 0.
    time_step : float  Integration time step [s] (to report unloaded durations).
    """

    nadal: float
    flange_climb_offset: float
    window_steps: int
    airborne_steps: int = 0
    max_lift: float = MAX_WHEEL_LIFT
    time_step: float = 7e-5

    def __post_init__(self) -> None:
        quantities.positive("nadal", self.nadal)
        quantities.finite("flange_climb_offset", self.flange_climb_offset, "m")
        quantities.integer("window_steps", self.window_steps, minimum=1)
        quantities.integer("airborne_steps", self.airborne_steps, minimum=0)
        quantities.positive("max_lift", self.max_lift, "m")
        quantities.positive("time_step", self.time_step, "s")

    @classmethod
    def from_tables(cls, tables: ContactTables, friction: float, distance_per_step: float,
                    window_distance: float = NADAL_WINDOW_DISTANCE,
                    climb_angle_drop: float = FLANGE_CLIMB_ANGLE_DROP, time_step: float = 7e-5,
                    airborne_time: float = MAX_AIRBORNE_TIME,
                    max_lift: float = MAX_WHEEL_LIFT) -> SafetyLimits:
        """Limits from the contact tables (left wheel's flange point).

        Nadal's limit uses the steepest flange angle; the flange-climb offset is where the wheel has run
        up the flange past its steepest part until the flange contact angle has dropped by
        ``climb_angle_drop`` [rad] below that maximum (for S1002 on CHN60 1:40: 70 deg at 7-8 mm from
        the centred position, 60 deg at ~10.5 mm, the wheel then raised by ~10 mm): a wheel there rides
        on the flange tip's flank and climbs on (Nadal 1908: below the steep part Y/Q needed falls).
        """
        dy = tables.dy_grid
        angle = tables.flange_angle_grid()
        towards_flange = dy > tables.dy_centred
        j = int(np.argmax(np.where(towards_flange, angle, -np.inf)))
        beyond = np.flatnonzero((dy > dy[j]) & (angle < angle[j] - climb_angle_drop))
        climb = float(dy[beyond[0]]) if beyond.size else float(dy[-1])
        steps = max(1, int(round(window_distance / max(distance_per_step, 1e-9))))
        return cls(nadal=nadal_limit(float(angle[j]), friction), flange_climb_offset=climb,
                   window_steps=steps, airborne_steps=airborne_steps(airborne_time, time_step),
                   max_lift=max_lift, time_step=time_step)


def airborne_steps(airborne_time: float, time_step: float) -> int:
    """Whole time steps [-] within ``airborne_time`` [s] (>= 0) at ``time_step`` [s] (> 0)."""
    quantities.nonnegative("airborne_time", airborne_time, "s")
    quantities.positive("time_step", time_step, "s")
    return int(math.floor(airborne_time / time_step + 1e-9))


@njit(cache=True)
def monitor(q, qd, contacts, generalized, nadal, climb_offset, window, ring, ring_sum, ring_index, out,
             allow_contact_loss, airborne, airborne_steps, max_lift, unloaded):
    """Per-step checks; returns an error code and fills out[0:3] = (wheelset, side, value).

    Codes: 0 fine, 1 non-finite state or force, 2 contact loss, 3 flange climb, 4 Nadal Y/Q.
    ring (n_ws, 2, window), ring_sum (n_ws, 2), ring_index (1,) : sliding Y/Q sums.
    airborne (n_ws, 2) : current run of consecutive unloaded steps per wheel; contact loss is reported
    once it exceeds airborne_steps or the gap exceeds max_lift [m].
    unloaded (n_ws, 2, 2) : per wheel, total unloaded steps and the longest run (statistics).
    """
    for j in range(q.shape[0]):
        if not (math.isfinite(q[j]) and math.isfinite(qd[j])):
            out[0] = -1
            out[1] = 0
            out[2] = q[j] if not math.isfinite(q[j]) else qd[j]
            return 1
    n_ws = contacts.shape[0]
    for i in range(n_ws):
        for j in range(6):
            if not math.isfinite(generalized[i, j]):
                out[0] = i
                out[1] = 0
                out[2] = generalized[i, j]
                return 1
    slot = ring_index[0] % window
    full = ring_index[0] >= window
    code = 0
    for i in range(n_ws):
        for side in range(2):
            total = contacts[i, side, 0, C_N] + contacts[i, side, 1, C_N]
            if total > 0.0:
                airborne[i, side] = 0
            elif not allow_contact_loss:
                airborne[i, side] += 1
                unloaded[i, side, 0] += 1
                if airborne[i, side] > unloaded[i, side, 1]:
                    unloaded[i, side, 1] = airborne[i, side]
                gap = max(contacts[i, side, 0, C_DELTA_V], contacts[i, side, 1, C_DELTA_V])
                if airborne[i, side] > airborne_steps or -gap > max_lift:
                    out[0] = i
                    out[1] = side
                    out[2] = gap
                    return 2
            dy = contacts[i, side, 0, C_DY]
            if dy > climb_offset:
                out[0] = i
                out[1] = side
                out[2] = dy - climb_offset
                return 3
            sigma = 1.0 if side == 0 else -1.0
            # Y: lateral force of the wheel on the rail towards the field side; Q: normal to the track
            y_force = -sigma * (contacts[i, side, 0, C_TY] + contacts[i, side, 1, C_TY])
            q_force = contacts[i, side, 0, C_TZ] + contacts[i, side, 1, C_TZ]
            ratio = y_force / q_force if q_force > 0.0 else 0.0
            ring_sum[i, side] += ratio - ring[i, side, slot]
            ring[i, side, slot] = ratio
            if full and code == 0 and ring_sum[i, side] / window > nadal:
                out[0] = i
                out[1] = side
                out[2] = ring_sum[i, side] / window
                code = 4
    ring_index[0] += 1
    return code


def monitor_state(n_wheelsets: int, limits: SafetyLimits) -> dict:
    """Fresh state of ``monitor`` / ``check_contacts`` for ``n_wheelsets`` wheelsets: the sliding Y/Q
    ring, its sums and index, the error output, the airborne counters and the unloaded statistics."""
    n_ws = int(n_wheelsets)
    return {"ring": np.zeros((n_ws, 2, limits.window_steps)), "sum": np.zeros((n_ws, 2)),
            "index": np.zeros(1, dtype=np.int64), "out": np.zeros(3),
            "airborne": np.zeros((n_ws, 2), dtype=np.int64),
            "unloaded": np.zeros((n_ws, 2, 2), dtype=np.int64)}


def raise_failure(code: int, model: ContactModel, limits: SafetyLimits, time: float, state: dict) -> None:
    """Raise the ``cosim.errors`` exception of a non-zero ``monitor`` code (state["out"] says where)."""
    if not code:
        return
    i, side, value = int(state["out"][0]), SIDES[int(state["out"][1])], float(state["out"][2])
    s = float(np.mean(model.wheelsets[:, W_S]) if i < 0 else model.wheelsets[i, W_S])
    if code == 1:
        where = "the state" if i < 0 else f"the contact force on wheelset {i + 1}"
        raise CosimError(f"non-finite value in {where} at t={time:.3f} s (s={s:.1f} m): {value}")
    if code == 2:
        steps = int(state["airborne"][i, SIDES.index(side)])
        if -value > limits.max_lift:
            detail = f"wheel lift {-value * 1e3:.2f} mm > {limits.max_lift * 1e3:g} mm"
        else:
            detail = (f"unloaded for {steps * limits.time_step * 1e3:.2f} ms > "
                      f"{limits.airborne_steps * limits.time_step * 1e3:.3g} ms")
        raise ContactLossError(time, s, i + 1, side, value, detail)
    if code == 3:
        raise DerailmentError(time, s, i + 1, side, value * 1e3, quantity="flange climb", limit=0.0,
                              unit="mm")
    raise DerailmentError(time, s, i + 1, side, value, quantity="Y/Q (2 m mean)", limit=limits.nadal)


def check_contacts(model: ContactModel, limits: SafetyLimits, time: float, state: dict | None = None,
                   q: np.ndarray | None = None, qd: np.ndarray | None = None,
                   allow_contact_loss: bool = False) -> dict:
    """Raise the matching ``cosim.errors`` exception if the latest evaluation of ``model`` fails a check.

    model : ContactModel  Evaluated at the step's converged state.
    limits : SafetyLimits  Nadal limit, flange-climb offset, window length.
    time : float  Simulation time [s] (for the message).
    state : dict or None  Sliding-mean state returned by the previous call (None: start afresh).
    q, qd : ndarray or None  ODE2 coordinates and velocities to check for NaN/inf (None: not checked).
    allow_contact_loss : bool  Do not report unloaded wheels (a car dropped onto the rails, start "rest").
    Returns the state for the next call.  (The time loop runs the same ``monitor`` inside its compiled
    post-step kernel, ``cosim.timeloop``.)
    """
    if state is None:
        state = monitor_state(model.layout.n_wheelsets, limits)
    if q is None:
        q = qd = np.zeros(1)
    code = monitor(q, qd, model.contacts, model.generalized, limits.nadal, limits.flange_climb_offset,
                   limits.window_steps, state["ring"], state["sum"], state["index"], state["out"],
                   allow_contact_loss, state["airborne"], limits.airborne_steps, limits.max_lift,
                   state["unloaded"])
    raise_failure(code, model, limits, time, state)
    return state
