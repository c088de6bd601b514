"""Per-call cost and overhead of the Python bindings next to Pinocchio's, in one run.

    python crates/python/bench/overhead.py [--calls 20000] [--repeats 15] [--pinbench PATH]

Same URDF (robots/iiwa14.urdf, the chain iiwa_link_0 -> iiwa_link_ee is the whole robot),
the same 64 seeded random configurations cycled, each call timed from Python:

- `chain.jacobian(q, "iiwa_link_ee")` against `pin.computeFrameJacobian(model, data, q,
  frame, LOCAL_WORLD_ALIGNED)`: forward kinematics and the tip Jacobian, a new 6 x 7 array;
- `chain.rnea / crba / aba` against `pin.rnea / crba / aba`;
- `Controller.step(q, qdot)` on iiwa14_elbow (contact and elbow point) and
  iiwa14_obstacle (the elbow point chosen from the distance to a post), which Pinocchio
  has no counterpart of.

Each figure is the median over `repeats` of the mean over `calls` calls, less the cost of
the same Python loop without the call (printed). "native" is the same work with no Python
in between: for ours the bindings' Rust-side timing loops (`_native_jacobian_time`,
`_native_step_time`), for Pinocchio `pinbench`'s C++ timing (../shared/tools/
pinocchio-bench: computeJointJacobians + updateFramePlacements + getFrameJacobian, which is
the work of computeFrameJacobian plus the frame placements) when it is there. overhead =
from Python - native.
"""

import argparse
import json
import os
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

import multipoint as mp

REPO = Path(__file__).resolve().parents[3]
URDF = REPO / "robots" / "iiwa14.urdf"


def per_call(f, args, calls, repeats):
    """Median over repeats of the mean time of `calls` calls f(*args[i % len(args)]) [s]."""
    n = len(args)
    runs = []
    for _ in range(repeats):
        t = time.perf_counter()
        for i in range(calls):
            f(*args[i % n])
        runs.append((time.perf_counter() - t) / calls)
    return statistics.median(runs)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--calls", type=int, default=20000)
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--pinbench", default=os.path.expanduser("~/.cache/pinocchio-bench/pinbench"))
    args = parser.parse_args()
    calls, repeats = args.calls, args.repeats

    chain = mp.Robot.from_urdf(URDF).chain("iiwa_link_0", "iiwa_link_ee")
    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    fid = model.getFrameId("iiwa_link_ee")
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    rng = np.random.default_rng(64)
    qs = [rng.uniform(-2.0, 2.0, 7) for _ in range(64)]
    vs = [rng.normal(size=7) for _ in range(64)]
    states = list(zip(qs, vs, vs))

    loop = per_call(lambda *a: None, states, calls, repeats)
    rows = []

    def row(what, ours, theirs, ours_native=None, theirs_native=None):
        rows.append((what, ours - loop, None if theirs is None else theirs - loop, ours_native, theirs_native))

    lwa = pin.LOCAL_WORLD_ALIGNED
    ours = per_call(lambda q, v, a: chain.jacobian(q, "iiwa_link_ee"), states, calls, repeats)
    theirs = per_call(lambda q, v, a: pin.computeFrameJacobian(model, data, q, fid, lwa), states, calls, repeats)
    native = chain._native_jacobian_time(np.array(qs), "iiwa_link_ee", (0.0, 0.0, 0.0), calls * 5)
    pinbench = None
    if os.path.exists(args.pinbench):
        out = subprocess.run([args.pinbench, str(URDF), "iiwa_link_ee"], capture_output=True, text=True, check=True)
        pinbench = json.loads(out.stdout.strip().splitlines()[-1])
    row("fk + tip jacobian", ours, theirs, native, pinbench and pinbench["fk_jacobian_ns"] * 1e-9)
    g = np.array([0.0, 0.0, -9.81])
    row("rnea", per_call(lambda q, v, a: chain.rnea(q, v, a, g), states, calls, repeats),
        per_call(lambda q, v, a: pin.rnea(model, data, q, v, a), states, calls, repeats),
        None, pinbench and pinbench["rnea_ns"] * 1e-9)
    row("crba", per_call(lambda q, v, a: chain.crba(q), states, calls, repeats),
        per_call(lambda q, v, a: pin.crba(model, data, q), states, calls, repeats),
        None, pinbench and pinbench["crba_ns"] * 1e-9)
    row("aba", per_call(lambda q, v, a: chain.aba(q, v, a, g), states, calls, repeats),
        per_call(lambda q, v, a: pin.aba(model, data, q, v, a), states, calls, repeats),
        None, pinbench and pinbench["aba_ns"] * 1e-9)

    for name in ("iiwa14_elbow", "iiwa14_obstacle"):
        scenario = mp.Scenario.load(REPO / "robots" / "scenarios" / f"{name}.toml")
        ctl = scenario.controller()
        # States near the scenario's, so that the obstacle point stays chosen as in a loop.
        near = [(scenario.q + rng.normal(scale=0.01, size=7), rng.normal(scale=0.1, size=7)) for _ in range(64)]
        step_calls = max(calls // 10, 100)
        t = per_call(lambda q, v: ctl.step(q, v), near, step_calls, repeats)
        native = ctl._native_step_time(np.array([s[0] for s in near]), np.array([s[1] for s in near]),
                                       scenario.q, step_calls)
        rows.append((f"Controller.step, {name}", t - loop, None, native, None))

    load = os.getloadavg()[0]
    print(f"multipoint {mp.__version__} ({Path(mp.__file__).name}), Pinocchio {pin.__version__}, numpy {np.__version__}; "
          f"{calls} calls x {repeats} repeats; empty Python loop {loop * 1e9:.0f} ns per call (subtracted); "
          f"1-min load average {load:.2f} on {os.cpu_count()} cores")
    print("| what (iiwa14, 7 joints) | multipoint from Python | native | overhead | Pinocchio from Python | native | overhead | overhead ratio |")
    print("|---|---|---|---|---|---|---|---|")
    ns = lambda x: "-" if x is None else f"{x * 1e9:.0f} ns"
    jacobian_overhead = None
    for what, ours, theirs, on, tn in rows:
        oo = None if on is None else ours - on
        to = None if (tn is None or theirs is None) else theirs - tn
        if what.startswith("fk + tip jacobian"):
            jacobian_overhead = to
        # A step has no Pinocchio counterpart: its overhead is set against the Jacobian's.
        ref = to if theirs is not None else jacobian_overhead
        ratio = "-" if oo is None or ref is None else f"{oo / ref:.2f}" + ("" if theirs is not None else " (vs computeFrameJacobian's)")
        print(f"| {what} | {ns(ours)} | {ns(on)} | {ns(oo)} | {ns(theirs)} | {ns(tn)} | {ns(to)} | {ratio} |")


if __name__ == "__main__":
    main()
