#!/usr/bin/env python3
"""The sweep's 2-thread speed-up, against what this machine gives two independent processes.

On a shared VM one busy vCPU may run faster than two busy ones (the host's boost, or two
vCPUs on one physical core), so "2 threads against 1" mixes the sweep's scaling with the
machine's. This alternates, in rounds:
  a. `per_sample_calls run1 N` (Sweep::run on 1 thread),
  b. `per_sample_calls run2 N` (Sweep::run on 2 threads),
  c. two `per_sample_calls run1 N` processes at once (no shared state: the machine's own
     ceiling for two workers),
each less the same command at N = 0 (loading, the grid), and prints per round the sweep's
speed-up a/b, the machine's 2a/c and their ratio (1.0: the sweep scales as well as two
independent processes do), with the medians.

    cargo build --release -p multipoint-sweep --example per_sample_calls
    python3 crates/sweep/bench/scaling.py target/release/examples/per_sample_calls [N] [ROUNDS]
"""

import statistics
import subprocess
import sys
import time


def timed(binary, runs):
    start = time.perf_counter()
    procs = [subprocess.Popen([binary, *r], stdout=subprocess.DEVNULL) for r in runs]
    for p in procs:
        if p.wait() != 0:
            sys.exit(f"{binary} {' '.join(p.args[1:])} failed")
    return time.perf_counter() - start


def main():
    binary = sys.argv[1]
    n = sys.argv[2] if len(sys.argv) > 2 else "40"
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 12
    one, two, pair = [["run1", n]], [["run2", n]], [["run1", n], ["run1", n]]
    zero = lambda runs: min(timed(binary, [[r[0], "0"] for r in runs]) for _ in range(3))
    z1, z2, zp = zero(one), zero(two), zero(pair)
    sweep, machine, ratio = [], [], []
    for _ in range(rounds):
        a = timed(binary, one) - z1
        b = timed(binary, two) - z2
        c = timed(binary, pair) - zp
        sweep.append(a / b)
        machine.append(2 * a / c)
        ratio.append(sweep[-1] / machine[-1])
        print(f"1 thread {a:.3f} s, 2 threads {b:.3f} s: {sweep[-1]:.2f}x; "
              f"two processes {c:.3f} s: machine {machine[-1]:.2f}x; sweep/machine {ratio[-1]:.2f}")
    md = statistics.median
    print(f"median: sweep {md(sweep):.2f}x, machine {md(machine):.2f}x, sweep/machine {md(ratio):.2f}")


if __name__ == "__main__":
    main()
