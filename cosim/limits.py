"""Input limits that follow from the physics and the machine, checked before a model is built
(`check`, called by `cosim.simulation.run` and by the command line before anything runs).

Time step against the creep force (refused past the stability bound, warned past the overshoot bound).
With ``solver.creep_update = "per_step"`` (the default) FASTSIM runs once per step and its forces are
held over the step: for the creep force the integration is explicit. Linearised (Kalker's linear
theory, the small-creepage end of FASTSIM) the longitudinal creep force of one wheel is
F_x = -G c^2 C11 xi_x with xi_x = v_slip / V, a damper of coefficient k = G c^2 C11 / V on the slip
velocity v_slip = V - omega r0 + u_dot of the wheel.  Both wheels of an axle act on the wheelset's
spin (inertia I_y, lever r0) and on its longitudinal translation (mass m; the primary suspension's
~80 ms period is slow on this scale), so the slip decays at the rate

    lambda = 2 k (r0^2 / I_y + 1 / m).

A forward step of a first-order decay multiplies the slip by (1 - lambda dt): for dt > 1 / lambda the
creepage overshoots and changes sign every step (decaying), for dt > 2 / lambda it grows until the
force saturates at mu N and then flips between +-mu N every step. For the B-type car (N = 61.8 kN,
c = 5.3 mm from Hertz with the wheel radius and a 300 mm rail crown, C11 = 4.47, I_y = 104 kg m^2,
m = 1539 kg) at 50 km/h: lambda = 3354 1/s, 1/lambda = 0.30 ms, 2/lambda = 0.60 ms -- issue 13
measured the sign-flipping +-20 kN creep force (friction power 932 W instead of 7 W) for
dt = 0.6 .. 1 ms. Refused: dt >= 2 / lambda; warned: dt > 1 / lambda. The lateral creep force
(C22 on the wheelset's lateral mass alone) gives a smaller rate and no tighter bound.  With
``creep_update = "residual"`` the creep forces are implicit and these bounds do not apply.

Time step against the contact spring (warned). The normal contact (Hertz, tangent stiffness
k_N = 1.5 N / delta) carries the wheelset's unsprung mass: omega_c = sqrt(2 k_N / m). It is in every
residual (implicit, stable at any step); with fewer than 10 steps per period its oscillation is not
resolved (the B-type car: 222 Hz, period 4.5 ms).

Sizes against memory and disk (refused). The allocations that grow with the inputs are estimated
before anything is allocated: the safety monitor's ring of the last max_airborne_time per wheel
(8 wheels x max_airborne_time / dt values), the flexible rails' FE model (elements per bay from the
element-size rule of `track_models.rail_mesh` at rail_modes_max_frequency, bays from the rail length;
a modal basis of ~n_dof / 6 modes of n_dof values per rail, twice for two rails) against half of the
physical memory; the run log (1.72 kB per logged step, the worst case of bench/log.py) against the
free space of the output folder; and the number of steps, which must be finite and below 1e10
(~30 days at the measured ~250 us per step).
"""
from __future__ import annotations

import logging
import math
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from cosim.errors import ScenarioError

logger = logging.getLogger(__name__)

__all__ = ["TimeStepLimits", "time_step_limits", "memory_estimate", "check", "MAX_STEPS",
           "LOG_BYTES_PER_STEP"]

RAIL_CROWN_RADIUS = 0.3  # [m] CHN60 / UIC60 rail-head crown radius (300 mm), as tests/helpers.synthetic_run
LOG_BYTES_PER_STEP = 1720  # [B] per logged step, worst case (random data) of bench/log.py
MAX_STEPS = 10**10  # ~30 days at ~250 us per step (the smoke run: 253 us/step)
DOFS_PER_NODE = 7  # [-] estimate: vertical and lateral deflection and slope, twist (+ quadratic mid-nodes)


@dataclass(frozen=True)
class TimeStepLimits:
    """Time-step bounds of a scenario [s] (module docstring): creep overshoot 1/lambda, creep stability
    2/lambda, contact resolution T_c/10; and the inputs used."""

    creep_overshoot: float
    creep_stability: float
    contact_resolution: float
    decay_rate: float
    contact_frequency: float


def time_step_limits(scenario) -> TimeStepLimits:
    """The bounds of the module docstring for the scenario's vehicle, load case, speed and steel."""
    from contact import hertz, kalker
    from vehicle_models.parameter_sets import by_name

    params = by_name(scenario.vehicle.parameter_set, scenario.vehicle.load_case)
    c = scenario.contact
    load, r0 = params.static_wheel_load(), params.wheel_radius
    ellipse = hertz.ellipse(1 / (2 * r0), 1 / (2 * RAIL_CROWN_RADIUS), load, c.young_modulus, c.poisson_ratio)
    c11 = float(kalker.coefficients(float(ellipse.a_over_b), c.poisson_ratio)[0])
    damping = c.shear_modulus * float(ellipse.a * ellipse.b) * c11 / scenario.operation.speed  # k [N s/m]
    wheelset = params.wheelset
    rate = 2 * damping * (r0**2 / wheelset.inertia[1] + 1 / wheelset.mass)
    omega = math.sqrt(2 * float(ellipse.normal_stiffness) / wheelset.mass)
    return TimeStepLimits(1 / rate, 2 / rate, 2 * math.pi / omega / 10, rate, omega / (2 * math.pi))


def memory_estimate(scenario) -> dict[str, float]:
    """Bytes of the allocations that grow with the inputs: {"safety_ring", "rails"} (module docstring)."""
    solver, track = scenario.solver, scenario.track
    ring = 8 * 2 * 8 * max(solver.max_airborne_time / solver.time_step, 1.0)
    rails = 0.0
    if track.flexible:
        from track_models.rail_mesh import elements_per_bay_for
        from track_models.sections import by_name

        per_bay = elements_per_bay_for(by_name(track.rail_section), track.sleeper_spacing,
                                       track.rail_modes_max_frequency)
        span = 15.0 + 2 * track.rail_length_margin  # [m] wheelset span of a car (14.9 m) + margins
        length = span if getattr(track, "rail_model", "full") == "window" else \
            scenario.run_distance + span
        bays = math.ceil(length / track.sleeper_spacing)
        n_dof = DOFS_PER_NODE * (bays * per_bay + 1)
        rails = 2 * 8 * n_dof * (n_dof / 6)
    return {"safety_ring": ring, "rails": rails}


def _physical_memory() -> float:
    try:
        return float(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return math.inf


def _gib(n: float) -> str:
    return f"{n / 2**30:.3g} GiB"


def check(scenario, out: str | Path | None = None) -> TimeStepLimits:
    """Refuse (ScenarioError, one line) or warn about the scenario as the module docstring says.

    out : the output folder; its free space is checked against the log size.
    """
    solver = scenario.solver
    dt = solver.time_step
    duration = scenario.run_duration  # validated finite and > 0 by cosim.scenario, but may be huge
    steps = duration / dt if math.isfinite(duration) else math.inf
    if not steps < MAX_STEPS:
        raise ScenarioError(f"{scenario.name}: {steps:.3g} time steps ({duration:.3g} s at "
                            f"solver.time_step = {dt:g} s) exceed the limit {MAX_STEPS:.0e} (~30 days "
                            f"at 250 us/step); check operation.speed, solver.distance/duration, time_step")
    limits = time_step_limits(scenario)
    if solver.creep_update == "per_step":
        if dt >= limits.creep_stability:
            raise ScenarioError(
                f"{scenario.name}: solver.time_step = {dt:g} s is past the stability limit "
                f"{limits.creep_stability:.3g} s of the per-step creep force (2/lambda, lambda = "
                f"{limits.decay_rate:.4g} 1/s: the creep force would flip sign every step, cosim.limits); "
                f"use a smaller time step or solver.creep_update = \"residual\"")
        if dt > limits.creep_overshoot:
            logger.warning("%s: solver.time_step = %g s > 1/lambda = %.3g s: the creepage overshoots and "
                           "alternates in sign for a few steps after every change (cosim.limits)",
                           scenario.name, dt, limits.creep_overshoot)
    if dt > limits.contact_resolution:
        logger.warning("%s: solver.time_step = %g s resolves the %.0f Hz contact-spring oscillation of the "
                       "wheelset with fewer than 10 steps per period (cosim.limits)", scenario.name, dt,
                       limits.contact_frequency)
    sizes = memory_estimate(scenario)
    memory = _physical_memory()
    if sum(sizes.values()) > 0.5 * memory:
        parts = ", ".join(f"{k} {_gib(v)}" for k, v in sizes.items() if v)
        raise ScenarioError(f"{scenario.name}: the model would need ~{_gib(sum(sizes.values()))} "
                            f"({parts}), more than half of the {_gib(memory)} of memory; check "
                            f"solver.time_step, solver.max_airborne_time, track.sleeper_spacing, "
                            f"track.rail_modes_max_frequency")
    if out is not None:
        folder = Path(out)
        while not folder.exists() and folder != folder.parent:
            folder = folder.parent
        log_bytes = math.ceil(steps / solver.log_every) * LOG_BYTES_PER_STEP
        try:
            free = shutil.disk_usage(folder).free
        except OSError:
            free = math.inf
        if log_bytes > free:
            raise ScenarioError(f"{scenario.name}: the run log would take up to {_gib(log_bytes)} "
                                f"({LOG_BYTES_PER_STEP} B per logged step), more than the {_gib(free)} free "
                                f"in {folder}; log less often (solver.log_every) or free space")
    return limits
