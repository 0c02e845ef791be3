"""Superharmonic table (cosim.post.superharmonic_table, paper Table 2) in CSV and Markdown."""

from __future__ import annotations

import csv
import io
import math

import pytest

from cosim.post.superharmonic_table import PAPER_TABLE2, superharmonic

SPEED = 50.0 / 3.6  # [m/s] Table 2's 50 km/h


def paper_table():
    rows = PAPER_TABLE2
    return superharmonic(
        SPEED,
        [r.support_spacing for r in rows],
        [r.natural_frequency for r in rows],
        [r.corrugation_frequency for r in rows],
    )


def test_table2_harmonic_orders_from_the_printed_natural_frequencies():
    table = paper_table()
    # n = round(f_n / (v/d_f)): 200/27.78 = 7.2, 190/23.15 = 8.2, 172/19.84 = 8.67, 168/17.36 = 9.68.
    # The paper prints 7, 8, 8, 10 (196 = 7 x 28, 192 = 8 x 24, 160 = 8 x 20, 170 = 10 x 17): its 0.7 m row
    # picks 8 although 9 x 19.84 = 178.6 Hz is nearer to 172 Hz (reported, not adjusted).
    assert [r.harmonic_order for r in table.rows] == [7, 8, 9, 10]
    assert table.rows[0].sleeper_passing_frequency == pytest.approx(SPEED / 0.5, rel=1e-12)
    assert table.rows[0].harmonic_frequency == pytest.approx(7 * SPEED / 0.5, rel=1e-12)


def test_csv_has_one_row_per_spacing_with_unit_columns():
    text = paper_table().to_csv()
    rows = list(csv.DictReader(io.StringIO(text)))
    assert len(rows) == 4
    assert float(rows[3]["support_spacing_m"]) == 0.8
    assert float(rows[3]["corrugation_frequency_hz"]) == 168.0  # Table 2, printed
    assert int(rows[2]["harmonic_order"]) == 9


def test_markdown_has_the_paper_columns(tmp_path):
    table = paper_table()
    md = table.to_markdown()
    assert md.splitlines()[0].startswith("| Support spacing [m] | Vehicle passing excitation [Hz]")
    assert "| 0.5 | 27.8 | 7 | 194.4 | 200.0 | 208.0 |" in md
    path = tmp_path / "t.csv"
    table.to_csv(path)
    assert path.read_text() == table.to_csv()


def test_missing_corrugation_frequency_is_nan():
    table = superharmonic(SPEED, [0.6], [190.0])
    assert math.isnan(table.rows[0].corrugation_frequency)
    assert "| - |" in table.to_markdown()


def test_bad_input_raises():
    with pytest.raises(ValueError, match=r"sleeper_spacing must be > 0 \[m\]"):
        superharmonic(SPEED, [0.0], [190.0])
    with pytest.raises(ValueError, match="same length"):
        superharmonic(SPEED, [0.5, 0.6], [190.0])
