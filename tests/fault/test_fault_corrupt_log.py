"""Corrupt run logs (issue 13, item 6): every case is refused with a RunLogError naming the file and
what is wrong, and `cosim post` / `inspect` print one line. Each was read silently before (the int8
normal force gave G_c from 59 N instead of 46.7 kN)."""
from __future__ import annotations

import shutil

import h5py
import numpy as np
import pytest

from cosim.cli import main
from cosim.errors import RunLogError
from cosim.log import open_run
from tests.helpers import synthetic_run


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    return synthetic_run(tmp_path_factory.mktemp("log") / "run.h5", n_steps=200)


def _retype(f, name, dtype):
    data, attrs = f[name][...], dict(f[name].attrs)
    del f[name]
    f.create_dataset(name, data=data.astype(dtype)).attrs.update(attrs)


def _set_attr(name, value):
    return lambda f: f.attrs.__setitem__(name, value)


def _relabel(f):  # the stored scenario edited: the run was R = 300 m, the label now says 400 m
    text = f.attrs["scenario_toml"]
    text = text.decode() if isinstance(text, bytes) else text
    assert "radius = 300.0" in text
    f.attrs["scenario_toml"] = text.replace("radius = 300.0", "radius = 400.0")


def _poke(name, index, value):
    def tamper(f):
        f[name][index] = value
    return tamper


CASES = {
    "int8 normal force": (lambda f: _retype(f, "contact/ws1_left/normal_force", np.int8),
                          "has dtype int8, the schema says float64"),
    "complex time": (lambda f: _retype(f, "time", np.complex128), "has dtype complex128"),
    "float32 creepage": (lambda f: _retype(f, "contact/ws3_right/creepage", np.float32), "dtype float32"),
    "schema version True": (_set_attr("schema_version", True), "must be an integer, got bool"),
    "schema version 2.0": (_set_attr("schema_version", 2.0), "must be an integer, got float"),
    "schema version '2'": (_set_attr("schema_version", "2"), "must be an integer, got str"),
    "seed 1.5": (_set_attr("random_seed", 1.5), "'random_seed' must be a int, got float"),
    "complete 1": (_set_attr("complete", 1), "'complete' must be a bool, got int"),
    "relabelled scenario_toml": (_relabel, "edited after the run"),
    "edited package_version": (_set_attr("package_version", "9.9"), "edited after the run"),
    "time not increasing": (_poke("time", 5, 0.0), "'time' must hold at least one step, finite and "
                                                   "increasing"),
    "NaN time": (_poke("time", 7, np.nan), "finite and increasing"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_corrupt_log_is_refused_on_open(good, tmp_path, case):
    tamper, message = CASES[case]
    path = tmp_path / "run.h5"
    shutil.copyfile(good, path)
    with h5py.File(path, "r+") as f:
        tamper(f)
    with pytest.raises(RunLogError, match=message.replace("(", r"\(").replace(")", r"\)")):
        open_run(path).close()


@pytest.mark.parametrize("value, message", [(np.nan, "NaN or inf"), (np.inf, "NaN or inf"),
                                            (-5.0, "a negative value -5.0")])
def test_non_finite_or_negative_values_are_refused_when_read(good, tmp_path, value, message):
    path = tmp_path / "run.h5"
    shutil.copyfile(good, path)
    with h5py.File(path, "r+") as f:
        f["contact/ws2_right/normal_force"][17, 0] = value
    with open_run(path) as run:
        with pytest.raises(RunLogError, match=f"ws2_right/normal_force has {message} at step 17"):
            run.contact(2, "right")


def test_post_and_inspect_of_a_corrupt_log_are_one_line(good, tmp_path, capsys):
    path = tmp_path / "run.h5"
    shutil.copyfile(good, path)
    with h5py.File(path, "r+") as f:
        _retype(f, "contact/ws1_left/normal_force", np.int8)
    for argv in (["post", str(path)], ["inspect", str(path)]):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and "dtype int8" in err[0]
    assert not (tmp_path / "summary.json").exists()  # nothing post-processed from it
