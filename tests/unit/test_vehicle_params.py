"""Vehicle parameter sets: transcription of the published tables, derived axle loads, bad input."""
from __future__ import annotations

import dataclasses
import math
import re

import pytest

from vehicle_models.parameter_sets import btype_guangzhou, by_name, manchester_vehicle1
from vehicle_models.params import (
    BodyParams,
    PrimarySuspensionParams,
    SecondarySuspensionParams,
    VehicleParams,
)


def _numbers(line: str) -> list[float]:
    return [float(x) for x in re.findall(r"\d+(?:\.\d+)?", line)]


def _row(path, key: str) -> str:
    for line in path.read_text().splitlines():
        if line.startswith(key):
            # drop the trailing source column ("H20", "T,C", "C (pitch also T)")
            return re.sub(r"\s{2,}[A-Z][A-Za-z0-9,]*( \(.*\))?\s*$", "", line[len(key):])
    raise AssertionError(f"row {key!r} not found in {path}")


# --- transcription of the shared tables -----------------------------------------------------------
def test_btype_motor_car_body_masses_match_h20_table(shared_data):
    # [H20] Table 6 motor car body mass empty / AW2 / AW3 [t]; transcription must be exact (1 kg).
    path = shared_data / "metro_Btype_vehicle_params.txt"
    row = _row(path, "car body mass empty / AW2 (quota) / AW3 (crush)")
    motor = _numbers(row.split(";")[1])[:3]
    for case, tonnes in zip(("empty", "AW2", "AW3"), motor, strict=True):
        assert btype_guangzhou.params(case).car_body.mass == pytest.approx(tonnes * 1000.0, abs=1.0)


def test_btype_motor_frame_wheelset_primary_match_h20_table(shared_data):
    path = shared_data / "metro_Btype_vehicle_params.txt"
    p = btype_guangzhou.params()
    # value pairs are trailer/motor; the motor value is the second of each pair [H20]
    assert p.bogie_frame.mass == pytest.approx(_numbers(_row(path, "frame mass "))[1] * 1e3, abs=1.0)
    assert p.wheelset.mass == pytest.approx(_numbers(_row(path, "wheelset mass "))[1] * 1e3, abs=1.0)
    frame_inertia = _numbers(_row(path, "frame roll / pitch / yaw inertia"))
    assert p.bogie_frame.inertia == pytest.approx(tuple(v * 1e3 for v in frame_inertia[1::2]), abs=1.0)
    ws_inertia = _numbers(_row(path, "wheelset roll / pitch / yaw inertia"))
    assert p.wheelset.inertia == pytest.approx(tuple(v * 1e3 for v in ws_inertia[1::2]), abs=1.0)
    kxy = _numbers(_row(path, "primary stiffness per axlebox x / y"))
    kz = _numbers(_row(path, "primary vertical stiffness per axlebox"))[0]
    assert p.primary.stiffness == pytest.approx((kxy[1] * 1e6, kxy[3] * 1e6, kz * 1e6), rel=1e-12)
    crush = [_numbers(_row(path, f"car body {axis} inertia (crush)"))[1] * 1e3
             for axis in ("roll", "pitch", "yaw")]
    assert btype_guangzhou.params("AW3").car_body.inertia == pytest.approx(tuple(crush), abs=1.0)


def test_inertia_scaling_rule_reproduces_h20_trailer_quota_inertias():
    # [H20] Table 6 (page preview.hindawi.com/journals/mpe/2020/1584624/tab6) lists the TRAILER body
    # inertias at quota load as 29.335 / 1202.387 / 1192.428 t m^2 against 33.956 / 1391.814 /
    # 1380.284 at crush, for body masses 35.8 t / 41.44 t: the same mass-ratio scaling the motor
    # car's load cases use. Tolerance 0.05 %: the table prints 5-7 significant digits.
    crush = (33_956.0, 1_391_814.0, 1_380_284.0)
    quota = btype_guangzhou.scale_inertia(crush, 35_800.0, 41_440.0)
    assert quota == pytest.approx((29_335.0, 1_202_387.0, 1_192_428.0), rel=5e-4)


def test_btype_axle_loads_per_load_case():
    # [ZELC] axle load 14 t for the Guangzhou Line 3 B-type car; the motor car reaches it at AW3:
    # (43.08 + 2 x 6.498) t / 4 = 14.02 t. Tolerance 0.5 %: the published value is a round figure.
    assert btype_guangzhou.params("AW3").axle_load == pytest.approx(14_000.0, rel=5e-3)
    # AW2 and empty follow from the [H20] masses: (37.4 + 12.996)/4 and (22.4 + 12.996)/4 t.
    assert btype_guangzhou.params("AW2").axle_load == pytest.approx(12_599.0, abs=1.0)
    assert btype_guangzhou.params("empty").axle_load == pytest.approx(8_849.0, abs=1.0)


def test_btype_complete_bogie_mass_matches_h20():
    # [H20] complete motor bogie 6.5 t = frame 3.42 t + 2 wheelsets 1.539 t (to the table's 0.1 t).
    assert btype_guangzhou.params().bogie_mass == pytest.approx(6_500.0, abs=50.0)


def test_manchester_values_match_shared_file(shared_data):
    path = shared_data / "manchester_benchmark_vehicle1.txt"
    p = manchester_vehicle1.params()
    assert p.car_body.mass == _numbers(_row(path, "carbody mass"))[0]
    assert p.car_body.inertia == tuple(_numbers(_row(path, "carbody roll / pitch / yaw inertia"))[:3])
    assert p.bogie_frame.inertia == tuple(_numbers(_row(path, "bogie roll / pitch / yaw inertia"))[:3])
    assert p.wheelset.mass == _numbers(_row(path, "wheelset mass"))[0]
    k1 = _numbers(_row(path, "primary stiffness per axlebox x / y / z"))[:3]
    assert p.primary.stiffness == pytest.approx(tuple(v * 1e3 for v in k1), rel=1e-12)
    k2 = _numbers(_row(path, "secondary stiffness per side x / y / z"))[:3]
    assert p.secondary.stiffness == pytest.approx(tuple(v * 1e3 for v in k2), rel=1e-12)
    assert p.secondary.anti_roll_stiffness == _numbers(_row(path, "anti-roll bar stiffness"))[0] * 1e3
    assert p.wheelbase == pytest.approx(2 * _numbers(_row(path, "semi-wheelbase"))[0], rel=1e-12)
    assert p.bogie_centre_distance == pytest.approx(2 * _numbers(_row(path, "semi bogie-centre distance"))[0])


def test_every_field_has_a_source_and_a_unit():
    # STYLE: "each field with unit and source"
    for p in (btype_guangzhou.params(), manchester_vehicle1.params()):
        leaves = ["wheelbase", "bogie_centre_distance", "wheel_radius", "contact_semi_spacing", "body_length"]
        for group, cls in (("car_body", BodyParams), ("bogie_frame", BodyParams), ("wheelset", BodyParams),
                           ("primary", PrimarySuspensionParams), ("secondary", SecondarySuspensionParams)):
            for f in dataclasses.fields(cls):
                assert f.metadata.get("unit"), f"{cls.__name__}.{f.name} has no unit"
                unused = f.name == "yaw_damper_semi_spacing" and p.secondary.yaw_damping == 0
                if group == "secondary" and unused:
                    continue
                leaves.append(f"{group}.{f.name}")
        for path in leaves:
            assert p.source(path), path


def test_by_name_and_load_cases():
    assert by_name("btype_guangzhou").load_case == "AW2"
    assert by_name("btype_guangzhou", "AW3").car_body.mass == 43_080.0
    assert by_name("manchester_vehicle1").load_case_names == ("nominal",)


# --- bad input -----------------------------------------------------------------------------------
def test_unknown_parameter_set_suggests_a_name():
    with pytest.raises(ValueError, match="did you mean 'btype_guangzhou'"):
        by_name("btype_guangzou")


def test_unknown_load_case_lists_known_ones():
    with pytest.raises(ValueError, match="unknown load case 'AW4'.*empty, AW2, AW3"):
        btype_guangzhou.params("AW4")
    with pytest.raises(ValueError, match="unknown load case 'AW2'.*nominal"):
        manchester_vehicle1.params().with_load_case("AW2")


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        (dict(mass=-5.0, inertia=(1, 1, 1), cog_height=1.0), "mass must be > 0 [kg], got -5.0"),
        (dict(mass=math.nan, inertia=(1, 1, 1), cog_height=1.0), "mass must be finite [kg], got nan"),
        (dict(mass=1.0, inertia=(1, 1), cog_height=1.0), "inertia must have 3 entries"),
        (dict(mass=1.0, inertia=(1, 0, 1), cog_height=1.0), "inertia Iyy must be > 0"),
        (dict(mass=1.0, inertia=(1, 1, 1), cog_height=0.0), "cog_height must be > 0 [m]"),
    ],
)
def test_body_params_reject_bad_values(kwargs, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        BodyParams(**kwargs)


def test_suspension_params_reject_bad_values():
    with pytest.raises(ValueError, match=r"primary stiffness kz must be > 0 \[N/m\], got -1.0"):
        PrimarySuspensionParams(stiffness=(1e6, 1e6, -1.0), damping=(0, 0, 0), lateral_semi_spacing=1.0)
    with pytest.raises(ValueError, match="primary damping cx must be >= 0"):
        PrimarySuspensionParams(stiffness=(1e6, 1e6, 1e6), damping=(-1, 0, 0), lateral_semi_spacing=1.0)
    good = dataclasses.asdict(btype_guangzhou.SECONDARY)
    with pytest.raises(ValueError, match=r"secondary anti_roll_stiffness must be >= 0 \[N m/rad\]"):
        SecondarySuspensionParams(**{**good, "anti_roll_stiffness": -2.0})
    with pytest.raises(ValueError, match=r"secondary stiffness ky must be finite \[N/m\], got nan"):
        SecondarySuspensionParams(**{**good, "stiffness": (1e5, math.nan, 1e5)})


def test_vehicle_params_reject_inconsistent_geometry():
    p = btype_guangzhou.params()
    with pytest.raises(ValueError, match="bogie_centre_distance must exceed the wheelbase"):
        dataclasses.replace(p, bogie_centre_distance=2.0)
    with pytest.raises(ValueError, match=r"wheel_radius must be > 0 \[m\]"):
        dataclasses.replace(p, wheel_radius=0.0)
    with pytest.raises(ValueError, match="wheelset cog_height must equal wheel_radius"):
        dataclasses.replace(p, wheel_radius=0.43)
    with pytest.raises(ValueError, match="CoG heights must rise"):
        dataclasses.replace(p, bogie_frame=dataclasses.replace(p.bogie_frame, cog_height=2.5))
    with pytest.raises(ValueError, match="no source recorded for 'nonsense'"):
        p.source("nonsense")
    assert isinstance(p, VehicleParams)
