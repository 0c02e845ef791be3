"""Horizontal track alignment: tangent, clothoid transition, circular curve, cant (pure numpy/scipy).

Layout along the arc length s of the track centre line (all lengths in metres):

    [0, s1)   tangent              curvature 0, cant 0
    [s1, s2)  entry transition     clothoid: curvature and cant ramp linearly 0 -> 1/R, 0 -> h
    [s2, s3)  circular curve       curvature 1/R, cant h
    [s3, s4)  exit transition      (exit=True) ramps back to 0
    [s4, s5]  tangent              (exit=True) of length tangent_length

Outside [0, s_end] the first tangent is extended backwards (s < 0); beyond the end the last
element is extended (the final tangent if exit=True, the circular curve if exit=False).

Conventions (DESIGN Sec. 4): global x along the first tangent, y to the left, z up. Signed
curvature > 0 for a left-hand curve. ``cant(s)`` and ``cant_angle(s)`` carry the sign of the
curvature: positive when the RIGHT rail is higher (the outer rail of a left-hand curve). The track
frame at s is R = Rz(heading) Rx(-cant_angle): x along the track, y to the left in the canted
track plane, z normal to it; the cant rotates the track about its centre line at rail level
(each rail moves by h/2), a choice that only shifts the centre-line height by h/2 compared with
the common practice of keeping the inner rail at grade.

Cant ramp rounding (``cant_ramp_rounding`` = L_r, default 0: the bare linear ramp): a linear cant
ramp meets the level cant of the tangent and of the circular curve with a kink in each rail's vertical
profile (slope change h / (2 L_t) per rail with the centre-line rotation above).  Track is not built
with such kinks: grade changes are rounded by vertical curves.  With L_r > 0 each end of the ramp is
rounded by a parabola of length L_r centred on the kink (the usual parabolic vertical curve; the ramp
starts L_r / 2 before the transition and reaches full cant L_r / 2 after it), so that cant(s) and the
rail heights are C1; each rail then has a vertical curve of radius R_v = 2 L_r L_t / h.  The curvature
keeps the linear (clothoid) ramp, so the cant deficiency differs from the unrounded one only over the
L_r / 2 on either side of each kink.  Why it matters: on rigid track a kink's velocity step
v h / (2 L_t) (21 mm/s at R = 200 m, 120 mm cant, 40 m transition, 50 km/h) rings the wheel on its
Hertz contact spring at ~150 Hz, and the multi-pass wear then grows a corrugation spot at the curve
entrance until the wheels hop (measured, docs/status.md).

Cant angle: sin(phi) = h / (2 b0) with 2 b0 the distance between the rail centres, 1500 mm for
1435 mm gauge (EN 13803:2017, track alignment design parameters; its cant deficiency
I = 11.8 V^2/R - D [mm, km/h, m] follows from 2 b0 = 1500 mm and g = 9.81 m/s^2). The default
``rail_centre_distance`` is gauge + 0.065 m, which reproduces 1.500 m for standard gauge.
"""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree
from scipy.special import fresnel

import quantities as q

GRAVITY = 9.81  # [m/s^2]

_TANGENT, _ENTRY, _CURVE, _EXIT, _END = 0, 1, 2, 3, 4


def _clothoid_xy(u: np.ndarray, a: float) -> tuple[np.ndarray, np.ndarray]:
    """X(u) = int_0^u cos(a t^2) dt, Y(u) = int_0^u sin(a t^2) dt for a >= 0 (Fresnel integrals).

    With a t^2 = pi tau^2 / 2: X = sqrt(pi/(2a)) C(u sqrt(2a/pi)), Y = sqrt(pi/(2a)) S(...)
    (scipy.special.fresnel returns (S, C) with the pi/2 normalisation).
    """
    u = np.asarray(u, dtype=float)
    if a <= 0.0:
        return u.copy(), np.zeros_like(u)
    scale = math.sqrt(math.pi / (2.0 * a))
    s_fresnel, c_fresnel = fresnel(u / scale)
    return scale * c_fresnel, scale * s_fresnel


def _rounded_ramp(u: np.ndarray, length: float, half: float) -> np.ndarray:
    """Linear ramp u / length from 0 to 1 (u [m] from the ramp start), each end rounded by a parabola
    over u in [-half, half] and [length - half, length + half] (C1; 0 < half <= length / 2)."""
    u = np.asarray(u, dtype=float)
    lead = (u + half) ** 2 / (4.0 * half * length)
    tail = 1.0 - (length + half - u) ** 2 / (4.0 * half * length)
    out = np.where(u < half, lead, np.where(u > length - half, tail, u / length))
    return np.clip(np.where(u <= -half, 0.0, np.where(u >= length + half, 1.0, out)), 0.0, 1.0)


class Alignment:
    """Tangent -> clothoid transition -> circular curve (-> exit transition -> tangent), with cant.

    tangent_length : float  Length of the entry (and exit) tangent [m], >= 0.
    transition_length : float  Length of each clothoid transition [m], >= 0 (0: curvature step).
    curve_length : float  Length of the circular curve [m], >= 0.
    radius : float  Curve radius R [m], > 0; ``math.inf`` for straight track.
    cant : float  Cant (superelevation) h of the outer rail in the curve [m], 0 <= h < 2 b0
        (stored as ``design_cant``; the method ``cant(s)`` gives the signed cant along the track).
    direction : str  "left" (curvature > 0) or "right".
    gauge : float  Track gauge [m].
    exit : bool  True: exit transition and final tangent follow the curve; False: the curve is the
        last element (and is extended beyond its end).
    rail_centre_distance : float or None  2 b0 for the cant angle [m]; None: gauge + 0.065.
    cant_ramp_rounding : float  Length L_r of the parabolic rounding centred on each end of a cant ramp
        [m], 0 <= L_r <= transition_length and <= curve_length (0: linear ramps with kinks; module
        docstring).

    Immutable once built (attributes cannot be reassigned).
    """

    def __init__(self, tangent_length: float, transition_length: float, curve_length: float,
                 radius: float, cant: float = 0.0, direction: str = "left", gauge: float = 1.435,
                 exit: bool = True, rail_centre_distance: float | None = None,
                 cant_ramp_rounding: float = 0.0) -> None:
        values = {}
        for name, value in (("tangent_length", tangent_length), ("transition_length", transition_length),
                            ("curve_length", curve_length)):
            values[name] = q.nonnegative(name, value, "m")
        radius = q.positive("radius", radius, "m", allow_inf=True)
        gauge = q.positive("gauge", gauge, "m")
        rail_distance = gauge + 0.065 if rail_centre_distance is None else rail_centre_distance
        rail_distance = q.number("rail_centre_distance", rail_distance, "m", minimum=gauge,
                                 strict_minimum=True)
        cant = q.number("cant", cant, "m", minimum=0.0, maximum=rail_distance, strict_maximum=True)
        if math.isinf(radius) and cant != 0.0:
            raise ValueError(f"cant must be 0 m on straight track (radius=inf), got {cant!r}")
        q.choice("direction", direction, ("left", "right"))
        if not isinstance(exit, bool):
            raise ValueError(f"exit must be True or False, got {exit!r}")
        # at most the transition and (with an exit) the curve length
        limit = min(values["transition_length"], values["curve_length"] if exit else math.inf)
        rounding = q.number("cant_ramp_rounding", cant_ramp_rounding, "m", minimum=0.0, maximum=limit)
        values.update(radius=radius, design_cant=cant, direction=direction, gauge=gauge, exit=exit,
                      rail_centre_distance=rail_distance, cant_ramp_rounding=rounding)
        for name, value in values.items():
            object.__setattr__(self, name, value)
        object.__setattr__(self, "_segments", self._build())
        object.__setattr__(self, "_tree_cache", None)

    def __setattr__(self, name, value):
        raise AttributeError(f"Alignment is immutable (cannot set {name!r})")

    def __repr__(self) -> str:
        return (f"Alignment(tangent_length={self.tangent_length}, "
                f"transition_length={self.transition_length}, curve_length={self.curve_length}, "
                f"radius={self.radius}, cant={self.design_cant}, "
                f"direction={self.direction!r}, gauge={self.gauge}, exit={self.exit}, "
                f"rail_centre_distance={self.rail_centre_distance}, "
                f"cant_ramp_rounding={self.cant_ramp_rounding})")

    # --- construction ----------------------------------------------------------------------------
    def _build(self) -> dict:
        sign = 1.0 if self.direction == "left" else -1.0
        kappa = 0.0 if math.isinf(self.radius) else sign / self.radius
        lt, ls, lc = self.tangent_length, self.transition_length, self.curve_length
        s1 = lt
        s2 = s1 + ls
        s3 = s2 + lc
        s4 = s3 + ls if self.exit else s3
        s5 = s4 + lt if self.exit else s3
        a = abs(kappa) / (2.0 * ls) if ls > 0.0 else 0.0  # clothoid psi = a u^2 (signed below)
        p1 = np.array([s1, 0.0])
        if ls > 0.0:
            x_end, y_end = _clothoid_xy(np.array([ls]), a)
            p2 = p1 + np.array([x_end[0], sign * y_end[0]])
        else:
            x_end, y_end = np.array([0.0]), np.array([0.0])
            p2 = p1.copy()
        psi2 = kappa * ls / 2.0
        psi3 = psi2 + kappa * lc
        psi4 = psi3 + kappa * ls / 2.0
        if kappa != 0.0:
            rho = 1.0 / kappa  # signed radius
            centre = p2 + rho * np.array([-math.sin(psi2), math.cos(psi2)])
            p3 = centre + rho * np.array([math.sin(psi3), -math.cos(psi3)])
        else:
            rho, centre = math.inf, None
            p3 = p2 + lc * np.array([math.cos(psi2), math.sin(psi2)])
        # Exit clothoid mirrored from its end: P(v) = P4 - R(psi4) [X(v), -sign Y(v)], v = s4 - s.
        c4, s4n = math.cos(psi4), math.sin(psi4)
        rot4 = np.array([[c4, -s4n], [s4n, c4]])
        p4 = p3 + rot4 @ np.array([x_end[0], -sign * y_end[0]]) if self.exit else p3
        return dict(sign=sign, kappa=kappa, a=a, s=(0.0, s1, s2, s3, s4, s5), p1=p1, p2=p2, p3=p3, p4=p4,
                    psi=(0.0, 0.0, psi2, psi3, psi4), rho=rho, centre=centre, rot4=rot4)

    # --- basic geometry --------------------------------------------------------------------------
    @property
    def length(self) -> float:
        """Total designed length s_end [m] (extrapolation beyond it is allowed)."""
        return self._segments["s"][5]

    @property
    def curvature_max(self) -> float:
        """Signed curvature of the circular curve 1/R [1/m] (0 for straight track)."""
        return self._segments["kappa"]

    @property
    def segment_starts(self) -> tuple[float, ...]:
        """Arc lengths (s1 transition start, s2 curve start, s3 curve end, s4 exit end) [m]."""
        return self._segments["s"][1:5]

    def _check_s(self, s) -> np.ndarray:
        s = np.asarray(s, dtype=float)
        if np.any(~np.isfinite(s)):
            raise ValueError("arc length s must be finite (got NaN or inf)")
        return s

    def _ramp(self, s: np.ndarray) -> np.ndarray:
        """Fraction (0..1) of the full curve value reached at s: the linear transition ramps."""
        _, s1, s2, s3, s4, _ = self._segments["s"]
        ls = self.transition_length
        if ls > 0.0:
            up = np.clip((s - s1) / ls, 0.0, 1.0)
        else:
            up = (s >= s1).astype(float)
        if not self.exit:
            return up
        if ls > 0.0:
            down = np.clip((s4 - s) / ls, 0.0, 1.0)
        else:
            down = (s < s3).astype(float)
        return np.minimum(up, down)

    def _cant_ramp(self, s: np.ndarray) -> np.ndarray:
        """Fraction (0..1) of the design cant at s: the linear ramps, their ends rounded over L_r."""
        half = 0.5 * self.cant_ramp_rounding
        if half == 0.0:
            return self._ramp(s)
        _, s1, _, _, s4, _ = self._segments["s"]
        length = self.transition_length
        up = _rounded_ramp(s - s1, length, half)
        if not self.exit:
            return up
        return np.minimum(up, _rounded_ramp(s4 - s, length, half))

    def curvature(self, s) -> np.ndarray:
        """Signed curvature at arc length s [1/m] (linear ramps in the transitions)."""
        s = self._check_s(s)
        return self._segments["kappa"] * self._ramp(s)

    def cant(self, s) -> np.ndarray:
        """Signed cant at s [m]: > 0 when the right rail is higher (left-hand curve)."""
        s = self._check_s(s)
        return self._segments["sign"] * self.design_cant * self._cant_ramp(s)

    def cant_angle(self, s) -> np.ndarray:
        """Signed cant angle phi at s [rad], sin(phi) = h / (2 b0) (EN 13803; module docstring)."""
        return np.arcsin(self.cant(s) / self.rail_centre_distance)

    def heading(self, s) -> np.ndarray:
        """Heading angle psi(s) of the tangent from the global x axis, counter-clockwise [rad]."""
        s = self._check_s(s)
        seg = self._segments
        _, s1, s2, s3, s4, _ = seg["s"]
        kappa, ls = seg["kappa"], self.transition_length
        psi = np.zeros_like(s)
        u = np.clip(s - s1, 0.0, ls)
        psi += (kappa * u**2 / (2.0 * ls)) if ls > 0.0 else 0.0
        if self.exit:
            psi += kappa * np.clip(s - s2, 0.0, s3 - s2)
            v = np.clip(s - s3, 0.0, ls)
            psi += (kappa * (v - v**2 / (2.0 * ls))) if ls > 0.0 else 0.0
        else:
            psi += kappa * np.maximum(s - s2, 0.0)
        return psi

    def position(self, s) -> np.ndarray:
        """Global (x, y) of the track centre line at s [m], shape s.shape + (2,)."""
        s = self._check_s(s)
        seg = self._segments
        _, s1, s2, s3, s4, _ = seg["s"]
        sign, a = seg["sign"], seg["a"]
        out = np.empty(s.shape + (2,))
        shape = s.shape
        s = s.ravel()
        out = out.reshape(-1, 2)
        region = np.digitize(s, [s1, s2, s3, s4]) if self.exit else np.digitize(s, [s1, s2])
        # first tangent (and its backward extension)
        m = region == _TANGENT
        out[m, 0], out[m, 1] = s[m], 0.0
        m = region == _ENTRY
        if np.any(m):
            x, y = _clothoid_xy(s[m] - s1, a)
            out[m] = seg["p1"] + np.stack([x, sign * y], axis=-1)
        m = region == _CURVE
        if np.any(m):
            if seg["centre"] is None:
                psi2 = seg["psi"][2]
                out[m] = seg["p2"] + (s[m] - s2)[:, None] * np.array([math.cos(psi2), math.sin(psi2)])
            else:
                psi = self.heading(s[m])
                out[m] = seg["centre"] + seg["rho"] * np.stack([np.sin(psi), -np.cos(psi)], axis=-1)
        if self.exit:
            m = region == _EXIT
            if np.any(m):
                x, y = _clothoid_xy(s4 - s[m], a)
                out[m] = seg["p4"] - np.stack([x, -sign * y], axis=-1) @ seg["rot4"].T
            m = region == _END
            if np.any(m):
                psi4 = seg["psi"][4]
                out[m] = seg["p4"] + (s[m] - s4)[:, None] * np.array([math.cos(psi4), math.sin(psi4)])
        return out.reshape(shape + (2,))

    def frame(self, s) -> tuple[np.ndarray, np.ndarray]:
        """Track frame at s: origin (x, y, 0) [m] and rotation matrix R = Rz(psi) Rx(-phi).

        Returns (origin, rotation) with shapes s.shape + (3,) and s.shape + (3, 3); the columns of
        the rotation are the track x (along), y (left, in the canted plane) and z (normal) axes.
        """
        s = self._check_s(s)
        xy = self.position(s)
        origin = np.concatenate([xy, np.zeros(s.shape + (1,))], axis=-1)
        psi, phi = self.heading(s), self.cant_angle(s)
        cp, sp, cf, sf = np.cos(psi), np.sin(psi), np.cos(phi), np.sin(phi)
        rotation = np.empty(s.shape + (3, 3))
        # Rz(psi) @ Rx(-phi)
        rotation[..., 0, 0], rotation[..., 0, 1], rotation[..., 0, 2] = cp, -sp * cf, -sp * sf
        rotation[..., 1, 0], rotation[..., 1, 1], rotation[..., 1, 2] = sp, cp * cf, cp * sf
        rotation[..., 2, 0], rotation[..., 2, 1], rotation[..., 2, 2] = 0.0, -sf, cf
        return origin, rotation

    def unbalanced_lateral_acceleration(self, s, speed, gravity: float = GRAVITY) -> np.ndarray:
        """Unbalanced lateral acceleration a_nc = v^2 kappa - g h / (2 b0) [m/s^2] (EN 13803).

        speed : float or array  Forward speed v [m/s]. Positive result: towards the left (the
        curve centre of a left-hand curve); 2 b0 = ``rail_centre_distance``.
        """
        speed = np.asarray(speed, dtype=float)
        if np.any(~np.isfinite(speed)):
            raise ValueError("speed must be finite")
        return speed**2 * self.curvature(s) - gravity * self.cant(s) / self.rail_centre_distance

    a_nc = unbalanced_lateral_acceleration

    # --- projection ------------------------------------------------------------------------------
    def _tree(self):
        cache = self._tree_cache
        if cache is None:
            s_end = self.length
            step = 0.5
            grid = np.linspace(-50.0, s_end + 50.0, int(math.ceil((s_end + 100.0) / step)) + 1)
            cache = (cKDTree(self.position(grid)), grid)
            object.__setattr__(self, "_tree_cache", cache)
        return cache

    def project(self, x, y, iterations: int = 30) -> tuple[np.ndarray, np.ndarray]:
        """Nearest centre-line point of global points (x, y): arc length s [m], lateral offset [m].

        The lateral offset is measured along the horizontal left normal (positive to the left).
        Closed form on tangents and on the circular curve; Newton iteration (from a 0.5 m grid
        guess) on the clothoids. Points farther than 50 m beyond either end are extrapolated on
        the end elements. Vectorised over x, y.
        """
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if np.any(~np.isfinite(x)) or np.any(~np.isfinite(y)):
            raise ValueError("project: x and y must be finite (got NaN or inf)")
        x, y = np.broadcast_arrays(x, y)
        shape = x.shape
        q = np.stack([x.ravel(), y.ravel()], axis=-1)
        tree, grid = self._tree()
        _, index = tree.query(q)
        s = grid[index]
        seg = self._segments
        _, s1, s2, s3, s4, _ = seg["s"]
        # Closed forms where the grid guess lies on a tangent or the circle.
        region = np.digitize(s, [s1, s2, s3, s4]) if self.exit else np.digitize(s, [s1, s2])
        m = region == _TANGENT
        s[m] = q[m, 0]
        if self.exit:
            m = region == _END
            psi4 = seg["psi"][4]
            t4 = np.array([math.cos(psi4), math.sin(psi4)])
            s[m] = s4 + (q[m] - seg["p4"]) @ t4
        m = region == _CURVE
        if np.any(m) and seg["centre"] is not None:
            d = q[m] - seg["centre"]
            # position = centre + rho (sin psi, -cos psi)  =>  psi = atan2(-d_x, d_y) (rho > 0) etc.
            rho = seg["rho"]
            psi = np.arctan2(d[:, 0] * np.sign(rho), -d[:, 1] * np.sign(rho))
            psi2 = seg["psi"][2]
            dpsi = np.mod(psi - psi2 + math.pi, 2.0 * math.pi) - math.pi
            s[m] = s2 + dpsi / seg["kappa"]
        # Newton refinement (exact within 2 iterations on the closed-form parts, needed on clothoids).
        for _ in range(iterations):
            p = self.position(s)
            psi = self.heading(s)
            t = np.stack([np.cos(psi), np.sin(psi)], axis=-1)
            n = np.stack([-np.sin(psi), np.cos(psi)], axis=-1)
            r = q - p
            f = np.einsum("ij,ij->i", r, t)
            df = 1.0 - self.curvature(s) * np.einsum("ij,ij->i", r, n)
            step = f / df
            s = s + step
            if np.all(np.abs(step) < 1e-11):
                break
        p = self.position(s)
        psi = self.heading(s)
        lateral = -(q[:, 0] - p[:, 0]) * np.sin(psi) + (q[:, 1] - p[:, 1]) * np.cos(psi)
        return s.reshape(shape), lateral.reshape(shape)
