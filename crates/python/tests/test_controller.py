"""`Controller.step` against the Rust `control::step` (through `multipoint step --states`,
which runs one Rust controller over the same sequence of states), a controller built from
Python arguments against the scenario's, and the controller's own properties.

Equalities are exact: the same Rust code on the same inputs (see test_solve.py)."""

import json

import numpy as np
import pytest

import multipoint as mp
from conftest import ROBOTS, SCENARIOS, run_cli

SCEN = ROBOTS / "scenarios"


def states(scenario, rng, n=6, spread=0.03):
    """A walk of n states near the scenario's q: each q a step from the last (so obstacle
    points come and go with hysteresis), random velocities, q_d the scenario's or moved."""
    q = scenario.q.copy()
    out = []
    for i in range(n):
        q = q + rng.normal(scale=spread, size=q.size)
        s = {"q": q.tolist(), "qdot": rng.normal(scale=0.2, size=q.size).tolist()}
        if i % 2:
            s["q_d"] = (scenario.q + rng.normal(scale=0.01, size=q.size)).tolist()
        out.append(s)
    return out


def assert_tick(cmd, ref, names):
    assert np.array_equal(cmd.tau, np.array(ref["tau"]))
    assert np.array_equal(cmd.joint_stiffness, np.array(ref["joint_stiffness"]))
    assert (cmd.rank, cmd.realizable, cmd.bounded) == (ref["rank"], ref["realizable"], ref["bounded"])
    assert len(cmd.chosen_points) == len(ref["chosen_points"])
    for c, r in zip(cmd.chosen_points, ref["chosen_points"]):
        assert set(c) == set(r)
        assert (c["name"], c["obstacle"], c["link"]) == (r["name"], r["obstacle"], r["link"])
        assert np.array_equal(c["point"], r["point"]) and np.array_equal(c["normal"], r["normal"])
        assert c["distance"] == r["distance"] and np.array_equal(c["rotation"], np.array(r["rotation"]))
    e, re = cmd.evaluation, ref["evaluation"]
    assert (e is None) == (re is None)
    if e is not None:
        # The dict is built field by field in the extension: the same keys as the CLI's
        # serialised `solver::Evaluation`, so a field added on one side fails here.
        assert set(e) == set(re)
        assert np.array_equal(e["closed_chain_stiffness"], np.array(re["closed_chain_stiffness"]))
        assert (e["true_compliance"] is None) == (re["true_compliance"] is None)
        if e["true_compliance"] is not None:
            assert np.array_equal(e["true_compliance"], np.array(re["true_compliance"]))
        for k in ("bounded", "stable", "free_arm_stable", "compliance_error"):
            assert e[k] == re[k], k


@pytest.mark.parametrize("evaluate", [False, True])
@pytest.mark.parametrize("method", ["paper", "active-stiffness"])
@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_step_equals_the_rust_controller(path, method, evaluate, tmp_path):
    scenario = mp.Scenario.load(path)
    seq = states(scenario, np.random.default_rng(len(path.stem) * 7 + evaluate))
    file = tmp_path / "states.json"
    file.write_text(json.dumps(seq))
    args = ["step", path, "--method", method, "--states", file, "--json"] + (["--evaluate"] if evaluate else [])
    ref = run_cli(*args)
    ctl = scenario.controller(method)
    ctl.evaluate = evaluate
    chosen = 0
    for s, r in zip(seq, ref, strict=True):
        cmd = ctl.step(s["q"], s["qdot"], s.get("q_d"))
        assert_tick(cmd, r, ctl.obstacles)
        chosen += len(cmd.chosen_points)
    if scenario.obstacles and "obstacle_policy" in scenario.text:
        assert chosen > 0, "the walk never met an obstacle point: the comparison would not cover them"


def iiwa_arguments(chain, **extra):
    """The arguments that say what iiwa14_obstacle.toml says, key for key (its
    `damping = "modal"` is the matrix the scenario computed: pass it as `damping`)."""
    args = dict(
        contact={"offset": [0.0, 0.0, 0.0], "rpy": [0.0, 0.0, 0.0], "compliance": [0.002, 0.002, 0.001, 0.1, 0.1, 0.1]},
        object_compliance=[0.004, 0.004, 0.002, 0.2, 0.2, 0.2],
        obstacles=[{"name": "post", "sphere": 0.05, "xyz": [0.237, 0.17, 0.71]}],
        policy={"within": 0.1, "compliance": [0.0005], "rows": [0]},
        method="paper",
        damping=2.0,
    )
    args.update(extra)
    return args


def test_a_controller_from_arguments_is_the_scenarios():
    scenario = mp.Scenario.load(SCEN / "iiwa14_obstacle.toml")
    chain = scenario.robot.chain("iiwa_link_0", "iiwa_link_ee")
    ref = scenario.controller()
    ours = mp.Controller(chain, "spatial", q_d=scenario.q, **iiwa_arguments(chain, damping=ref.damping))
    for s in states(scenario, np.random.default_rng(3), n=8):
        a, b = ours.step(s["q"], s["qdot"], s.get("q_d")), ref.step(s["q"], s["qdot"], s.get("q_d"))
        assert np.array_equal(a.tau, b.tau) and np.array_equal(a.joint_stiffness, b.joint_stiffness)
        assert [c["link"] for c in a.chosen_points] == [c["link"] for c in b.chosen_points]

    # The explicit-point case (planar8_two_point.toml), a 3 x 3 rotation instead of rpy.
    two = mp.Scenario.load(SCEN / "planar8_two_point.toml")
    c2 = two.robot.chain("base_link", "link8")
    ours = mp.Controller(
        c2, "planar", q_d=two.q, damping=two.controller().damping,
        contact={"offset": [0.2, 0.0, 0.0], "rotation": np.eye(3), "compliance": [0.001, 0.005, 0.005]},
        points=[{"name": "link4_mid", "link": "link4", "offset": [0.1, 0.0, 0.0], "compliance": [0.005, 0.001, 0.001]}],
        object_compliance=np.diag([0.001, 0.005, 0.006]))
    a, b = ours.step(two.q + 0.01, np.zeros(8)), two.controller().step(two.q + 0.01, np.zeros(8))
    assert np.array_equal(a.tau, b.tau) and np.array_equal(a.joint_stiffness, b.joint_stiffness)
    assert ours.points == ["link4_mid", "contact"] and ours.space == "planar"


def test_eq_32():
    scenario = mp.Scenario.load(SCEN / "iiwa14_elbow.toml")
    ctl = scenario.controller()
    q = scenario.q
    # At q = q_d and at rest, no torque at all.
    assert np.all(ctl.step(q, np.zeros(7)).tau == 0.0)
    # Off it: -K_j (q - q_d) - B_j qdot, K_j re-solved at q, B_j the scenario's modal damping
    # (fixed at load: symmetric positive definite, from M and K_theta at the file's q).
    B = ctl.damping
    assert np.array_equal(B, B.T) and np.linalg.eigvalsh(B).min() > 0.0
    rng = np.random.default_rng(5)
    q1, qdot, q_d = q + rng.normal(scale=0.05, size=7), rng.normal(size=7), q + rng.normal(scale=0.05, size=7)
    cmd = ctl.step(q1, qdot, q_d)
    K = cmd.joint_stiffness
    expected = -K @ (q1 - q_d) - B @ qdot
    # Two matrix-vector products apart (summation order): a few ulps of the largest term.
    scale = (np.abs(K).max() * np.abs(q1 - q_d).max() + np.abs(B).max() * np.abs(qdot).max()) * 7
    np.testing.assert_allclose(cmd.tau, expected, rtol=0, atol=1e-14 * scale)
    # joint_stiffness(q) is the solve's K_j: the goal the applied K moves toward (the
    # stiffness transition, on by default, moves it at most 2 N m/rad per tick).
    assert np.array_equal(ctl.joint_stiffness(q1), cmd.target_stiffness)
    # apply holds the gains of the last step.
    q2 = q1 + 0.1
    np.testing.assert_allclose(ctl.apply(q2, qdot, q_d), -K @ (q2 - q_d) - B @ qdot, rtol=0, atol=1e-14 * scale * 3)


def test_gravity_compensation_is_the_chains_gravity_torque():
    scenario = mp.Scenario.load(SCEN / "iiwa14_obstacle.toml")
    chain = scenario.chain
    g = (0.0, 0.0, -9.81)
    ctl = mp.Controller(chain, "spatial", q_d=scenario.q, gravity=g, **iiwa_arguments(chain))
    tau = ctl.step(scenario.q, np.zeros(7)).tau
    z = np.zeros(7)
    g_q = chain.rnea(scenario.q, z, z, gravity=g)
    np.testing.assert_allclose(tau, g_q, rtol=0, atol=1e-12 * np.abs(g_q).max())
    assert np.abs(g_q).max() > 1.0  # the arm has weight: the test is not about zeros


def test_moving_the_obstacle_changes_the_points():
    scenario = mp.Scenario.load(SCEN / "iiwa14_obstacle.toml")
    ctl = scenario.controller()
    q, z = scenario.q, np.zeros(7)
    assert [c["name"] for c in ctl.step(q, z).chosen_points] == ["near_post"]
    p0, r0 = ctl.obstacle_pose("post")
    np.testing.assert_array_equal(p0, [0.237, 0.17, 0.71])
    np.testing.assert_array_equal(r0, np.eye(3))
    # Far away: no point, and K_j is the contact-only solve of the same targets.
    ctl.set_obstacle_pose("post", [5.0, 5.0, 5.0])
    far = ctl.step(q, z)
    assert far.chosen_points == []
    contact_only = mp.Controller(scenario.chain, "spatial", q_d=q, **iiwa_arguments(
        scenario.chain, obstacles=None, policy=None))
    # The solve without the point is the contact-only solve; the applied stiffness moves
    # there over ticks (the transition, on by default, bounds its change per tick).
    assert np.array_equal(far.target_stiffness, contact_only.step(q, z).target_stiffness)
    # Rotation kept unless given; a given rotation is used (stored as a unit quaternion:
    # back as a matrix to a few ulps).
    rz = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    ctl.set_obstacle_pose("post", p0, rz)
    np.testing.assert_allclose(ctl.obstacle_pose("post")[1], rz, atol=1e-15)
    ctl.set_obstacle_pose("post", p0 + 0.001)
    np.testing.assert_allclose(ctl.obstacle_pose("post")[1], rz, atol=1e-15)
    assert [c["name"] for c in ctl.step(q, z).chosen_points] == ["near_post"]


def test_q_d_is_needed_somewhere():
    chain = mp.Scenario.load(SCEN / "iiwa14_obstacle.toml").chain
    ctl = mp.Controller(chain, "spatial", **iiwa_arguments(chain))
    with pytest.raises(ValueError, match="q_d is needed"):
        ctl.step(np.zeros(7), np.zeros(7))
    assert ctl.q_d is None
    ctl.q_d = np.full(7, 0.1)
    assert ctl.step(np.full(7, 0.1), np.zeros(7)).tau.shape == (7,)
