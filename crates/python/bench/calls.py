"""The call loops bench/instructions.sh counts under callgrind: `python calls.py WHAT N
[ROBOT]` makes N calls of WHAT from Python, after the same setup for every WHAT (and for
N = 0: the setup alone). ROBOT is `iiwa14` (default: robots/iiwa14.urdf, the chain
iiwa_link_0 -> iiwa_link_ee is the whole robot, and its scenarios) or `panda`
(example-robot-data's Panda, the chain panda_link0 -> panda_link8 carrying the hand and
both fingers; the URDF from $EXAMPLE_ROBOT_DATA, a `share` directory holding
example-robot-data, else the corpus stage's venv; Pinocchio's model has the two finger
joints too, at 0). The Jacobian is the tip link's origin's, LOCAL_WORLD_ALIGNED.

    jacobian       chain.jacobian(q, tip)
    pin_jacobian   pin.computeFrameJacobian(model, data, q, frame, LOCAL_WORLD_ALIGNED)
    crba           chain.crba(q)             pin_crba   pin.crba(model, data, q)
    step_elbow     Controller.step(q, qdot).tau on iiwa14_elbow (contact and elbow point)
    step_obstacle  Controller.step(q, qdot).tau on iiwa14_obstacle (the point chosen near a post)
    empty          the loop with an empty body (`pass`)
    native_jacobian, native_step_elbow, native_step_obstacle
                   the same work N times in Rust, no Python in between (the bindings'
                   `_native_jacobian_time`, `_native_step_time`)
"""

import glob
import os
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

import multipoint as mp

REPO = Path(__file__).resolve().parents[3]


def panda_urdf():
    """example-robot-data's panda.urdf: under $EXAMPLE_ROBOT_DATA, else the corpus venv's."""
    shares = [os.environ["EXAMPLE_ROBOT_DATA"]] if "EXAMPLE_ROBOT_DATA" in os.environ else sorted(glob.glob(
        os.path.expanduser("~/.cache/multipoint-corpus/venv-*/lib/python3*/site-packages/cmeel.prefix/share")))
    for share in shares:
        urdf = Path(share) / "example-robot-data/robots/panda_description/urdf/panda.urdf"
        if urdf.is_file():
            return urdf
    raise SystemExit("panda: example-robot-data not found (set EXAMPLE_ROBOT_DATA to its share directory)")


def main():
    """The setup and the loop, in a function: its names are locals, as in a control loop."""
    what, n = sys.argv[1], int(sys.argv[2])
    robot = sys.argv[3] if len(sys.argv) > 3 else "iiwa14"
    if robot == "iiwa14":
        urdf, base, tip = REPO / "robots" / "iiwa14.urdf", "iiwa_link_0", "iiwa_link_ee"
    elif robot == "panda":
        urdf, base, tip = panda_urdf(), "panda_link0", "panda_link8"
    else:
        raise SystemExit(f"unknown robot {robot!r}: iiwa14 or panda")
    chain = mp.Robot.from_urdf(urdf).chain(base, tip)
    model = pin.buildModelFromUrdf(str(urdf))
    data = model.createData()
    fid = model.getFrameId(tip)
    lwa = pin.LOCAL_WORLD_ALIGNED
    elbow = mp.Scenario.load(REPO / "robots/scenarios/iiwa14_elbow.toml").controller()
    obstacle = mp.Scenario.load(REPO / "robots/scenarios/iiwa14_obstacle.toml").controller()
    q = np.array([0.0, 0.6, 0.0, -1.3, 0.0, 0.9, 0.0]) + 0.01  # near the scenarios' q
    q_pin = np.concatenate([q, np.zeros(model.nq - 7)])  # the Panda's fingers at 0
    qdot = np.full(7, 0.05)
    WHATS = ["empty", "jacobian", "pin_jacobian", "crba", "pin_crba", "step_elbow", "step_obstacle",
             "native_jacobian", "native_step_elbow", "native_step_obstacle"]
    if what == "empty":
        for _ in range(n):
            pass
    elif what == "jacobian":
        for _ in range(n):
            chain.jacobian(q, tip)
    elif what == "pin_jacobian":
        for _ in range(n):
            pin.computeFrameJacobian(model, data, q_pin, fid, lwa)
    elif what == "crba":
        for _ in range(n):
            chain.crba(q)
    elif what == "pin_crba":
        for _ in range(n):
            pin.crba(model, data, q_pin)
    elif what == "step_elbow":
        for _ in range(n):
            elbow.step(q, qdot).tau
    elif what == "step_obstacle":
        for _ in range(n):
            obstacle.step(q, qdot).tau
    elif what == "native_jacobian":
        chain._native_jacobian_time(q[None, :], tip, (0.0, 0.0, 0.0), n)
    elif what == "native_step_elbow":
        elbow._native_step_time(q[None, :], qdot[None, :], elbow.q_d, n)
    elif what == "native_step_obstacle":
        obstacle._native_step_time(q[None, :], qdot[None, :], obstacle.q_d, n)
    else:
        raise SystemExit(f"unknown {what!r}: one of {', '.join(WHATS)}")


if __name__ == "__main__":
    main()
