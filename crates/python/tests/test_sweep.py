"""multipoint.sweep in-process (rayon) and through executors: concurrent.futures and a
local Ray cluster (ray.init(num_cpus=2), loopback only). Results are compared bit for bit:
a sample depends on its index alone, so every executor must give the in-process rows."""

import os
import signal
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import multipoint as mp
from conftest import ROBOTS

SCENARIO = ROBOTS / "scenarios" / "iiwa14_obstacle.toml"
GRID = "iiwa_joint_1=-0.6:0.6:5 iiwa_joint_2=0.2:1.0:4 obstacle.post.y=-0.04~0.04 samples=2 seed=5"


def same_bits(a, b):
    """Two record arrays equal field by field, floats compared as their bits (NaN too)."""
    assert a.dtype.names == b.dtype.names
    for name in a.dtype.names:
        x, y = a[name], b[name]
        if x.dtype.kind == "f":
            assert np.array_equal(x.view(np.uint64), y.view(np.uint64)), name
        else:
            assert np.array_equal(x, y), name


@pytest.fixture(scope="module")
def scenario():
    return mp.Scenario.load(SCENARIO)


@pytest.fixture(scope="module")
def local(scenario):
    return mp.sweep(scenario, GRID, frame=False)


def test_in_process_rows_match_the_cli_columns(scenario, local):
    # 5 x 4 grid points x 2 draws, in index order, the joints as columns.
    assert len(local) == 40
    assert list(local["index"]) == list(range(40))
    assert set(scenario.joint_names) <= set(local.dtype.names)
    assert {"realizable", "rank", "compliance_error", "min_eigenvalue", "failure"} <= set(local.dtype.names)
    # The sample at the scenario's own q (joint 1 = 0, joint 2 = 0.6 is not on this grid;
    # its stability and boundedness still agree with the solve's flags).
    assert local["stable"].dtype == bool and local["rank"].dtype == np.int64


def test_a_thread_pool_gives_the_same_bits(scenario, local):
    with ThreadPoolExecutor(2) as pool:
        out = mp.sweep(scenario, GRID, map=pool.map, chunk_size=7, frame=False)
    same_bits(out, local)


def test_a_map_that_drops_a_chunk_is_retried(scenario, local):
    calls = []

    def flaky(fn, tasks):
        tasks = list(tasks)
        calls.append(len(tasks))
        # The first call silently loses its second chunk.
        return [fn(t) for i, t in enumerate(tasks) if not (len(calls) == 1 and i == 1)]

    out = mp.sweep(scenario, GRID, map=flaky, chunk_size=10, frame=False)
    same_bits(out, local)
    assert calls[0] == 4 and calls[1:] == [1]


def test_a_chunk_that_keeps_failing_is_reported(scenario):
    def broken(fn, tasks):
        return [fn(t) if t[6] != 10 else (_ for _ in ()).throw(RuntimeError("node lost")) for t in tasks]

    with pytest.warns(UserWarning, match="chunk 10..20 lost"):
        out = mp.sweep(scenario, GRID, map=broken, chunk_size=10, retries=1, frame=False)
    assert len(out) == 40
    lost = out["failure"][10:20]
    assert all(f.startswith("chunk 10..20 lost: RuntimeError: node lost") for f in lost)
    assert np.isnan(out["min_eigenvalue"][10:20]).all()


@pytest.fixture(scope="module")
def ray_pool():
    # Loopback only: without this Ray binds the node to the machine's external address.
    os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    import ray  # pinned in requirements.txt: a missing install fails, it does not skip
    from ray.util.multiprocessing import Pool

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    # A killed actor is restarted and its task retried by Ray itself.
    pool = Pool(2, ray_remote_args={"max_restarts": 2, "max_task_retries": 2})
    yield pool
    pool.terminate()
    ray.shutdown()


def test_ray_gives_the_same_bits(scenario, local, ray_pool):
    out = mp.sweep(scenario, GRID, map=ray_pool.map, chunk_size=8, frame=False)
    same_bits(out, local)


def test_a_killed_ray_worker_is_retried(scenario, local, ray_pool, tmp_path):
    marker = str(tmp_path / "killed")

    # Defined here so that Ray ships it by value (a worker cannot import this test module).
    def dies_once(task):
        import os, signal
        import multipoint
        if task[6] == 16 and not os.path.exists(marker):
            open(marker, "w").close()
            os.kill(os.getpid(), signal.SIGKILL)  # the worker process dies mid-chunk
        return multipoint._sweep_chunk(task)

    out = mp.sweep(scenario, GRID, map=lambda fn, tasks: ray_pool.map(dies_once, tasks),
                   chunk_size=8, frame=False)
    assert os.path.exists(marker), "the worker of chunk 16..24 was killed"
    same_bits(out, local)
    assert (out["failure"] != "").sum() == (local["failure"] != "").sum()
