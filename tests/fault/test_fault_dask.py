"""Distributed sweeps for real (issue 13): a small sweep on a `dask.distributed.LocalCluster` with two
workers gives the same results as the local process pool. Needs the [dask] extra (`make test`
installs it)."""
from __future__ import annotations

import sys
import types
from pathlib import Path

import h5py
import numpy as np
import pytest

from cosim.cli import main
from cosim.files import read_sweep_index
from tests.fault.test_fault_outdir import assert_consistent
from tests.helpers import synthetic_run

distributed = pytest.importorskip("dask.distributed")
ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "scenarios" / "smoke.toml"


def sweep_file(tmp_path: Path, extra: str = "") -> Path:
    path = tmp_path / "sweep.toml"
    path.write_text(f'[sweep]\nbase = "{SMOKE}"\nname = "d"\n[sweep.set]\n{extra}\n'
                    f'[sweep.grid]\n"track.radius" = [300.0, 400.0]\n"operation.friction" = [0.3, 0.35]\n')
    return path


def datasets(run_h5: Path) -> dict[str, np.ndarray]:
    found = {}
    with h5py.File(run_h5, "r") as f:
        f.visititems(lambda name, obj: found.__setitem__(name, obj[...])
                     if isinstance(obj, h5py.Dataset) and not name.startswith("params/wall_time") else None)
    return found


def same_results(a: Path, b: Path) -> None:
    index_a, index_b = read_sweep_index(a / "sweep.json"), read_sweep_index(b / "sweep.json")
    names = [r["name"] for r in index_a["results"]]
    assert names == [r["name"] for r in index_b["results"]] and len(names) == 4
    assert all(r["status"] == "ok" for r in index_a["results"] + index_b["results"])
    for name in names:
        assert_consistent(a / name)
        assert_consistent(b / name)
        da, db = datasets(a / name / "run.h5"), datasets(b / name / "run.h5")
        assert da.keys() == db.keys()
        for key in da:  # bit-identical: the same inputs, the same deterministic computation
            np.testing.assert_array_equal(da[key], db[key], err_msg=f"{name}/{key}")


@pytest.fixture
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as local:
        yield local


def test_a_sweep_on_a_local_dask_cluster_matches_the_local_pool(tmp_path, monkeypatch, cluster):
    """Stand-in simulation (workers are threads of this process, so the stand-in reaches them)."""
    module = types.ModuleType("cosim.simulation")
    module.run = lambda scenario, out, **kw: synthetic_run(out, n_steps=30, scenario=scenario)
    monkeypatch.setitem(sys.modules, "cosim.simulation", module)
    sweep = sweep_file(tmp_path)
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "dask"), "--no-post",
                 "--scheduler", cluster.scheduler_address]) == 0
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "pool"), "--no-post", "--workers", "2"]) == 0
    same_results(tmp_path / "dask", tmp_path / "pool")


@pytest.mark.slow
def test_a_real_sweep_on_a_local_dask_cluster_matches_the_local_pool(tmp_path, cluster):
    """The real simulation, 0.3 m of travel per point (plus the settling phase)."""
    sweep = sweep_file(tmp_path, '"solver.distance" = 0.3')
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "dask"), "--no-post",
                 "--scheduler", cluster.scheduler_address]) == 0
    assert main(["sweep", str(sweep), "--out", str(tmp_path / "pool"), "--no-post", "--workers", "2"]) == 0
    same_results(tmp_path / "dask", tmp_path / "pool")
