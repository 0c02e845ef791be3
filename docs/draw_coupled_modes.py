"""Draw docs/figures/coupled_modes.png: modes of one wheelset on the two rails of the field site.

Run from the project root: ``.venv/bin/python docs/draw_coupled_modes.py`` (about 90 s). The scenario
is scenarios/field_shipan.toml (paper Sec. 6: R = 300 m, d_f = 0.625 m, 60 km/h, CHN60, the
Guangzhou B-type motor car at AW2); the model is `vehicle_models.coupled_modes` (36 bays per rail,
wheel over mid-span), rigid and flexible wheelset below 1 kHz, in three readings each: lateral contact
free (then the contact at the rail head and on the axis give the same modes: the centred contact has
e = 0), lateral contact stuck with the contact on the rail's beam axis, and stuck at the rail head
(h = 119.3 mm above the shear centre, `track_models.rail_head.CHN60_HEAD`). Prints the table of the
modes with a wheelset kinetic share >= 10 % and every mode within +-10 Hz of the measured corrugation
frequencies 80 and 160 Hz (paper Sec. 6, Fig. 11(b)) with a wheelset share >= 1 %.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from cosim.scenario import Scenario  # noqa: E402
from vehicle_models import coupled_modes as cm  # noqa: E402

MEASURED = (80.0, 160.0)  # [Hz] paper Sec. 6, Fig. 11(b)
READINGS = (("free", "head", "free"), ("stuck, axis", "axis", "stuck"), ("stuck, head", "head", "stuck"))


def main() -> None:
    scenario = Scenario.from_toml(ROOT / "scenarios" / "field_shipan.toml")
    track = scenario.track
    models = {}
    for kind in ("rigid", "flexible"):
        for label, point, lateral in READINGS:
            models[f"{kind}, {label}"] = cm.wheelset_track_modes(
                track.support, wheelset=kind, f_max=1000.0, parameter_set=scenario.vehicle.parameter_set,
                load_case=scenario.vehicle.load_case, direction=track.direction, lateral_contact=lateral,
                contact_point=point)
    print(cm.table_text(models, min_wheelset_share=0.1))
    for f0 in MEASURED:
        for name, rows in models.items():
            near = [r for r in rows if abs(r.frequency - f0) <= 10.0 and r.kinetic["wheelset"] >= 0.01]
            print(f"{name}, {f0:g} +- 10 Hz, T_ws >= 0.01: {len(near)} modes")
            for r in near:
                print(f"   {r.frequency:8.2f}  {r.type}  (T_ws {r.kinetic['wheelset']:.2f})")
    passing = scenario.operation.speed / track.sleeper_spacing
    print(f"sleeper passing frequency v/d_f = {passing:.2f} Hz")
    out = ROOT / "docs" / "figures" / "coupled_modes.png"
    cm.plot_modes(models, out, f_max=1000.0, passing_frequency=passing, measured=MEASURED,
                  title="field site (R 300 m, d_f 0.625 m, 60 km/h): one wheelset on two rails, undamped; "
                        "lateral contact free / stuck, contact on the rail axis / head")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
