"""post_run (cosim.post.report): files written, summary consistent with the module functions, errors."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from cosim.errors import RunLogError
from cosim.post import post_run, wear
from cosim.scenario import Scenario
from tests.helpers import synthetic_run

# a short curve (tangent 0, transition 5 m, curve 25 m) that a 30,000-step synthetic log (29 m) covers
SCENARIO = Scenario.from_dict(
    {
        "name": "report_test",
        "track": {"tangent_length": 0.0, "transition_length": 5.0, "curve_length": 25.0, "radius": 300.0},
    }
)


@pytest.fixture(scope="module")
def posted(tmp_path_factory):
    root = tmp_path_factory.mktemp("report")
    run = synthetic_run(root / "run.h5", n_steps=30000, scenario=SCENARIO, ripple=0.05)
    summary = post_run(run, root / "out")
    return run, root / "out", summary


def test_writes_summary_figures_and_tables(posted):
    _, out, summary = posted
    for name in (
        "summary.json",
        "table_growth.csv",
        "table_wear_left.csv",
        "table_wear_right.csv",
        "table_wear_spectrum.csv",
        "table_superharmonic.csv",
        "table_superharmonic.md",
        "figures/growth.png",
        "figures/wear.png",
    ):
        assert (out / name).is_file(), name
    assert json.loads((out / "summary.json").read_text()) == summary


def test_summary_matches_the_module_functions(posted):
    run, out, summary = posted
    left = wear(run, rail="left")
    assert summary["wear"]["rails"]["left"]["rail"] == "inner"  # left-hand curve (DESIGN Sec. 4)
    assert summary["wear"]["rails"]["left"]["mean_depth_per_vehicle_m"] == pytest.approx(
        float(np.mean(left.depth)), rel=1e-12
    )
    growth = summary["growth"]["general"]
    # Eq. (36): lambda = v / f of the primary frequency
    assert growth["wavelength_m"] == pytest.approx(
        summary["speed_m_s"] / growth["primary_frequency_hz"], rel=1e-12
    )
    rows = list(csv.DictReader(open(out / "table_growth.csv")))
    g = np.array([float(r["g_c_general"]) for r in rows])
    f = np.array([float(r["frequency_hz"]) for r in rows])
    assert f[0] == 10.0 and f[-1] == 1000.0  # the paper's G_c range
    assert f[np.argmax(g)] == growth["primary_frequency_hz"]
    row = summary["superharmonic"]["rows"][0]
    assert row["support_spacing_m"] == SCENARIO.track.sleeper_spacing
    assert row["passing_frequency_hz"] == pytest.approx(SCENARIO.operation.speed / 0.6, rel=1e-12)


def test_post_run_of_an_incomplete_log_raises(tmp_path, posted):
    run, _, _ = posted
    import shutil

    import h5py

    bad = tmp_path / "bad.h5"
    shutil.copy(run, bad)
    with h5py.File(bad, "r+") as f:
        f.attrs["complete"] = False
    with pytest.raises(RunLogError, match="not complete"):
        post_run(bad, tmp_path / "out")
    assert not (tmp_path / "out" / "summary.json").exists()


def test_sensitivity_study_writes_fig3_and_its_table(tmp_path):
    from cosim.post.gc_equations import ContactParams, HarmonicTrackParams, growth_frequency_form
    from cosim.post.report import sensitivity_study

    contact = ContactParams(
        normal_force=70e3,
        semi_axis_a=6.2e-3,
        semi_axis_b=4.9e-3,
        penetration=85e-6,
        creepage_ratio=0.6,
        friction=0.35,
        c22=4.04,
        shear_modulus=8.0e10,
        rolling_radius=0.42,
    )
    rows = sensitivity_study(
        contact, tmp_path, radii=(200.0, 1000.0), stiffnesses=(40e6,), spacings=(0.6, 0.8)
    )
    assert (tmp_path / "figures" / "sensitivity.png").is_file()
    assert (tmp_path / "table_sensitivity.csv").read_text().count("\n") == 1 + 2 + 1 + 2
    # each row is the maximum of the direct Eq. (33) evaluation
    track = HarmonicTrackParams.from_section(sleeper_spacing=0.8)
    g = growth_frequency_form(np.arange(10.0, 1001.0), contact, track)
    assert rows["sleeper_spacing"][1]["max_growth"] == pytest.approx(float(np.max(g)), rel=1e-12)
