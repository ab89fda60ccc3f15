"""Parallel evaluation gives the serial run, point for point: a local process pool and a Dask
LocalCluster."""

from __future__ import annotations

from pathlib import Path

import pytest
from opt_helpers import small_design

from inwheel.optimize.history import RunStore
from inwheel.optimize.runners import DaskExecutor, PoolExecutor, start_run


def _evals(path: Path) -> list[tuple[int, float, bytes, str]]:
    with RunStore.open(path, readonly=True) as st:
        return [(e.index, e.cost, e.u.tobytes(), e.status) for e in st.evaluations()]


@pytest.fixture(scope="module")
def serial_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    p = tmp_path_factory.mktemp("serial") / "serial.db"
    start_run(small_design(algorithm="de", budget=24, options={"popsize": 3}), p)
    return p


def test_pool_equals_serial(tmp_path: Path, serial_run: Path) -> None:
    ex = PoolExecutor(2)
    try:
        res = start_run(small_design(algorithm="de", budget=24, options={"popsize": 3}),
                        tmp_path / "pool.db", executor=ex)
    finally:
        ex.close()
    assert res.evaluations == 24
    assert _evals(tmp_path / "pool.db") == _evals(serial_run)


def test_dask_local_cluster_equals_serial(tmp_path: Path, serial_run: Path) -> None:
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        ex = DaskExecutor(client)
        res = start_run(small_design(algorithm="de", budget=24, options={"popsize": 3}),
                        tmp_path / "dask.db", executor=ex)
        ex.close()
        assert ex.name == "dask"
        # the --scheduler path: a scheduler address instead of a client
        ex2 = DaskExecutor(cluster.scheduler_address)
        try:
            start_run(small_design(algorithm="de", budget=24, options={"popsize": 3}),
                      tmp_path / "dask2.db", executor=ex2)
        finally:
            ex2.close()
    assert res.evaluations == 24
    assert _evals(tmp_path / "dask.db") == _evals(serial_run)
    assert _evals(tmp_path / "dask2.db") == _evals(serial_run)
    with RunStore.open(tmp_path / "dask.db", readonly=True) as st:
        assert st.sessions()[0].runner == "dask"
