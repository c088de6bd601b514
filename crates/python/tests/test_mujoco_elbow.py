"""examples/python/mujoco_elbow.py: the controller at 1 kHz in MuJoCo keeps the elbow off
the post under the paper's method, and active stiffness lets it reach the post.

The assertions are the example's `check`, derived in its docstring: under the method the
elbow point's approach stays below 2 c F (the energy bound of a restrained closed chain
under a step force, c its true compliance toward the post), which the physics puts below
the gap; under active stiffness the elbow swivel is unrestrained and the run lasts twice
the time a damped mass needs to close the gap."""

import runpy

import numpy as np

from conftest import EXAMPLES

elbow = runpy.run_path(str(EXAMPLES / "mujoco_elbow.py"))


def test_the_method_keeps_the_elbow_off_the_post_and_active_stiffness_does_not():
    prediction = elbow["predictions"]()
    horizon = elbow["horizon_for"](prediction)
    results = {m: elbow["run"](m, horizon) for m in ("paper", "active-stiffness")}
    elbow["check"](results, prediction)
    # The run's own account: steady within the bound's half (the static approach c F) at
    # the end, once the push has settled; the contact came within the horizon.
    paper = results["paper"]
    assert paper["approach"][-1] <= prediction["paper_bound"]
    assert np.argmax(results["active-stiffness"]["gap"] <= 0.0) * elbow["DT"] <= horizon
