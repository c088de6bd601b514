"""The call loops bench/instructions.sh counts under callgrind: `python calls.py WHAT N`
makes N calls of WHAT from Python, on robots/iiwa14.urdf (the chain iiwa_link_0 ->
iiwa_link_ee is the whole robot) and its scenarios, after the same setup for every WHAT.

    jacobian       chain.jacobian(q, "iiwa_link_ee")
    pin_jacobian   pin.computeFrameJacobian(model, data, q, frame, LOCAL_WORLD_ALIGNED)
    crba           chain.crba(q)             pin_crba   pin.crba(model, data, q)
    step_elbow     Controller.step(q, qdot).tau on iiwa14_elbow (contact and elbow point)
    step_obstacle  Controller.step(q, qdot).tau on iiwa14_obstacle (the point chosen near a post)
    native_jacobian, native_step_elbow, native_step_obstacle
                   the same work N times in Rust, no Python in between (the bindings'
                   `_native_jacobian_time`, `_native_step_time`)
"""

import sys
from pathlib import Path

import numpy as np
import pinocchio as pin

import multipoint as mp

REPO = Path(__file__).resolve().parents[3]
what, n = sys.argv[1], int(sys.argv[2])
urdf = str(REPO / "robots" / "iiwa14.urdf")
chain = mp.Robot.from_urdf(urdf).chain("iiwa_link_0", "iiwa_link_ee")
model = pin.buildModelFromUrdf(urdf)
data = model.createData()
fid = model.getFrameId("iiwa_link_ee")
lwa = pin.LOCAL_WORLD_ALIGNED
elbow = mp.Scenario.load(REPO / "robots/scenarios/iiwa14_elbow.toml").controller()
obstacle = mp.Scenario.load(REPO / "robots/scenarios/iiwa14_obstacle.toml").controller()
q = np.array([0.0, 0.6, 0.0, -1.3, 0.0, 0.9, 0.0]) + 0.01  # near the scenarios' q
qdot = np.full(7, 0.05)
WHATS = ["jacobian", "pin_jacobian", "crba", "pin_crba", "step_elbow", "step_obstacle",
         "native_jacobian", "native_step_elbow", "native_step_obstacle"]
if what == "jacobian":
    for _ in range(n):
        chain.jacobian(q, "iiwa_link_ee")
elif what == "pin_jacobian":
    for _ in range(n):
        pin.computeFrameJacobian(model, data, q, fid, lwa)
elif what == "crba":
    for _ in range(n):
        chain.crba(q)
elif what == "pin_crba":
    for _ in range(n):
        pin.crba(model, data, q)
elif what == "step_elbow":
    for _ in range(n):
        elbow.step(q, qdot).tau
elif what == "step_obstacle":
    for _ in range(n):
        obstacle.step(q, qdot).tau
elif what == "native_jacobian":
    chain._native_jacobian_time(q[None, :], "iiwa_link_ee", (0.0, 0.0, 0.0), n)
elif what == "native_step_elbow":
    elbow._native_step_time(q[None, :], qdot[None, :], elbow.q_d, n)
elif what == "native_step_obstacle":
    obstacle._native_step_time(q[None, :], qdot[None, :], obstacle.q_d, n)
else:
    raise SystemExit(f"unknown {what!r}: one of {', '.join(WHATS)}")
