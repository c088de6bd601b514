"""How realizable the 7-joint target is across elbow positions: robots/scenarios/
iiwa14_elbow.toml (6 contact rows and 1 elbow row on 7 joints) solved over a grid of the
two shoulder angles (iiwa_joint_1, iiwa_joint_2: together they place the elbow on a
sphere about the shoulder) by `multipoint.sweep`, then plotted.

    pip install './crates/python[examples]'   # the module, matplotlib and mujoco, pinned
    python examples/python/sweep.py [--n 25] [--workers 2] [--out sweep.png]

By default the sweep runs in this process on one thread per core (rayon, the GIL
released). With --workers N the samples go out in chunks to a spawn process pool
(`map=pool.map`; each task gets the pickled scenario and the grid's text): the rows are
the same bit for bit, since a sample depends on its index alone. A cluster is the same
call with Ray's pool: examples/python/ray_sweep.py.

Each sample is one solve with the closed-chain evaluation: `realizable` (the paper's
model meets the target exactly: rank 7), `bounded`, `stable` with the smallest eigenvalue
of sym(K_theta) (the stability margin), and how far the closed chain's true compliance is
from the target, ||C_true - C*||_F / ||C*||_F (the paper's model meets C* while the closed
chain does not: README "What the paper's model gets wrong"). Both panels colour that
distance.
"""

import argparse
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from contextlib import nullcontext
from pathlib import Path

import numpy as np

import multipoint as mp

SCENARIO = Path(__file__).resolve().parents[2] / "robots" / "scenarios" / "iiwa14_elbow.toml"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=25, help="grid points per angle")
    parser.add_argument("--out", default="sweep.png")
    parser.add_argument("--workers", type=int, default=None,
                        help="a spawn process pool of this many workers (default: in-process)")
    args = parser.parse_args(argv)
    scenario = mp.Scenario.load(SCENARIO)
    q1s = np.linspace(-1.0, 1.0, args.n)
    q2s = np.linspace(-0.3, 1.4, args.n)
    grid = {"iiwa_joint_1": q1s, "iiwa_joint_2": q2s}  # the last axis varies fastest
    pool = (ProcessPoolExecutor(args.workers, mp_context=multiprocessing.get_context("spawn"))
            if args.workers else nullcontext())
    with pool:
        rows = mp.sweep(scenario, grid, map=pool.map if args.workers else None, frame=False)
    shape = (args.n, args.n)
    realizable = rows["realizable"].reshape(shape)
    error = rows["compliance_error"].reshape(shape)  # NaN where unbounded
    margin = rows["min_eigenvalue"].reshape(shape)
    # Where the elbow is at each sample (the other joints as in the scenario).
    chain = scenario.chain
    joints = scenario.joint_names
    elbow = np.array([chain.fk(np.array([r[j] for j in joints]), "iiwa_link_4")[:3, 3]
                      for r in rows]).reshape(*shape, 3)
    print(f"{realizable.sum()} of {realizable.size} configurations realizable, "
          f"{rows['bounded'].sum()} bounded, {rows['stable'].sum()} stable; "
          f"smallest eigenvalue of sym(K_theta) from {np.nanmin(margin):.3g} to {np.nanmax(margin):.3g} N m/rad; "
          f"||C_true - C*|| / ||C*|| from {np.nanmin(error):.3f} to {np.nanmax(error):.3f}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.8))
    label = "||C_true - C*|| / ||C*||"
    im = a.pcolormesh(q2s, q1s, error, shading="nearest", cmap="viridis")
    fig.colorbar(im, ax=a, label=label)
    bad = ~realizable
    a.scatter(np.broadcast_to(q2s, shape)[bad], np.broadcast_to(q1s[:, None], shape)[bad],
              marker="x", color="red", label="not realizable")
    a.set(xlabel="iiwa_joint_2 [rad]", ylabel="iiwa_joint_1 [rad]", title="over the joint grid")
    if bad.any():
        a.legend(loc="lower right")
    sc = b.scatter(elbow[..., 0].ravel(), elbow[..., 1].ravel(), c=error.ravel(), cmap="viridis", s=18)
    b.scatter(elbow[..., 0][bad], elbow[..., 1][bad], marker="x", color="red")
    fig.colorbar(sc, ax=b, label=label)
    b.set(xlabel="elbow x [m]", ylabel="elbow y [m]", title="at the elbow's position (base frame, from above)",
          aspect="equal")
    fig.suptitle(f"iiwa14_elbow: how far the closed chain is from the target "
                 f"({realizable.sum()} of {realizable.size} configurations realizable in the paper's model)")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")
    return rows


if __name__ == "__main__":
    main()
