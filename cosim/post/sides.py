"""Which rail is which: the inner/outer rail of a scenario's curve as the logged side "left"/"right".

The run log names wheels by side (``contact/ws1_left``); the paper speaks of the inner (low) and outer
(high) rail of the curve. DESIGN Sec. 4: a left-hand curve (signed curvature > 0) has the left rail
inner. Used by the wear, the G_c contact parameters and the paper check alike.
"""

from __future__ import annotations

import math

import quantities as q

__all__ = ["RAILS", "rail_side"]

#: Names a rail can be asked for by.
RAILS = ("inner", "outer", "left", "right")


def rail_side(scenario, rail: str) -> str:
    """Side ("left"/"right") of `rail` ("inner", "outer", "left", "right") in the scenario's curve.

    Raises
    ------
    ValueError  Unknown rail name, or "inner"/"outer" on straight track.
    """
    q.choice("rail", rail, RAILS)
    if rail in ("left", "right"):
        return rail
    track = scenario.track
    if math.isinf(track.radius):
        raise ValueError(
            f"rail {rail!r} is undefined on straight track (radius = inf); use 'left' or 'right'"
        )
    inner = "left" if track.direction == "left" else "right"
    if rail == "inner":
        return inner
    return "right" if inner == "left" else "left"
