"""HDF5 run log: write/read round-trip, units, atomic finalisation and every reader error."""
from __future__ import annotations

import math

import h5py
import numpy as np
import pytest

from cosim import schema
from cosim.errors import RunLogError
from cosim.log import CONTACTS, RunLogWriter, inspect, open_run
from cosim.scenario import Scenario
from tests.helpers import synthetic_run

SCENARIO = Scenario(name="log_test")


def full_row(step: int, value: float = 1.0) -> dict:
    """One row with every required dataset under its full path; time = step * 1e-3 s."""
    row = {"time": step * 1e-3, "vehicle/s": step * 0.01, "vehicle/speed": 10.0}
    for path, spec in schema.all_datasets():
        if path not in row:
            row[path] = np.full(spec.trailing_shape, value)
    return row


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    path = tmp_path_factory.mktemp("log") / "run.h5"
    return synthetic_run(path, n_steps=2500, scenario=SCENARIO, buffer_rows=1000)


# -- round trip -----------------------------------------------------------------------------------------


def test_every_schema_dataset_is_written_with_its_units_and_description(synthetic):
    with h5py.File(synthetic, "r") as f:
        for path, spec in schema.all_datasets():
            dataset = f[path]
            assert dataset.shape == (2500, *spec.trailing_shape)  # rows appended by synthetic_run
            assert dataset.attrs["units"] == spec.units  # cosim.schema
            assert dataset.attrs["description"] == spec.description
        for key in schema.ROOT_ATTRIBUTES:
            assert key in f.attrs
        assert f.attrs["schema_version"] == schema.SCHEMA_VERSION
        assert bool(f.attrs["complete"]) is True


def test_reader_returns_the_written_values(synthetic):
    with open_run(synthetic) as run:
        assert run.n_steps == 2500
        # Time axis: 7e-5 s steps (the scenario's solver.time_step, log_every 1).
        np.testing.assert_allclose(np.diff(run.time), 7e-5, rtol=1e-9)
        tread = run.contact(2, "left")
        # synthetic_run's default wheel load 70 kN on the tread, flange point out of contact.
        np.testing.assert_array_equal(tread["normal_force"][:, 0], 70e3)
        np.testing.assert_array_equal(tread["normal_force"][:, 1], 0.0)
        assert tread["creepage"].shape == (2500, schema.N_POINTS, 3)
        assert run.scenario == SCENARIO  # the resolved TOML in the file parses back to the scenario
        assert run.metadata["random_seed"] == SCENARIO.track.irregularity_seed
        assert run.units("contact/ws1_left/creepage") == "1, 1, 1/m"
        assert set(run.wheelset(4)) == {d.name for d in schema.WHEELSET_DATASETS}
        # Wheelset 1 is 7.45 m ahead of the car-body centre (synthetic_run geometry).
        np.testing.assert_allclose(run.wheelset(1)["s"] - run.vehicle()["s"], 7.45, rtol=1e-12)


def test_synthetic_contact_is_internally_consistent(synthetic):
    with open_run(synthetic) as run:
        c = run.contact(1, "right")
        mu, speed = SCENARIO.operation.friction, SCENARIO.operation.speed
        n, a, b = c["normal_force"][:, 0], c["semi_axis_a"][:, 0], c["semi_axis_b"][:, 0]
        force = np.hypot(c["creep_force"][:, 0, 0], c["creep_force"][:, 0, 1])
        creep = c["creepage"][:, 0]
        np.testing.assert_allclose(c["contact_area"][:, 0], np.pi * a * b, rtol=1e-12)  # area = pi a b
        assert np.all(force <= mu * n * (1 + 1e-12))  # Coulomb bound |F| <= mu N
        power = -(c["creep_force"][:, 0, 0] * creep[:, 0] + c["creep_force"][:, 0, 1] * creep[:, 1]) * speed
        np.testing.assert_allclose(c["friction_power"][:, 0], power, rtol=1e-12)
        assert np.all(power > 0)  # creep forces oppose the creepages: power is dissipated
        # Hertz for a 70 kN wheel load on a 0.42 m wheel / 0.3 m crown: semi-axes of a few mm
        # (Johnson 1985 Sec. 4.2 scale); the bounds are the physically plausible band, not a fit.
        assert 3e-3 < a[0] < 9e-3 and 3e-3 < b[0] < 9e-3


def test_full_path_and_stacked_rows_give_the_same_file(tmp_path):
    stacked_row = {"time": 0.0, "vehicle/s": 0.0, "vehicle/speed": 10.0}
    for spec in schema.WHEELSET_DATASETS:
        stacked_row[f"vehicle/*/{spec.name}"] = np.arange(4.0)
    for spec in schema.CONTACT_DATASETS:
        stacked_row[f"contact/*/{spec.name}"] = np.arange(8.0).reshape(8, *([1] * len(spec.trailing_shape)))
    with RunLogWriter(tmp_path / "a.h5", {"scenario": SCENARIO}) as w:
        w.append(stacked_row)
        w.append({**stacked_row, "time": 1e-3})
    with open_run(tmp_path / "a.h5") as run:
        for k, (wheelset, side) in enumerate(CONTACTS):
            # Stacked rows are in CONTACTS order: value k belongs to wheel k.
            np.testing.assert_array_equal(run.contact(wheelset, side)["creep_force"], float(k))
        np.testing.assert_array_equal(run.wheelset(3)["yaw"], 2.0)


def test_rows_across_several_flushes_and_a_low_hint_keep_order_and_length(tmp_path):
    path = tmp_path / "run.h5"
    with RunLogWriter(path, {"scenario": SCENARIO}, n_steps_hint=10, buffer_rows=7) as w:
        for step in range(53):
            w.append(full_row(step, value=float(step)))
    with open_run(path) as run:
        assert run.n_steps == 53  # appended rows, not the hint, not a multiple of the buffer
        np.testing.assert_allclose(run.time, np.arange(53) * 1e-3, rtol=0, atol=1e-15)
        np.testing.assert_array_equal(run.contact(4, "right")["slip_fraction"][:, 1], np.arange(53.0))


def test_extra_datasets_and_series_carry_units(tmp_path):
    path = tmp_path / "run.h5"
    with RunLogWriter(path, {"scenario": SCENARIO, "note": "extras"}) as w:
        w.add_series("track/rail_displacement", (8,), "m", "vertical rail displacement under each wheel")
        w.add_dataset("track/modal_frequencies", np.array([100.0, 190.0]), "Hz", "rail natural frequencies")
        for step in range(3):
            w.append({**full_row(step), "track/rail_displacement": np.full(8, -1e-4)})
    with open_run(path) as run:
        assert run.extras() == ["track/modal_frequencies", "track/rail_displacement"]
        assert run.units("track/modal_frequencies") == "Hz"
        np.testing.assert_array_equal(run["track/rail_displacement"], -1e-4)
        assert run.metadata["note"] == "extras"


# -- writer errors and atomic finalisation ---------------------------------------------------------


def test_exception_inside_the_block_leaves_no_file(tmp_path):
    path = tmp_path / "run.h5"
    with pytest.raises(ZeroDivisionError):
        with RunLogWriter(path, {"scenario": SCENARIO}, buffer_rows=4) as w:
            for step in range(10):
                w.append(full_row(step))
            raise ZeroDivisionError("stand-in for a failure inside the run loop")
    assert not path.exists()
    assert not path.with_name("run.h5.partial").exists()


def test_keep_partial_keeps_only_the_partial_name_and_the_reader_says_so(tmp_path):
    path = tmp_path / "run.h5"
    with pytest.raises(RuntimeError, match="solver diverged"):
        with RunLogWriter(path, {"scenario": SCENARIO}, buffer_rows=4, keep_partial=True) as w:
            for step in range(10):
                w.append(full_row(step))
            raise RuntimeError("solver diverged")
    assert not path.exists()
    partial = path.with_name("run.h5.partial")
    with h5py.File(partial, "r") as f:
        assert bool(f.attrs["complete"]) is False
    message = r"run log not found: .*run.h5 \(an unfinished run.h5.partial exists"
    with pytest.raises(RunLogError, match=message):
        open_run(path)


def test_a_new_writer_removes_a_stale_final_file(tmp_path):
    path = synthetic_run(tmp_path / "run.h5", n_steps=10, scenario=SCENARIO)
    with pytest.raises(KeyboardInterrupt):
        with RunLogWriter(path, {"scenario": SCENARIO}):
            raise KeyboardInterrupt
    assert not path.exists()  # the earlier result does not stand in for the failed run


def test_row_missing_a_dataset_fails_naming_it_and_leaves_no_file(tmp_path):
    path = tmp_path / "run.h5"
    row = full_row(0)
    del row["contact/ws3_right/friction_power"]
    message = r"dataset 'contact/ws3_right/friction_power' has no value .* step 0"
    with pytest.raises(RunLogError, match=message):
        with RunLogWriter(path, {"scenario": SCENARIO}) as w:
            w.append(row)
    assert not path.exists() and not path.with_name("run.h5.partial").exists()


def test_nan_value_fails_at_flush_naming_dataset_and_time(tmp_path):
    message = r"'vehicle/ws2/yaw' has no value \(or NaN\) at step 3 \(t=0.003 s\)"
    with pytest.raises(RunLogError, match=message):
        with RunLogWriter(tmp_path / "run.h5", {"scenario": SCENARIO}, buffer_rows=5) as w:
            for step in range(6):
                w.append({**full_row(step), "vehicle/ws2/yaw": math.nan if step == 3 else 0.0})


def test_unknown_dataset_in_a_row_is_named_with_a_suggestion(tmp_path):
    with pytest.raises(RunLogError, match=r"unknown dataset 'contact/ws1_left/normal_forse'; did you mean "
                                          r"'contact/ws1_left/normal_force'"):
        with RunLogWriter(tmp_path / "run.h5", {"scenario": SCENARIO}) as w:
            w.append({**full_row(0), "contact/ws1_left/normal_forse": 1.0})


def test_wrong_shape_is_named(tmp_path):
    with pytest.raises(RunLogError, match=r"bad value for 'contact/ws1_left/creepage' at step 0"):
        with RunLogWriter(tmp_path / "run.h5", {"scenario": SCENARIO}) as w:
            w.append({**full_row(0), "contact/ws1_left/creepage": np.zeros(5)})


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"metadata": {}}, r"needs 'scenario'"),
    ({"metadata": {"scenario": SCENARIO, "complete": True}}, r"'complete' is set by the writer"),
    ({"metadata": {"scenario": SCENARIO}, "compression": "zstd"}, r"compression must be one of"),
    ({"metadata": {"scenario": SCENARIO}, "buffer_rows": 0}, r"buffer_rows must be an integer >= 1"),
    ({"metadata": {"scenario": SCENARIO, "array": np.zeros(3)}}, r"metadata 'array' must be a string"),
])
def test_bad_writer_arguments(tmp_path, kwargs, message):
    # RunLogError for bad metadata; a bad setting (compression, buffer_rows) is a quantities.ParameterError;
    # both are ValueErrors
    with pytest.raises(ValueError, match=message):
        RunLogWriter(tmp_path / "run.h5", **kwargs)
    assert not (tmp_path / "run.h5.partial").exists()


def test_empty_log_is_refused(tmp_path):
    with pytest.raises(RunLogError, match=r"no rows were logged"):
        with RunLogWriter(tmp_path / "run.h5", {"scenario": SCENARIO}):
            pass
    assert not (tmp_path / "run.h5").exists()


def test_interfaces_argument_order_is_accepted(tmp_path):
    # helper_interfaces.md writes RunLogWriter(path, n_steps_hint, metadata).
    with RunLogWriter(tmp_path / "run.h5", 5, {"scenario": SCENARIO}) as w:
        w.append(full_row(0))
    assert open_run(tmp_path / "run.h5").n_steps == 1


# -- reader errors ---------------------------------------------------------------------------------------


def test_corrupt_file_is_named(tmp_path):
    path = tmp_path / "run.h5"
    path.write_bytes(b"\x89HDF garbage" * 100)
    with pytest.raises(RunLogError, match=r"run.h5: not a readable HDF5 run log"):
        open_run(path)


def test_missing_file(tmp_path):
    with pytest.raises(RunLogError, match=r"run log not found: .*absent.h5$"):
        open_run(tmp_path / "absent.h5")


def _tampered(tmp_path, change):
    path = synthetic_run(tmp_path / "run.h5", n_steps=20, scenario=SCENARIO)
    with h5py.File(path, "r+") as f:
        change(f)
    return path


def test_schema_version_mismatch_names_both_versions(tmp_path):
    path = _tampered(tmp_path, lambda f: f.attrs.__setitem__("schema_version", 99))
    message = rf"schema version 99, this code reads version {schema.SCHEMA_VERSION}"
    with pytest.raises(RunLogError, match=message):
        open_run(path)


def test_missing_dataset_is_named(tmp_path):
    path = _tampered(tmp_path, lambda f: f.__delitem__("contact/ws3_left/semi_axis_b"))
    with pytest.raises(RunLogError, match=r"required dataset 'contact/ws3_left/semi_axis_b' is missing"):
        open_run(path)


def test_missing_units_are_named(tmp_path):
    path = _tampered(tmp_path, lambda f: f["vehicle/ws1/roll"].attrs.__delitem__("units"))
    with pytest.raises(RunLogError, match=r"dataset 'vehicle/ws1/roll' has no units attribute"):
        open_run(path)


def test_wrong_units_are_named(tmp_path):
    path = _tampered(tmp_path, lambda f: f["contact/ws1_left/normal_force"].attrs.__setitem__("units", "kN"))
    message = r"'contact/ws1_left/normal_force' has units 'kN', the schema says 'N'"
    with pytest.raises(RunLogError, match=message):
        open_run(path)


def test_incomplete_flag_is_refused(tmp_path):
    path = _tampered(tmp_path, lambda f: f.attrs.__setitem__("complete", False))
    with pytest.raises(RunLogError, match=r"the run is not complete"):
        open_run(path)


def test_missing_root_attribute_is_named(tmp_path):
    path = _tampered(tmp_path, lambda f: f.attrs.__delitem__("git_commit"))
    with pytest.raises(RunLogError, match=r"root attribute 'git_commit' is missing"):
        open_run(path)


# -- summary ---------------------------------------------------------------------------------------------


def test_inspect_summarises_duration_and_contact_forces(synthetic):
    text = inspect(synthetic)
    assert "log_test" in text and "steps            2500" in text
    # 2500 steps of 7e-5 s: the last step is at 0.17493 s; the mean tread load 70 kN (synthetic input).
    assert "duration 0.1749 s" in text
    assert "ws4_right tread     70.00   70.00   70.00" in text
