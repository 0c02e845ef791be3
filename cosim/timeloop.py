"""The time loop of a run: ``integrate`` steps an assembled ``cosim.assembly.Simulation`` with Exudyn's
implicit solver, and its pre/post-step functions (``_Loop``) do the per-step work around each step.

Per step: before it, the contact model opens the step and the speed controller sets the traction
force from the car body's speed; after the converged step, the flexible rails (if any) advance with
the converged contact forces, the safety checks run (``cosim.safety.check_contacts``) and the logged
steps are buffered and written in blocks (``cosim.recording.log_block`` -> the writer).  An error in
a step function stops the solver and is re-raised after it returns.  The unlogged settling run of
start = "steady" precedes the logged run; logged time starts at 0 with it.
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
from cosim.recording import log_block
from cosim.safety import check_contacts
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


class _Loop:
    """Pre/post-step functions of one integration: coupling bookkeeping, control, checks, logging."""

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
        self.logged = 0
        self.check_state = None
        self.frame = np.empty(5)
        self.dt = sim.options.time_step
        self.s_body = 0.0
        self.speed: float | None = None
        # log block buffers
        n_ws = self.model.layout.n_wheelsets
        self.block_time = np.empty(_LOG_BLOCK)
        self.block_speed = np.empty(_LOG_BLOCK)
        self.block_s = np.empty(_LOG_BLOCK)
        self.block_ws = np.empty((_LOG_BLOCK, n_ws, N_WHEELSET_FIELDS))
        self.block_contacts = np.empty((_LOG_BLOCK, n_ws, 2, 2, N_CONTACT_FIELDS))
        self.block_traction = np.empty(_LOG_BLOCK)
        self.block_rail = np.empty((_LOG_BLOCK, n_ws, 2, 4)) if self.model.compliant else None
        self.rows = 0

    def body_motion(self) -> tuple[float, float]:
        """(s of the car body [m], forward speed of the car body [m/s]) at the current state."""
        track = self.model.track
        return _body_motion(self.adapter.views.qd, self.sim.body_index, self.model.wheelsets, track.data,
                            track.s0, track.ds, self.frame)

    def pre_step(self, mbs, t):
        try:
            self.adapter.refresh_views()
            self.model.new_step()
            if self.speed is None:
                self.s_body, self.speed = self.body_motion()
            force = self.sim.controller.update(self.speed, self.dt)
            heading = self.frame[2]
            self.sim.traction[0] = force * math.cos(heading)
            self.sim.traction[1] = force * math.sin(heading)
            return True
        except BaseException as error:  # noqa: BLE001 - re-raised after the solver returns
            self.error = error
            return False

    def post_step(self, mbs, t):
        try:
            self.adapter.evaluate_current()
            self.steps += 1
            model = self.model
            views = self.adapter.views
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
            self.check_state = check_contacts(model, self.sim.limits, t - self.t_log_start, self.check_state,
                                              views.q, views.qd, allow_contact_loss=not self.armed)
            self.s_body, self.speed = self.body_motion()
            self.log_state(t)
            if self.bar is not None and self.steps % 500 == 0:
                self.bar.update(500)
            return True
        except BaseException as error:  # noqa: BLE001
            self.error = error
            return False

    def log_state(self, t: float) -> None:
        """Log the current (converged) state if it is one of the logged steps k = 0, L, 2L, ... < n_log."""
        if t < self.t_log_start - 0.5 * self.dt:
            return
        if not self.speed > 0.0:
            raise CosimError(f"car stopped or reversed at t={t - self.t_log_start:.3f} s "
                             f"(s={self.s_body:.1f} m): speed {self.speed:.3f} m/s")
        k = int(round((t - self.t_log_start) / self.dt))
        if k % self.log_every or k >= self.n_log:
            return
        r = self.rows
        self.block_time[r] = t - self.t_log_start
        self.block_speed[r] = self.speed
        self.block_s[r] = self.s_body
        self.block_ws[r] = self.model.wheelsets
        self.block_contacts[r] = self.model.contacts
        self.block_traction[r] = self.sim.controller.force
        if self.block_rail is not None:
            self.block_rail[r] = self.model.rail_motion[:, :, 0, [1, 2, 4, 5]]
        self.rows += 1
        if self.rows == _LOG_BLOCK:
            self.flush()

    def flush(self) -> None:
        n = self.rows
        if n == 0 or self.writer is None:
            self.rows = 0
            return
        rail = self.block_rail[:n] if self.block_rail is not None else None
        self.writer.extend(log_block(self.block_time[:n], self.block_s[:n], self.block_speed[:n],
                                     self.block_traction[:n], self.block_ws[:n], self.block_contacts[:n],
                                     rail))
        if hasattr(self.writer, "extend_raw"):
            self.writer.extend_raw(self.block_time[:n], self.block_s[:n], self.block_speed[:n],
                                   self.block_ws[:n], self.block_contacts[:n], rail=rail)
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
    views = sim.adapter.views
    loop.check_state = check_contacts(sim.model, sim.limits, -n_settle * dt, None, views.q, views.qd,
                                      allow_contact_loss=not loop.armed)
    loop.s_body, loop.speed = loop.body_motion()
    if n_settle == 0:
        loop.log_state(0.0)  # the initial state is logged step k = 0 (no settling step ends there)
    wall = _time.perf_counter()
    try:
        ok = solver.SolveSystem(sim.mbs, settings)
    except Exception as error:  # Exudyn wraps failures of the solver and of user functions
        if loop.error is not None:
            raise _user_facing(loop.error) from None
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
