"""How realizable the 7-joint target is across elbow positions: robots/scenarios/
iiwa14_elbow.toml (6 contact rows and 1 elbow row on 7 joints) solved over a grid of the
two shoulder angles (iiwa_joint_1, iiwa_joint_2: together they place the elbow on a
sphere about the shoulder), the rows of the grid mapped over a process pool (each task gets
the pickled controller), then plotted.

    pip install './crates/python[examples]'   # the module, matplotlib and mujoco, pinned
    python examples/python/sweep.py [--n 25] [--out sweep.png]

Each cell is one controller tick with the closed-chain evaluation on: `realizable` (the
paper's model meets the target exactly: rank 7), `bounded`, the largest joint stiffness it
takes, and how far the closed chain's true compliance is from the target,
||C_true - C*||_F / ||C*||_F (the paper's model meets C* while the closed chain does not:
README "What the paper's model gets wrong"). Both panels colour that distance.
"""

import argparse
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

import multipoint as mp

SCENARIO = Path(__file__).resolve().parents[2] / "robots" / "scenarios" / "iiwa14_elbow.toml"


def solve_row(controller, q1, q2_values):
    """One row of the grid: the tick at each (q1, q2), the other joints as in the scenario."""
    controller.evaluate = True
    chain = controller.chain
    out = []
    for q2 in q2_values:
        q = controller.q_d.copy()
        q[0], q[1] = q1, q2
        cmd = controller.step(q, np.zeros(7), q)
        e = cmd.evaluation["compliance_error"]
        elbow = chain.fk(q, "iiwa_link_4")[:3, 3]
        k = np.abs(cmd.joint_stiffness).max()
        out.append((cmd.realizable, cmd.bounded, np.nan if e is None else e, k, elbow[0], elbow[1]))
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=25, help="grid points per angle")
    parser.add_argument("--out", default="sweep.png")
    parser.add_argument("--workers", type=int, default=None)
    args = parser.parse_args(argv)
    controller = mp.Scenario.load(SCENARIO).controller()
    q1s = np.linspace(-1.0, 1.0, args.n)
    q2s = np.linspace(-0.3, 1.4, args.n)
    # spawn: each worker starts a fresh interpreter and gets the controller by pickle.
    with ProcessPoolExecutor(args.workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        rows = list(pool.map(solve_row, [controller] * len(q1s), q1s, [q2s] * len(q1s)))
    grid = np.array(rows)  # n x n x (realizable, bounded, error, max |K_j|, elbow x, elbow y)
    realizable, bounded, error = grid[..., 0] > 0, grid[..., 1] > 0, grid[..., 2]
    stiffness = grid[..., 3]
    print(f"{realizable.sum()} of {realizable.size} configurations realizable, {bounded.sum()} bounded; "
          f"max |K_j| from {stiffness.min():.3g} to {stiffness.max():.3g} N m/rad; "
          f"||C_true - C*|| / ||C*|| from {np.nanmin(error):.3f} to {np.nanmax(error):.3f}")

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 4.8))
    label = "||C_true - C*|| / ||C*||"
    im = a.pcolormesh(q2s, q1s, error, shading="nearest", cmap="viridis")
    fig.colorbar(im, ax=a, label=label)
    bad = ~realizable
    a.scatter(np.broadcast_to(q2s, error.shape)[bad], np.broadcast_to(q1s[:, None], error.shape)[bad],
              marker="x", color="red", label="not realizable")
    a.set(xlabel="iiwa_joint_2 [rad]", ylabel="iiwa_joint_1 [rad]", title="over the joint grid")
    if bad.any():
        a.legend(loc="lower right")
    sc = b.scatter(grid[..., 4].ravel(), grid[..., 5].ravel(), c=error.ravel(), cmap="viridis", s=18)
    b.scatter(grid[..., 4][bad], grid[..., 5][bad], marker="x", color="red")
    fig.colorbar(sc, ax=b, label=label)
    b.set(xlabel="elbow x [m]", ylabel="elbow y [m]", title="at the elbow's position (base frame, from above)", aspect="equal")
    fig.suptitle(f"iiwa14_elbow: how far the closed chain is from the target "
                 f"({realizable.sum()} of {realizable.size} configurations realizable in the paper's model)")
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")
    return grid


if __name__ == "__main__":
    main()
