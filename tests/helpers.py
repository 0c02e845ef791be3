"""Test helpers: a synthetic run log for the post-processing tests and the paper check's JSON form.

Code only the tests use, kept out of the library (issue 9): `synthetic_run` writes a physically
plausible constant-contact run log through the real writer (`cosim.log.RunLogWriter`), `report_json`
serialises a `cosim.check_report.CheckReport`. Import as ``from tests.helpers import ...`` (pytest runs
from the project root, which is on sys.path through the rootdir conftest).
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path

import numpy as np

from cosim import schema
from cosim.log import CONTACTS, RunLogWriter


def report_json(report) -> str:
    """JSON text of a CheckReport: {"passed", "counts", "rows": [row fields]}."""
    return json.dumps(
        {"passed": report.passed, "counts": report.counts, "rows": [asdict(r) for r in report.rows]},
        indent=2,
    )


def synthetic_run(path: str | Path, n_steps: int = 2000, scenario=None, normal_force: float = 70e3,
                  creepage: tuple[float, float, float] = (-1.0e-3, 2.0e-3, 0.1),
                  ripple: float = 0.0, ripple_frequency: float | None = None, **writer_options) -> Path:
    """Write a physically plausible constant-contact run log, for tests and post-processing fixtures.

    Not a simulation: every wheel runs on its tread (point 0; the flange point 1 is out of contact) at
    constant speed with the same load and creepages; the contact quantities follow from simple closed
    forms so they are mutually consistent to a few per cent:

    - ellipse: equivalent radius Re = 1/(2 sqrt(A B)) with A = 1/(2 r0), B = 1/(2 * 0.3 m) (rail crown
      radius 300 mm), c = sqrt(a b) = (3 N Re / (4 E*))^(1/3), a/b = (B/A)^(2/3) (Greenwood's approximation,
      Johnson, Contact Mechanics, 1985, Sec. 4.2), penetration c^2/Re;
    - creep forces: Kalker's linear theory F = -G c^2 C xi (C11 = 4.12, C22 = 3.67, C23 = 1.47 at
      a/b = 1, nu = 0.25: Kalker 1990 Table E.3, shared/data/kalker_creep_coefficients.txt; the
      a/b = 1.25 of this contact changes them by < 10 %) saturated with Johnson-Vermeulen's cubic law
      at mu N;
      spin moment 0; friction power P = -(Fx xi_x + Fy xi_y) v >= 0; slip fraction |F_lin| / (3 mu N)
      clipped to 1 (the slip length of the cubic law).

    Parameters
    ----------
    path : path  Output run.h5.
    n_steps : int  Logged steps [-].
    scenario : cosim.Scenario  Speed, time step, friction and elastic constants (default: `Scenario()`,
        named "synthetic").
    normal_force : float  Static wheel load [N].
    creepage : (float, float, float)  Creepages xi_x [1], xi_y [1], spin phi [1/m] of every tread contact.
    ripple : float  Relative amplitude of a sinusoidal normal-force modulation [-] (0 = constant).
    ripple_frequency : float  Its frequency [Hz]; default the sleeper-passing frequency speed/spacing.
    writer_options : passed to RunLogWriter (buffer_rows, compression, ...).
    """
    from cosim.scenario import Scenario

    if scenario is None:
        scenario = Scenario(name="synthetic", description="tests.helpers.synthetic_run fixture")
    if not isinstance(n_steps, int) or n_steps < 2:
        raise ValueError(f"n_steps must be an integer >= 2, got {n_steps!r}")
    if not normal_force > 0:
        raise ValueError(f"normal_force must be > 0 N, got {normal_force!r}")
    if not 0 <= ripple < 1:
        raise ValueError(f"ripple must be within [0, 1), got {ripple!r}")
    speed = scenario.operation.speed
    mu = scenario.operation.friction
    contact = scenario.contact
    young, nu, shear = contact.young_modulus, contact.poisson_ratio, contact.shear_modulus
    dt = scenario.solver.time_step * scenario.solver.log_every
    frequency = speed / scenario.track.sleeper_spacing if ripple_frequency is None else ripple_frequency
    wheel_radius = 0.42  # [m] B-type new wheel (840 mm diameter), shared/data/metro_Btype_vehicle_params.txt

    t = np.arange(n_steps) * dt
    s_car = speed * t
    load = normal_force * (1.0 + ripple * np.sin(2 * np.pi * frequency * t))
    curvature_a, curvature_b = 1 / (2 * wheel_radius), 1 / (2 * 0.3)
    radius_eq = 1 / (2 * math.sqrt(curvature_a * curvature_b))
    e_star = young / (2 * (1 - nu**2))  # same steel on both bodies
    c = (3 * load * radius_eq / (4 * e_star)) ** (1 / 3)
    ratio = (curvature_b / curvature_a) ** (2 / 3)  # a/b > 1: longer along the rolling direction
    a, b = c * math.sqrt(ratio), c / math.sqrt(ratio)
    xi_x, xi_y, phi = creepage
    c11, c22, c23 = 4.12, 3.67, 1.47
    fx_lin = -shear * c**2 * c11 * xi_x
    fy_lin = -shear * c**2 * (c22 * xi_y + c23 * c * phi)
    f_lin = np.hypot(fx_lin, fy_lin)
    ratio_sat = np.minimum(f_lin / (3 * mu * load), 1.0)
    f_total = mu * load * (1 - (1 - ratio_sat) ** 3)
    scale = np.divide(f_total, f_lin, out=np.zeros_like(f_lin), where=f_lin > 0)
    fx, fy = fx_lin * scale, fy_lin * scale
    power = -(fx * xi_x + fy * xi_y) * speed

    def two_points(tread):
        out = np.zeros((n_steps, len(CONTACTS), schema.N_POINTS))
        out[:, :, 0] = np.asarray(tread)[:, None] if np.ndim(tread) else tread
        return out

    # Wheelset positions relative to the car-body centre: bogie centres at +-6.3 m, wheelbase 2.3 m
    # (shared/data/metro_Btype_vehicle_params.txt).
    offsets = np.array([7.45, 5.15, -5.15, -7.45])
    s_ws = s_car[:, None] + offsets[None, :]
    s_contact = np.repeat(s_ws, 2, axis=1)
    creep = np.zeros((n_steps, len(CONTACTS), schema.N_POINTS, 3))
    creep[:, :, 0, :] = creepage
    force = np.zeros((n_steps, len(CONTACTS), schema.N_POINTS, 2))
    force[:, :, 0, 0] = fx[:, None]
    force[:, :, 0, 1] = fy[:, None]
    block = {
        "time": t,
        "vehicle/s": s_car,
        "vehicle/speed": np.full(n_steps, speed),
        "vehicle/*/s": s_ws,
        "vehicle/*/lateral_displacement": np.zeros((n_steps, 4)),
        "vehicle/*/yaw": np.zeros((n_steps, 4)),
        "vehicle/*/roll": np.zeros((n_steps, 4)),
        "contact/*/s": np.stack([s_contact, s_contact], axis=2),
        "contact/*/normal_force": two_points(load),
        "contact/*/semi_axis_a": two_points(a),
        "contact/*/semi_axis_b": two_points(b),
        "contact/*/penetration": two_points(c**2 / radius_eq),
        "contact/*/creepage": creep,
        "contact/*/creep_force": force,
        "contact/*/spin_moment": two_points(0.0),
        "contact/*/friction_power": two_points(power),
        "contact/*/contact_area": two_points(np.pi * a * b),
        "contact/*/slip_fraction": two_points(ratio_sat),
        "contact/*/y_contact_rail": two_points(0.0),
        "contact/*/rolling_radius": two_points(wheel_radius),
        "contact/*/contact_angle": two_points(scenario.track.rail_inclination),
    }
    # The flange point is out of contact: every field 0 there (schema convention), also s.
    block["contact/*/s"][:, :, 1] = 0.0
    with RunLogWriter(path, {"scenario": scenario, "synthetic": True}, n_steps_hint=n_steps,
                      **writer_options) as writer:
        writer.extend(block)
    return Path(path)


def curving_markdown(table) -> str:
    """A ``cosim.curving.CurvingTable`` as Markdown (units in the header), for test output."""
    import math

    head = ("| R [m] | cant [mm] | ws | rail | point | N [kN] | a [mm] | b [mm] | xi_x [1e-3] "
            "| xi_y [1e-3] | phi [1/m] | Fx [kN] | Fy [kN] | abs(F)/(mu N) | abs(Fy)/(mu N) "
            "| gamma [deg] | AoA [mrad] | y [mm] |")
    lines = [head, "|" + "---|" * 18]
    for row in table.rows:
        lines.append(
            f"| {row['radius']:.0f} | {row['cant'] * 1e3:.0f} | {row['wheelset']} | {row['rail']} "
            f"| {row['point']} | {row['normal_force'] / 1e3:.1f} | {row['semi_axis_a'] * 1e3:.2f} "
            f"| {row['semi_axis_b'] * 1e3:.2f} | {row['xi_x'] * 1e3:.2f} | {row['xi_y'] * 1e3:.2f} "
            f"| {row['phi']:.3f} | {row['fx'] / 1e3:.2f} | {row['fy'] / 1e3:.2f} "
            f"| {row['saturation']:.2f} "
            f"| {row['lateral_saturation']:.2f} | {math.degrees(row['contact_angle']):.1f} "
            f"| {row['angle_of_attack'] * 1e3:.2f} | {row['lateral_displacement'] * 1e3:.2f} |")
    sums = ["", "| R [m] | sum of lateral wheel forces [kN] | m a_nc [kN] | ratio | speed range [m/s] |",
            "|---|---|---|---|---|"]
    for r in table.results:
        sums.append(f"| {r.radius:.0f} | {r.lateral_force_sum / 1e3:.2f} "
                    f"| {r.expected_lateral_force / 1e3:.2f} "
                    f"| {r.lateral_force_ratio:.3f} | {r.speed_range[0]:.3f}-{r.speed_range[1]:.3f} |")
    return "\n".join(lines + sums)


class ConeLookup:
    """Test-only stand-in of contact.geometry.WheelRailLookup: a conical wheel of conicity `lam` (exact
    lambda_e = lam) on a rail crown with constant Hertz curvatures, no flange point.

    height_offset = lam dy, contact angle atan(lam), rolling radius r0 + lam dy; dy is measured from the
    centred position (rail_offset = taping half distance). Defaults: curvature_a = 1.19 1/m ~ 1/(2 r0)
    along the rolling direction, curvature_b = 1.67 1/m ~ 1/(2 x 0.3 m rail crown) across
    (Johnson 1985 Sec. 4.1).
    """

    def __init__(self, lam: float = 0.05, r0: float = 0.42, curvature_a: float = 1.19,
                 curvature_b: float = 1.67):
        self.dy = np.arange(-0.015, 0.015 + 1e-12, 5e-5)
        n = self.dy.size
        self.height_offset = np.vstack([lam * self.dy, np.full(n, -1.0)])
        self.rail_y = np.zeros((2, n))
        self.wheel_y = np.vstack([-self.dy, np.zeros(n)])
        self.rolling_radius = np.vstack([r0 + lam * self.dy, np.full(n, r0)])
        self.contact_angle = np.vstack([np.full(n, math.atan(lam)), np.zeros(n)])
        self.curvature_A = np.full((2, n), curvature_a)
        self.curvature_B = np.full((2, n), curvature_b)
