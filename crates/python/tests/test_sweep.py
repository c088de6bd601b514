"""multipoint.sweep in-process (rayon) and through executors: concurrent.futures and a
local Ray cluster (ray.init(num_cpus=2), loopback only). Results are compared bit for bit:
a sample depends on its index alone, so every executor must give the in-process rows."""

import csv
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import multipoint as mp
from conftest import EXAMPLES, ROBOTS, cli_binary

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


def test_in_process_rows_equal_the_cli_csv_bit_for_bit(scenario, local, tmp_path):
    # The CLI's samples.csv writes numbers in their shortest round-trip form, so each cell
    # must parse back to the very bits Python got; an empty cell is NaN.
    out = subprocess.run([cli_binary(), "sweep", SCENARIO, "--grid", GRID, "--out", tmp_path],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    with open(tmp_path / "samples.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == local.dtype.names
    assert len(rows) - 1 == len(local) == 40  # 5 x 4 grid points x 2 draws
    assert list(local["index"]) == list(range(40))
    for c, name in enumerate(local.dtype.names):
        column = local[name]
        cells = [r[c] for r in rows[1:]]
        if column.dtype.kind == "f":
            parsed = np.array([float(x) if x else np.nan for x in cells])
            assert np.array_equal(parsed.view(np.uint64), column.view(np.uint64)), name
        elif column.dtype.kind == "b":
            assert cells == ["true" if v else "false" for v in column], name
        elif column.dtype.kind == "i":
            assert [int(x) for x in cells] == list(column), name
        else:
            assert cells == list(column), name
    # The moved post is chosen in some samples and not in others, so the text column is
    # compared both full and empty.
    assert 0 < (local["chosen_points"] != "").sum() < 40


def test_pandas_frame_and_dict_grid(scenario, local):
    import pandas as pd  # pinned in requirements.txt

    frame = mp.sweep(scenario, GRID)  # pandas imports, so a DataFrame by default
    assert isinstance(frame, pd.DataFrame) and tuple(frame.columns) == local.dtype.names
    same_bits(frame.to_records(index=False), local)
    # A dict's number sequences are sampled exactly: 0.1 + 0.2 is not 0.3.
    values = [0.1 + 0.2, -0.7, 1e-17]
    rows = mp.sweep(scenario, {"iiwa_joint_4": values, "iiwa_joint_1": "0:0.5:2"}, frame=False)
    assert len(rows) == 6
    assert np.array_equal(rows["iiwa_joint_4"].view(np.uint64),
                          np.repeat(np.array(values), 2).view(np.uint64))
    assert list(rows["iiwa_joint_1"]) == [0.0, 0.5] * 3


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
def ray_cluster():
    # Loopback only: without this Ray binds the node to the machine's external address.
    os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"
    os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
    import ray  # pinned in requirements.txt: a missing install fails, it does not skip

    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    yield ray
    ray.shutdown()


@pytest.fixture
def ray_pool(ray_cluster):
    from ray.util.multiprocessing import Pool

    # A killed actor is restarted and its task retried by Ray itself. Each test has its
    # own pool: its two actors hold the cluster's two CPUs until it is terminated.
    pool = Pool(2, ray_remote_args={"max_restarts": 2, "max_task_retries": 2})
    yield pool
    pool.terminate()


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


def test_the_ray_example_on_a_cluster_address(scenario, ray_cluster, tmp_path):
    # examples/python/ray_sweep.py as a user runs it: another driver process joins the
    # cluster this module started, by its address, and sweeps there.
    address = ray_cluster.get_runtime_context().gcs_address
    out = tmp_path / "rows.npy"
    run = subprocess.run([sys.executable, str(EXAMPLES / "ray_sweep.py"), "--address", address,
                          "--n", "3", "--draws", "2", "--out", out],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    assert "18 samples:" in run.stdout
    grid = "iiwa_joint_1=-1:1:3 iiwa_joint_2=-0.3:1.4:3 obstacle.post.y=-0.05~0.05 samples=2 seed=1"
    same_bits(np.load(out), mp.sweep(scenario, grid, frame=False))
