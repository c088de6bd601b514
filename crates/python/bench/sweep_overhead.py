"""Rough figures for multipoint.sweep: in-process on 1 and 2 threads, and through a local
Ray Pool(2) at 1, 8 and 40 chunks (the per-chunk overhead from the difference). Prints the
load average: on a shared machine the ratios mean little. Run with the venv of run-tests."""
import os, time
os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"; os.environ["RAY_USAGE_STATS_ENABLED"] = "0"
import multipoint as mp, ray
from ray.util.multiprocessing import Pool
s = mp.Scenario.load(__import__("pathlib").Path(__file__).resolve().parents[3] / "robots/scenarios/iiwa14_obstacle.toml")
grid = "iiwa_joint_1=-1:1:20 iiwa_joint_2=-0.3:1.4:20"
t = time.perf_counter(); mp.sweep(s, grid, threads=1, frame=False); serial = time.perf_counter() - t
t = time.perf_counter(); mp.sweep(s, grid, threads=2, frame=False); two = time.perf_counter() - t
ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
pool = Pool(2)
mp.sweep(s, "iiwa_joint_1=0,1", map=pool.map, frame=False)  # warm the workers
for size in (400, 50, 10):
    t = time.perf_counter(); mp.sweep(s, grid, map=pool.map, chunk_size=size, frame=False); r = time.perf_counter() - t
    chunks = 400 // size
    print(f"chunk_size {size}: {chunks} chunks, {r:.3f} s; per chunk (2 workers) {(2*r - serial)/chunks*1e3:.1f} ms")
print(f"in-process 400 samples: 1 thread {serial:.3f} s, 2 threads {two:.3f} s, ratio {serial/two:.2f}; load {os.getloadavg()}")
ray.shutdown()
