"""Scenario keys of the rail loaded at its head (issue 12): defaults, and bad values named."""

from __future__ import annotations

import math

import pytest

from cosim.errors import ScenarioError
from cosim.scenario import Scenario


def _scenario(**track):
    return Scenario.from_dict({"name": "head_keys", "track": {"flexible": True, **track}})


def test_defaults_keep_the_axis_contact():
    track = _scenario().track
    assert track.rail_contact_point == "axis"
    assert track.rail_head_height == pytest.approx(0.1193)
    assert track.head_web_stiffness == math.inf
    head = _scenario(rail_contact_point="head", head_web_stiffness=3.3e7).track
    assert head.rail_contact_point == "head" and head.head_web_stiffness == 3.3e7


@pytest.mark.parametrize("track, message", [
    ({"rail_contact_point": "shear_centre"}, r"rail_contact_point"),
    ({"head_web_stiffness": -1.0}, r"head_web_stiffness"),
    ({"head_web_stiffness": float("nan")}, r"head_web_stiffness"),
    ({"rail_head_height": 0.5}, r"rail_head_height"),
    ({"rail_contact_point": "head", "rail_model": "full"}, r"rail_contact_point.*window"),
])
def test_bad_head_keys_are_named(track, message):
    with pytest.raises(ScenarioError, match=message):
        _scenario(**track)
