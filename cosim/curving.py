"""Steady-curving study: the car run into a circular curve, its contacts averaged once every wheelset is
in it (``steady_curving``), for several radii (``steady_curving_table``, the inputs to G_c of the
paper's Sec. 4.1 cases), with the metro design cant (``design_cant``).

Checked against the lateral force balance m (v^2 cos(phi) / R - g sin(phi)) of the canted track plane in
``tests/regression/test_vehicle_curving.py``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

import quantities
from contact import kernels
from contact.model import CouplingOptions
from cosim.assembly import GRAVITY, build_simulation
from cosim.recording import ContactRecorder
from cosim.schema import SIDES
from cosim.simulation import release
from cosim.timeloop import integrate

__all__ = ["design_cant", "SteadyCurving", "steady_curving", "CurvingTable", "steady_curving_table"]


def _region(contact_angle: float) -> str:
    """Wheel profile region of a contact by its angle: tread (< 8 deg), flange root (< 50 deg), flange."""
    if contact_angle < math.radians(8.0):
        return "tread"
    return "flange root" if contact_angle < math.radians(50.0) else "flange"


def design_cant(radius: float, speed_kmh: float, cap_mm: float = 120.0) -> float:
    """Metro design cant h = 11.8 v^2 / R [mm] rounded to 5 mm and capped (GB 50157-2013 as quoted,
    from memory, in ``scenarios/radius_R*.toml``); returns metres.

    radius : float  Curve radius [m], > 0. speed_kmh : float  Design speed [km/h], > 0.
    cap_mm : float  Maximum cant [mm].
    """
    quantities.positive("radius", radius, "m")
    quantities.positive("speed_kmh", speed_kmh, "km/h")
    h = 11.8 * speed_kmh**2 / radius
    return min(cap_mm, 5.0 * round(h / 5.0)) * 1e-3


@dataclass(frozen=True)
class SteadyCurving:
    """Time averages over the steady circular-curve section of one curving run.

    radius [m], cant [m], speed [m/s]; window : (s_start, s_end) of the car body [m] and steps [-];
    unbalanced_acceleration : v^2 cos(phi)/R - g sin(phi) in the track plane [m/s^2] (phi cant angle);
    lateral_force_sum : sum over the 8 wheels of the track-plane lateral (+ left) components of the
        normal and creep forces on the wheels, averaged over the window [N];
    expected_lateral_force : total mass x unbalanced_acceleration [N];
    wheels : tuple of dicts, one per wheel (wheelset 1 left first), averages of: normal_force [N],
        semi_axis_a, semi_axis_b [m], xi_x, xi_y [-], phi [1/m], fx, fy [N], saturation |F|/(mu N),
        lateral_saturation |Fy|/(mu N), contact_angle [rad], flange_share (fraction of N on point 1),
        angle_of_attack (wheelset yaw relative to the track) [rad], lateral_displacement [m], point
        (profile region of the dominant point by contact angle: tread, flange root, flange);
        values of the dominant point (larger mean N) except normal_force (both points).
    speed_range : (min, max) car-body speed in the window [m/s].
    """

    radius: float
    cant: float
    speed: float
    friction: float
    window: tuple[float, float, int]
    unbalanced_acceleration: float
    lateral_force_sum: float
    expected_lateral_force: float
    wheels: tuple
    speed_range: tuple[float, float]

    @property
    def lateral_force_ratio(self) -> float:
        """lateral_force_sum / expected_lateral_force [-]."""
        return self.lateral_force_sum / self.expected_lateral_force


def steady_curving(radius: float, speed: float, cant: float, friction: float = 0.35,
                   curve_length: float = 60.0, transition_length: float = 20.0, tangent_length: float = 5.0,
                   direction: str = "left", settle_distance: float = 5.0,
                   options: CouplingOptions | None = None, overrides: dict | None = None) -> SteadyCurving:
    """Run the car into a circular curve and average the contacts once every wheelset is in it.

    radius [m], speed [m/s], cant [m], friction [-]; curve_length, transition_length, tangent_length [m]
    of the alignment; settle_distance : distance the REAR wheelset must have run into the circular
    curve, past the end of the cant ramp's rounding, before the averaging window opens [m];
    overrides : extra scenario keys ("section.key": value).
    """
    from cosim.scenario import Scenario

    data = {"name": "steady_curving",
            "track": {"radius": float(radius), "cant": float(cant), "direction": direction,
                      "tangent_length": float(tangent_length), "transition_length": float(transition_length),
                      "curve_length": float(curve_length)},
            "operation": {"speed": float(speed), "friction": float(friction)},
            "solver": {"start": "steady"}}
    scenario = Scenario.from_dict(data)
    if overrides:
        scenario = scenario.with_overrides(overrides)
    sim = build_simulation(scenario, options=options)
    recorder = ContactRecorder()
    try:
        integrate(sim, scenario.run_duration, writer=recorder)
    finally:
        release(sim)  # the pure-Python parts (alignment, params) stay usable
    contacts = recorder.contacts
    wheelsets = recorder.wheelsets
    body_speed = recorder.speed
    s_curve = tangent_length + transition_length
    s_full = s_curve + 0.5 * scenario.track.cant_ramp_rounding  # full cant past the ramp's rounding
    rear = wheelsets[:, -1, kernels.W_S]
    front = wheelsets[:, 0, kernels.W_S]
    window = (rear >= s_full + settle_distance) & (front <= s_curve + curve_length)
    if np.count_nonzero(window) < 100:
        raise ValueError(f"curve_length {curve_length} m too short for a steady window behind the car "
                         f"(rear wheelset must run {settle_distance} m into the curve past the cant "
                         f"ramp's rounding)")
    c = contacts[window]
    w = wheelsets[window]
    body_s = recorder.s[window]
    phi = math.asin(sim.alignment.cant(s_full + 1.0).item() / sim.alignment.rail_centre_distance)
    sign = 1.0 if direction == "left" else -1.0
    a_nc = sign * (speed**2 * math.cos(phi) / radius) - GRAVITY * math.sin(phi) * sign
    lateral_sum = float(np.mean(np.sum(c[..., kernels.C_TY], axis=(1, 2, 3))))
    wheels = []
    mu = friction
    for i in range(c.shape[1]):
        for side in range(2):
            n_pts = c[:, i, side, :, kernels.C_N]
            dominant = int(np.argmax(n_pts.mean(axis=0)))
            d = c[:, i, side, dominant]
            n_total = n_pts.sum(axis=1)
            normal, fy = d[:, kernels.C_N], d[:, kernels.C_FY]
            f_abs = np.hypot(d[:, kernels.C_FX], fy)
            with np.errstate(invalid="ignore", divide="ignore"):
                sat = np.where(normal > 0, f_abs / (mu * normal), 0.0)
                lat = np.where(normal > 0, np.abs(fy) / (mu * normal), 0.0)
            wheels.append({
                "wheelset": i + 1, "side": SIDES[side],
                "rail": ("inner" if (side == 0) == (direction == "left") else "outer"),
                "point": _region(float(d[:, kernels.C_ANGLE].mean())),
                "normal_force": float(n_total.mean()),
                "semi_axis_a": float(d[:, kernels.C_A].mean()),
                "semi_axis_b": float(d[:, kernels.C_B].mean()),
                "xi_x": float(d[:, kernels.C_XI].mean()), "xi_y": float(d[:, kernels.C_ETA].mean()),
                "phi": float(d[:, kernels.C_PHI].mean()),
                "fx": float(d[:, kernels.C_FX].mean()), "fy": float(d[:, kernels.C_FY].mean()),
                "saturation": float(sat.mean()), "lateral_saturation": float(lat.mean()),
                "contact_angle": float(d[:, kernels.C_ANGLE].mean()),
                "flange_share": float(np.mean(np.where(n_total > 0, n_pts[:, 1] / np.maximum(n_total, 1e-9),
                                                       0.0))),
                "angle_of_attack": float(w[:, i, kernels.W_YAW].mean()),
                "lateral_displacement": float(w[:, i, kernels.W_LATERAL].mean()),
            })
    return SteadyCurving(radius=float(radius), cant=float(cant), speed=float(speed), friction=float(friction),
                         window=(float(body_s[0]), float(body_s[-1]), int(np.count_nonzero(window))),
                         unbalanced_acceleration=float(a_nc), lateral_force_sum=lateral_sum,
                         expected_lateral_force=float(sim.params.total_mass * a_nc), wheels=tuple(wheels),
                         speed_range=(float(body_speed[window].min()), float(body_speed[window].max())))


@dataclass(frozen=True)
class CurvingTable:
    """Per-wheel steady-curving contact quantities for several radii (inputs to G_c).

    results : tuple of SteadyCurving, one per radius.
    """

    results: tuple

    @property
    def rows(self) -> list[dict]:
        """One dict per radius and wheel: radius [m], cant [m], then the SteadyCurving.wheels fields."""
        out = []
        for r in self.results:
            for wheel in r.wheels:
                out.append({"radius": r.radius, "cant": r.cant, "speed": r.speed, **wheel})
        return out

    def inner_leading_saturation(self) -> dict:
        """|F|/(mu N) of the leading wheelset's inner wheel per radius [-] (the paper's premise, Sec. 3.1:
        saturated lateral creep force, T_y = mu N, on the inner rail of small-radius curves)."""
        return {r.radius: next(w["saturation"] for w in r.wheels
                               if w["wheelset"] == 1 and w["rail"] == "inner")
                for r in self.results}


def steady_curving_table(radii=(200.0, 300.0, 400.0, 1000.0), speed_kmh: float = 50.0, cants=None,
                         friction: float = 0.35, curve_length: float = 60.0,
                         options: CouplingOptions | None = None) -> CurvingTable:
    """Steady-curving contact table for several radii at one speed (default: the paper's Sec. 4.1 cases).

    radii : sequence of float  Curve radii [m]. speed_kmh : float  Speed [km/h].
    cants : sequence of float or None  Cant per radius [m]; None: ``design_cant`` (120/100/75/30 mm for
        the default radii at 50 km/h, as ``scenarios/radius_R*.toml``).
    friction : float  mu [-]. curve_length : float  Length of each circular curve [m].
    """
    radii = [float(r) for r in radii]
    if cants is None:
        cants = [design_cant(r, speed_kmh) for r in radii]
    if len(cants) != len(radii):
        raise ValueError(f"need one cant per radius, got {len(cants)} cants for {len(radii)} radii")
    speed = speed_kmh / 3.6
    return CurvingTable(tuple(steady_curving(r, speed, h, friction=friction, curve_length=curve_length,
                                             options=options) for r, h in zip(radii, cants, strict=True)))
