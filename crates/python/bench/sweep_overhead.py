"""The Ray path's overhead per chunk of multipoint.sweep, measured (issue 19's "stated, with
a figure"), with the in-process figures beside it. Run it with the venv crates/python/run-tests
makes (it has the wheel and the pinned Ray):

    ~/.cache/multipoint-python/venv-*/bin/python crates/python/bench/sweep_overhead.py [--repeat 3]

What it times (the best of --repeat runs each, wall clock; robots/scenarios/iiwa14_obstacle.toml
over iiwa_joint_1 x iiwa_joint_2, 20 x 20 = 400 samples):

- in-process on 1 and 2 threads (rayon, the GIL released), and their ratio;
- a chunk's fixed cost where it runs, without any transport: `multipoint._sweep_chunk` of a
  one-sample chunk called in this process, which unpickles nothing but parses the scenario's
  grid and builds the sweep (the model is already loaded), plus the unpickling of the
  scenario alone (the URDF and meshes read again: what every chunk pays on a worker);
- through a local Ray cluster (`ray.init(num_cpus=2)`, loopback, `Pool(2)`) the same 400
  samples in 2, 8, 32 and 128 chunks. The wall time is about T/2 + m o / 2 on 2 workers for m
  chunks of overhead o each (T the samples' own work), so o is twice the slope of a
  least-squares line through (m, wall). It also times the round trip of a pool.map of one
  chunk of one sample (latency, not throughput).

It prints the load average before and after: the machine is shared, so compare figures from
one run only.
"""

import argparse
import os
import pickle
import time
from pathlib import Path

os.environ.setdefault("RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER", "0")  # loopback only
os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")

import numpy as np

import multipoint as mp

SCENARIO = Path(__file__).resolve().parents[3] / "robots" / "scenarios" / "iiwa14_obstacle.toml"
GRID = "iiwa_joint_1=-1:1:20 iiwa_joint_2=-0.3:1.4:20"
N = 400


def best(repeat, f):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return min(times)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)
    print(f"load average at start: {os.getloadavg()}")
    s = mp.Scenario.load(SCENARIO)
    one = best(args.repeat, lambda: mp.sweep(s, GRID, threads=1, frame=False))
    two = best(args.repeat, lambda: mp.sweep(s, GRID, threads=2, frame=False))
    print(f"in-process, {N} samples: 1 thread {one:.3f} s ({one / N * 1e6:.0f} us a sample), "
          f"2 threads {two:.3f} s, speedup {one / two:.2f}")
    task = (s, GRID, None, False, None, 1, 0, 1)
    chunk = best(args.repeat * 5, lambda: mp._sweep_chunk(task))
    blob = pickle.dumps(s)
    unpickle = best(args.repeat * 5, lambda: pickle.loads(blob))
    print(f"a chunk's fixed cost in-process (one sample, no transport): {chunk * 1e3:.2f} ms; "
          f"unpickling the scenario ({len(blob)} bytes): {unpickle * 1e3:.2f} ms")

    import ray
    from ray.util.multiprocessing import Pool

    t = time.perf_counter()
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    pool = Pool(2)
    mp.sweep(s, "iiwa_joint_1=0,1", map=pool.map, chunk_size=1, frame=False)  # start both workers
    print(f"ray.init and a first map: {time.perf_counter() - t:.1f} s")
    latency = best(args.repeat * 5, lambda: mp.sweep(s, "iiwa_joint_1=0", map=pool.map, frame=False))
    print(f"Ray round trip of one chunk of one sample: {latency * 1e3:.1f} ms")
    counts, walls = [], []
    for m in (2, 8, 32, 128):
        w = best(args.repeat, lambda: mp.sweep(s, GRID, map=pool.map, chunk_size=-(-N // m), frame=False))
        counts.append(m)
        walls.append(w)
        print(f"Ray Pool(2), {m:4d} chunks: {w:.3f} s")
    slope, intercept = np.polyfit(counts, walls, 1)
    print(f"least squares: wall = {intercept:.3f} s + {slope * 1e3:.2f} ms x chunks; "
          f"overhead per chunk on 2 workers o = 2 x slope = {2 * slope * 1e3:.1f} ms "
          f"(in-process 2 threads: {two:.3f} s)")
    pool.terminate()
    ray.shutdown()
    print(f"load average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
