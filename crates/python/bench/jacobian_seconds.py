"""Seconds per call of `chain.jacobian(q, tip)` against Pinocchio's
`computeFrameJacobian(model, data, q, frame, LOCAL_WORLD_ALIGNED)` from Python, in one
process, alternated: each round times a batch of one then a batch of the other (the order
swapped every round), so both see the same load; the figure is the median over rounds,
less the same loop with an empty body. The robots and the configuration are calls.py's.

    python crates/python/bench/jacobian_seconds.py [--robot iiwa14|panda] [--calls 20000] [--rounds 21]

Seconds on a shared machine move with its load (printed: the 1-minute load average before
and after); instructions (bench/instructions.sh) are the figure to compare.
"""

import argparse
import os
import statistics
import time

import numpy as np
import pinocchio as pin

import multipoint as mp
from calls import REPO, panda_urdf


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", default="iiwa14", choices=["iiwa14", "panda"])
    parser.add_argument("--calls", type=int, default=20000)
    parser.add_argument("--rounds", type=int, default=21)
    args = parser.parse_args()
    if args.robot == "iiwa14":
        urdf, base, tip = REPO / "robots" / "iiwa14.urdf", "iiwa_link_0", "iiwa_link_ee"
    else:
        urdf, base, tip = panda_urdf(), "panda_link0", "panda_link8"
    chain = mp.Robot.from_urdf(urdf).chain(base, tip)
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    fid = model.getFrameId(tip)
    lwa = pin.LOCAL_WORLD_ALIGNED
    q = np.array([0.0, 0.6, 0.0, -1.3, 0.0, 0.9, 0.0]) + 0.01
    q_pin = np.concatenate([q, np.zeros(model.nq - 7)])
    n = args.calls

    def empty():
        t = time.perf_counter()
        for _ in range(n):
            pass
        return time.perf_counter() - t

    def ours():
        t = time.perf_counter()
        for _ in range(n):
            chain.jacobian(q, tip)
        return time.perf_counter() - t

    def theirs():
        t = time.perf_counter()
        for _ in range(n):
            pin.computeFrameJacobian(model, data, q_pin, fid, lwa)
        return time.perf_counter() - t

    for f in (ours, theirs, empty):  # warm up (first calls, caches), not counted
        f()
    load = os.getloadavg()[0]
    times = {"empty": [], "ours": [], "theirs": []}
    for r in range(args.rounds):
        order = [("ours", ours), ("theirs", theirs)]
        for name, f in (order if r % 2 == 0 else order[::-1]) + [("empty", empty)]:
            times[name].append(f() / n)
    loop = statistics.median(times["empty"])
    o = statistics.median(times["ours"]) - loop
    t = statistics.median(times["theirs"]) - loop
    ratios = [a / b for a, b in zip(times["ours"], times["theirs"])]
    print(f"{args.robot}: chain.jacobian {o * 1e9:.0f} ns, pin.computeFrameJacobian {t * 1e9:.0f} ns, "
          f"ratio {o / t:.3f} (per round, loop included: {min(ratios):.3f}-{max(ratios):.3f}); "
          f"empty loop {loop * 1e9:.0f} ns; {args.rounds} rounds x {n} calls; "
          f"1-min load {load:.2f} -> {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; "
          f"multipoint from {os.path.dirname(mp.__file__)}")


if __name__ == "__main__":
    main()
