"""The superharmonic table built from the coupled wheelset-track modes (issue 12): selection, the
harmonic matching against hand-computed values, the file formats and `cosim modes`' output."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import pytest

from cosim.cli import main
from cosim.post.superharmonic_table import select_modes, superharmonic_from_modes
from quantities import ParameterError
from vehicle_models.coupled_modes import CoupledModeRow

ROOT = Path(__file__).resolve().parents[2]
FIELD = ROOT / "scenarios" / "field_shipan.toml"
SPEED = 60.0 / 3.6  # [m/s] the field site, paper Sec. 6
SPACING = 0.625  # [m]  f_p = 26.666... Hz


def _row(f, wheelset, lateral=0.0, vertical=0.0, torsional=0.0, label="x"):
    rest = 1.0 - wheelset
    total = lateral + vertical + torsional or 1.0
    kinetic = {"wheelset": wheelset}
    for side in ("left", "right"):
        kinetic[f"{side} lateral"] = 0.5 * rest * lateral / total
        kinetic[f"{side} vertical"] = 0.5 * rest * vertical / total
        kinetic[f"{side} torsional"] = 0.5 * rest * torsional / total
    return CoupledModeRow(f, label, kinetic, {}, {})


ROWS = (
    _row(16.0, 1.0, label="wheelset lateral on primary"),
    _row(40.0, 0.95, label="wheelset roll on track"),  # exactly 1.5 f_p: the tie goes to n = 1
    _row(80.86, 1.0, label="wheelset bending"),
    _row(99.9, 0.0, lateral=1.0, label="both rails lateral"),
    _row(101.0, 0.0, lateral=1.0, label="both rails lateral"),
    _row(102.3, 0.0, torsional=0.95, lateral=0.05, label="left rail (inner) rocking"),
    _row(132.4, 0.4, torsional=1.0, label="wheelset bending"),
    _row(163.4, 0.05, vertical=1.0, label="both rails vertical"),
    _row(170.0, 0.0, vertical=1.0, label="both rails vertical"),
)


def test_harmonics_of_the_selected_modes_by_hand():
    """f_p = (60/3.6) / 0.625 = 26.667 Hz. By hand, n = nearest integer to f / f_p (>= 1; ties down):
    16.0 -> 0.6 -> 1 (26.67 Hz, +10.67 Hz); 40.0 -> 1.5 -> 1 (26.67, -13.33); 80.86 -> 3.03 -> 3
    (80.00, -0.86 Hz, -1.06 %); 99.9 -> 3.75 -> 4 (106.67); 102.3 -> 3.84 -> 4; 132.4 -> 4.97 -> 5
    (133.33, +0.93); 163.4 -> 6.13 -> 6 (160.00, -3.40 Hz, -2.08 %). Listed: the 4 modes with
    T_ws >= 0.1 and the first mode of each rail family (lateral 99.9, rocking 102.3, vertical 163.4),
    not the 101.0 and 170.0 Hz band members."""
    table = superharmonic_from_modes({"flexible": ROWS}, SPEED, SPACING)
    assert table.passing_frequency == pytest.approx(26.6666667, rel=1e-8)
    got = [(r.frequency, r.role, r.order) for r in table.rows]
    assert got == [
        (16.0, "wheelset", 1), (40.0, "wheelset", 1), (80.86, "wheelset", 3),
        (99.9, "rail lateral cut-on", 4), (102.3, "rail rocking cut-on", 4), (132.4, "wheelset", 5),
        (163.4, "rail vertical cut-on", 6),
    ]
    by_f = {r.frequency: r for r in table.rows}
    assert by_f[80.86].harmonic_frequency == pytest.approx(80.0, rel=1e-12)
    assert by_f[80.86].mismatch == pytest.approx(-0.86, rel=1e-9)
    assert by_f[80.86].mismatch_percent == pytest.approx(-100 * 0.86 / 80.86, rel=1e-9)
    assert by_f[40.0].mismatch == pytest.approx(80.0 / 3.0 - 40.0, rel=1e-12)
    assert by_f[163.4].mismatch == pytest.approx(-3.4, rel=1e-9)
    assert by_f[132.4].harmonic_frequency == pytest.approx(400.0 / 3.0, rel=1e-12)
    assert all(r.model == "flexible" for r in table.rows)


def test_selection_options():
    assert len(select_modes(ROWS, all_modes=True)) == len(ROWS)
    only_ws = select_modes(ROWS, rail_cut_on=False)
    assert [r.frequency for r, _ in only_ws] == [16.0, 40.0, 80.86, 132.4]
    strict = select_modes(ROWS, min_wheelset_share=0.5, rail_cut_on=False)
    assert [r.frequency for r, _ in strict] == [16.0, 40.0, 80.86]
    with pytest.raises(ParameterError, match="min_wheelset_share"):
        select_modes(ROWS, min_wheelset_share=1.5)
    with pytest.raises(ParameterError, match="speed"):
        superharmonic_from_modes(ROWS, -1.0, SPACING)


def test_csv_and_markdown():
    table = superharmonic_from_modes(ROWS, SPEED, SPACING)
    rows = list(csv.DictReader(io.StringIO(table.to_csv())))
    assert len(rows) == 7 and rows[2]["harmonic_order"] == "3"
    assert float(rows[2]["harmonic_frequency_hz"]) == pytest.approx(80.0, rel=1e-6)
    text = table.to_markdown(measured=(80.0, 160.0))
    assert "| 80.86 |" in text and "80 Hz" in text and "26.67 Hz" in text
    line_163 = next(line for line in text.splitlines() if "| 163.40 |" in line)
    assert line_163.rstrip().endswith("160 Hz |")


def test_modes_command_writes_the_superharmonic_table(tmp_path):
    """`cosim modes` writes superharmonic_modes.csv/.md: the rigid wheelset's bounce on the track of
    the field site (40-70 Hz) is matched to n = 2 (53.3 Hz: round(f / 26.67) for 40 < f < 66.7)."""
    out = tmp_path / "modes"
    status = main(["modes", str(FIELD), "--wheelset", "rigid", "--f-max", "120", "--n-bays", "8",
                   "--contact-point", "axis", "--out", str(out)])
    assert status == 0
    rows = list(csv.DictReader((out / "superharmonic_modes.csv").open()))
    bounce = [r for r in rows if r["type"] == "wheelset vertical on track"]
    assert len(bounce) == 1 and bounce[0]["harmonic_order"] == "2"
    f = float(bounce[0]["frequency_hz"])
    assert float(bounce[0]["mismatch_hz"]) == pytest.approx(2 * 26.6666667 - f, abs=1e-4)
    assert "n v/d_f" in (out / "superharmonic_modes.md").read_text()
