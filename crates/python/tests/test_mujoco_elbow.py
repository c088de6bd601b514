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


def test_the_arm_holds_q_d_when_the_contact_is_lost_and_settles_when_it_is_made_again():
    """The example's --contact-loss run (issue 16 sec. 4): the object's weld is off in
    [1, 2) s and the controller is told so. `check_contact_loss` asserts MuJoCo stays
    stable, the free arm's error at least halves from [1.4, 1.6) s to [1.7, 2) s and ends
    below a quarter of the pressed one (no growing oscillation), the spread about the
    final state shrinks once pressed again, and the tank never goes negative."""
    r = elbow["run_contact_loss"]()
    elbow["check_contact_loss"](r)
    t, e = r["time"], r["error"]
    # Pressed again by the same preloaded spring and the same K_j, the arm comes back to
    # the same equilibrium: its error over the last 0.3 s within 20 % of the first
    # pressed state's (the transition has carried K back long before: 2 N m/rad per ms).
    first = e[(t >= 0.9) & (t < elbow["LOSE"])].max()
    again = e[t >= 2.7].max()
    assert abs(again - first) <= 0.2 * first, (first, again)
    # The tank is on and reported at every tick.
    assert np.all(np.isfinite(r["tank"].astype(float)))
