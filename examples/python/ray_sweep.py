"""A sweep of robots/scenarios/iiwa14_obstacle.toml on a Ray cluster: the shoulder joints
on a grid, the post moved at random, chunks of samples shipped to the cluster's workers
(each gets the pickled scenario and the grid's text), the rows back in index order.

    python examples/python/ray_sweep.py --address ray://HEAD:10001 [--n 21] [--draws 4]
    python examples/python/ray_sweep.py --local     # a local two-CPU cluster
    python examples/python/ray_sweep.py --address 127.0.0.1:6379 --out rows.npy   # the rows saved

A worker lost mid-sweep is restarted by Ray (max_restarts) and its chunk retried; a chunk
that still fails comes back as rows whose `failure` says so.
"""

import argparse
import os
from pathlib import Path

import numpy as np

import multipoint as mp

SCENARIO = Path(__file__).resolve().parents[2] / "robots" / "scenarios" / "iiwa14_obstacle.toml"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--address", help="the cluster's address (ray.init(address=...))")
    where.add_argument("--local", action="store_true", help="start a local cluster on this machine")
    parser.add_argument("--n", type=int, default=21, help="grid points per joint")
    parser.add_argument("--draws", type=int, default=4, help="random post positions per grid point")
    parser.add_argument("--out", help="save the rows (a numpy record array) to this .npy file")
    args = parser.parse_args(argv)
    if args.local:
        os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")  # loopback only
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    import ray
    from ray.util.multiprocessing import Pool

    if args.local:
        ray.init(num_cpus=2, include_dashboard=False)
    else:
        ray.init(address=args.address)
    scenario = mp.Scenario.load(SCENARIO)
    grid = (f"iiwa_joint_1=-1:1:{args.n} iiwa_joint_2=-0.3:1.4:{args.n} "
            f"obstacle.post.y=-0.05~0.05 samples={args.draws} seed=1")
    with Pool(ray_remote_args={"max_restarts": 2, "max_task_retries": 2}) as pool:
        rows = mp.sweep(scenario, grid, map=pool.map, frame=False)
    print(f"{len(rows)} samples: {rows['realizable'].sum()} realizable, {rows['stable'].sum()} stable, "
          f"{(rows['failure'] != '').sum()} with a failure reason")
    if args.out:
        np.save(args.out, rows)
    ray.shutdown()
    return rows


if __name__ == "__main__":
    main()
