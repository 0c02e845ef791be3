"""The time loop of a run: ``integrate`` steps an assembled ``cosim.assembly.Simulation`` with Exudyn's
implicit solver, and its pre/post-step functions (``_Loop``) do the per-step work around each step.

Per step: before it, the contact model opens the step and the speed controller sets the traction
force from the car body's speed; inside it, the contact is evaluated before every residual by the
adapter's pre-Newton function (``vehicle_models.contact_adapter``); after the converged step, the
flexible rails (if any) advance with the converged contact forces, and one compiled call
(``_post_kernel``) runs the safety checks (``cosim.safety.monitor``), the car body's motion and the
copy of a logged step into the block buffers (``cosim.recording.record_row``); full blocks go to the
writer (``cosim.recording.log_block`` -> ``cosim.log.RunLogWriter.extend``).  Nothing is allocated per
step.  An error in a step function stops the solver and is re-raised after it returns.  The unlogged
settling run of start = "steady" precedes the logged run; logged time starts at 0 with it.

Cost (measured 2026-12-17 on the shared 2-core AMD EPYC, rigid track, R = 300 m, per-step creep, CPU
time per step, 2.2 residuals a step): the Python side of a step (9 load functions per residual, the
pre/post-step work and the contact kernels) went from ~95 us to ~35 us, of which ~19 us are the compiled
contact kernels themselves; Exudyn's car takes ~50 us.  ``bench/vehicle.py``: 0.71-0.74x the CPU time
per simulated second of the old step.
"""
from __future__ import annotations

import math
import time as _time

import numpy as np
from numba import njit

import quantities
from contact.kernels import C_N, N_CONTACT_FIELDS, N_WHEELSET_FIELDS, W_S, track_point
from cosim.assembly import Simulation, simulation_settings
from cosim.errors import CosimError
from cosim.recording import log_block, record_row
from cosim.safety import monitor, monitor_state, raise_failure
from track_models.flexible_rail import FlexibleRailError

__all__ = ["integrate"]

_LOG_BLOCK = 1000  # logged steps buffered before one RunLogWriter.extend call


@njit(cache=True)
def _body_motion(qd, body_index, wheelsets, track, track_s0, track_ds, frame):
    """(arc length [m], forward speed [m/s]) of the car body: s = mean of the wheelsets' s (the body
    centre lies midway between the bogies), speed along the track tangent there."""
    n = wheelsets.shape[0]
    s = 0.0
    for i in range(n):
        s += wheelsets[i, 0]
    s /= n
    track_point(track, track_s0, track_ds, s, frame)
    speed = qd[body_index[0]] * math.cos(frame[2]) + qd[body_index[1]] * math.sin(frame[2])
    return s, speed


@njit(cache=True)
def _post_kernel(q, qd, contacts, generalized, wheelsets, rail_motion, body_index, track, track_s0, track_ds,
                 frame, nadal, climb_offset, window, ring, ring_sum, ring_index, out, allow_contact_loss,
                 airborne, airborne_steps, max_lift, unloaded, row, time, traction, block_scalars,
                 block_wheelsets, block_contacts, block_rail, motion):
    """The compiled part of the post-step function: safety checks (``cosim.safety.monitor``), the car
    body's motion (``_body_motion`` -> motion = (s [m], speed [m/s])) and, if ``row`` >= 0 and the
    checks passed with the car moving forward, the step's log row: block_scalars[row] = (time [s],
    speed [m/s], s [m], traction [N]) and ``cosim.recording.record_row``.  Returns the monitor's code."""
    code = monitor(q, qd, contacts, generalized, nadal, climb_offset, window, ring, ring_sum, ring_index, out,
                   allow_contact_loss, airborne, airborne_steps, max_lift, unloaded)
    s, speed = _body_motion(qd, body_index, wheelsets, track, track_s0, track_ds, frame)
    motion[0] = s
    motion[1] = speed
    if code == 0 and row >= 0 and speed > 0.0:
        block_scalars[row, 0] = time
        block_scalars[row, 1] = speed
        block_scalars[row, 2] = s
        block_scalars[row, 3] = traction
        record_row(row, wheelsets, contacts, rail_motion, block_wheelsets, block_contacts, block_rail)
    return code


class _Loop:
    """Pre/post-step functions of one integration: coupling bookkeeping, control, checks, logging.

    Per step the Python work is a few attribute updates and two compiled calls (the contact model's
    state check and ``_post_kernel``); nothing is allocated per step.  The numpy views of Exudyn's state
    are taken at the first step and checked every ``_LOG_BLOCK`` steps (``_check_views``).
    """

    def __init__(self, sim: Simulation, t_log_start: float, log_every: int, writer, progress_bar, n_log: int):
        self.n_log = int(n_log)
        self.armed = sim.start == "steady"
        self.sim = sim
        self.model = sim.model
        self.adapter = sim.adapter
        self.t_log_start = t_log_start
        self.log_every = int(log_every)
        self.writer = writer
        self.bar = progress_bar
        self.error: BaseException | None = None
        self.steps = 0
        self.pre_steps = 0
        self.logged = 0
        self.check_state = None
        self.frame = np.empty(5)
        self.motion = np.zeros(2)
        self.dt = sim.options.time_step
        self.s_body = 0.0
        self.speed: float | None = None
        self._view_address = (0, 0)
        limits = sim.limits
        self._limits = (float(limits.nadal), float(limits.flange_climb_offset), int(limits.window_steps),
                        int(limits.airborne_steps), float(limits.max_lift))
        # log block buffers
        n_ws = self.model.layout.n_wheelsets
        self.block_scalars = np.empty((_LOG_BLOCK, 4))  # time, speed, s, traction
        self.block_ws = np.empty((_LOG_BLOCK, n_ws, N_WHEELSET_FIELDS))
        self.block_contacts = np.empty((_LOG_BLOCK, n_ws, 2, 2, N_CONTACT_FIELDS))
        self.block_rail = np.empty((_LOG_BLOCK if self.model.compliant else 0, n_ws, 2, 4))
        self.rows = 0

    def body_motion(self) -> tuple[float, float]:
        """(s of the car body [m], forward speed of the car body [m/s]) at the current state."""
        track = self.model.track
        return _body_motion(self.adapter.views.qd, self.sim.body_index, self.model.wheelsets, track.data,
                            track.s0, track.ds, self.frame)

    def _check_views(self) -> None:
        """Take the state views at the first step; later, check that Exudyn has not moved its state
        vectors (it does not during a solve, so the views stay valid between the checks)."""
        self.adapter.refresh_views()
        views = self.adapter.views
        address = (views.q.__array_interface__["data"][0], views.qd.__array_interface__["data"][0])
        if self.pre_steps == 0:
            self._view_address = address
        elif address != self._view_address:
            raise CosimError("Exudyn moved its state vectors during the solve: the contact read stale "
                             "coordinates (cosim.timeloop._Loop._check_views)")

    def pre_step(self, mbs, t):
        try:
            if self.pre_steps % _LOG_BLOCK == 0:
                self._check_views()
            self.pre_steps += 1
            self.model.new_step()
            if self.speed is None:
                self.s_body, self.speed = self.body_motion()
            force = self.sim.controller.update(self.speed, self.dt)
            heading = self.frame[2]
            traction = self.sim.traction
            traction[0] = force * math.cos(heading)
            traction[1] = force * math.sin(heading)
            return True
        except BaseException as error:  # noqa: BLE001 - re-raised after the solver returns
            self.error = error
            return False

    def _log_row(self, t: float) -> int:
        """Block row of the step ending at t if it is one of the logged steps k = 0, L, 2L, ... < n_log,
        else -1."""
        if t < self.t_log_start - 0.5 * self.dt:
            return -1
        k = int(round((t - self.t_log_start) / self.dt))
        if k % self.log_every or k >= self.n_log:
            return -1
        return self.rows

    def post_step(self, mbs, t):
        try:
            self.adapter.evaluate_current()
            self.steps += 1
            model = self.model
            if model.compliant:
                if not model.rail_solve_converged:
                    s = float(np.mean(model.wheelsets[:, W_S]))
                    raise CosimError(f"flexible-rail contact solve did not converge at "
                                     f"t={t - self.t_log_start:.3f} s (s={s:.1f} m): force imbalance "
                                     f"{model.rail_solve_residual:.3g} N after "
                                     f"{model.options.rail_max_iterations} iterations")
                # the rail advances with the converged forces.  Exudyn 1.13.6 (measured) calls the
                # post-step function once at t = 0 before the first step, after the initial residual,
                # and the pre-step function with the step's END time, the state still at its start:
                # commit_step only commits a step opened by new_step() in pre_step (no-op at t = 0)
                model.commit_step()
            if not self.armed and np.all(model.contacts[..., C_N].sum(axis=2) > 0.0):
                self.armed = True  # a car dropped onto the rails ("rest") is checked once it has landed
            self.after_step(t)
            if self.bar is not None and self.steps % 500 == 0:
                self.bar.update(500)
            return True
        except BaseException as error:  # noqa: BLE001
            self.error = error
            return False

    def after_step(self, t: float) -> None:
        """Checks, body motion and the log row of the converged state at t (one compiled call)."""
        row = self._log_row(t)
        model = self.model
        views = self.adapter.views
        track = model.track
        state = self.check_state
        nadal, climb, window, airborne_steps, max_lift = self._limits
        code = _post_kernel(views.q, views.qd, model.contacts, model.generalized, model.wheelsets,
                            model.rail_motion, self.sim.body_index, track.data, track.s0, track.ds,
                            self.frame, nadal, climb, window, state["ring"], state["sum"], state["index"],
                            state["out"], not self.armed, state["airborne"], airborne_steps, max_lift,
                            state["unloaded"], row, t - self.t_log_start, self.sim.controller.force,
                            self.block_scalars, self.block_ws, self.block_contacts, self.block_rail,
                            self.motion)
        if code:
            raise_failure(code, model, self.sim.limits, t - self.t_log_start, state)
        self.s_body = float(self.motion[0])
        self.speed = float(self.motion[1])
        if t >= self.t_log_start - 0.5 * self.dt and not self.speed > 0.0:
            raise CosimError(f"car stopped or reversed at t={t - self.t_log_start:.3f} s "
                             f"(s={self.s_body:.1f} m): speed {self.speed:.3f} m/s")
        if row >= 0:
            self.rows += 1
            if self.rows == _LOG_BLOCK:
                self.flush()

    def flush(self) -> None:
        n = self.rows
        if n == 0 or self.writer is None:
            self.rows = 0
            return
        rail = self.block_rail[:n] if self.model.compliant else None
        time, speed, s, traction = (self.block_scalars[:n, j] for j in range(4))
        self.writer.extend(log_block(time, s, speed, traction, self.block_ws[:n], self.block_contacts[:n],
                                     rail))
        if hasattr(self.writer, "extend_raw"):
            self.writer.extend_raw(time, s, speed, self.block_ws[:n], self.block_contacts[:n], rail=rail)
        self.logged += n
        self.rows = 0


def _user_facing(error: BaseException) -> BaseException:
    """The track floor's own error (a wheel off the flexible rails, a non-finite rail force) as the
    CosimError the command line reports in one line; every other error unchanged."""
    if isinstance(error, FlexibleRailError):
        return CosimError(f"flexible rail: {error}")
    return error


def integrate(sim: Simulation, duration: float, writer=None, log_every: int = 1, progress: bool = False,
              stats: dict | None = None) -> dict:
    """Integrate ``sim`` over its settling time plus ``duration`` [s], logging to ``writer`` (optional).

    writer : cosim.log.RunLogWriter, cosim.recording.ContactRecorder or None  Receives the logged steps.
    log_every : int  Log every L-th step [-]. progress : bool  Show a tqdm progress bar.
    stats : dict or None  Updated with the statistics as well.
    Returns statistics: steps, wall time [s], Newton iterations and Jacobians, contact evaluations.
    Raises the run's error (``cosim.errors``) if a check fails or the solver stops.
    """
    import exudyn as exu

    quantities.positive("duration", duration, "s")
    dt = sim.options.time_step
    n_log = int(math.ceil(duration / dt - 1e-9))
    n_settle = int(round(sim.settle_time / dt))
    n_steps = n_settle + n_log
    end_time = n_steps * dt
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=n_steps, unit="step", desc="cosim run", leave=False)
    loop = _Loop(sim, n_settle * dt, log_every, writer, bar, n_log)
    sim.mbs.SetPreStepUserFunction(loop.pre_step)
    sim.mbs.SetPostStepUserFunction(loop.post_step)
    settings = simulation_settings(sim.options, end_time, n_steps)
    solver = exu.MainSolverImplicitSecondOrder()
    sim.adapter.refresh_views()
    sim.adapter.evaluate_current(force=True)  # compiles/loads the kernels before the clock starts
    loop.check_state = monitor_state(sim.model.layout.n_wheelsets, sim.limits)
    # the initial state: checked, and logged as step k = 0 if no settling run precedes the logged run
    # (no step ends there); this also loads the compiled post-step kernel before the clock starts
    loop.after_step(0.0)
    wall = _time.perf_counter()
    try:
        ok = solver.SolveSystem(sim.mbs, settings)
    except Exception as error:  # Exudyn wraps failures of the solver and of user functions
        if loop.error is not None:
            raise _user_facing(loop.error) from None
        if sim.adapter.error is not None:  # raised while evaluating the contact in a residual
            raise _user_facing(sim.adapter.error) from None
        s = float(np.mean(sim.model.wheelsets[:, W_S]))
        t = sim.mbs.systemData.GetTime() - n_settle * dt
        raise CosimError(f"time integration failed at t={t:.3f} s (s={s:.1f} m): {error}") from error
    finally:
        if bar is not None:
            bar.close()
    wall = _time.perf_counter() - wall
    if loop.error is not None:
        raise _user_facing(loop.error)
    if not ok or loop.steps < n_steps:
        s = float(np.mean(sim.model.wheelsets[:, W_S]))
        t = sim.mbs.systemData.GetTime() - n_settle * dt
        raise CosimError(f"time integration stopped at t={t:.3f} s (s={s:.1f} m) after {loop.steps} of "
                         f"{n_steps} steps: {solver.GetErrorString()}")
    loop.flush()
    result = {"steps": loop.steps, "logged_steps": loop.logged, "wall_time": wall,
              "newton_iterations": int(solver.it.newtonStepsCount),
              "jacobians": int(solver.it.newtonJacobiCount),
              "contact_evaluations": sim.model.evaluations,
              "unloaded_steps": loop.check_state["unloaded"][:, :, 0].reshape(-1).copy(),
              "longest_unloaded_time": loop.check_state["unloaded"][:, :, 1].reshape(-1) * dt}
    if sim.model.compliant:
        result["rail"] = dict(sim.model.rail_statistics)
    if stats is not None:
        stats.update(result)
    return result
