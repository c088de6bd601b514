"""Objects pickle by their URDF text and settings and come back equal in behaviour; a
process pool maps a study over them."""

import multiprocessing
import pickle

import numpy as np
import pytest

import multipoint as mp
from conftest import ROBOTS, SCENARIOS

SCEN = ROBOTS / "scenarios"


def roundtrip(obj):
    return pickle.loads(pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL))


def test_robot_pickles_by_its_urdf_text():
    robot = mp.Robot.from_urdf(ROBOTS / "tree_mimic.urdf")
    again = roundtrip(robot)
    assert (again.name, again.source, again.urdf, again.links, again.joints, again.warnings) == (
        robot.name, robot.source, robot.urdf, robot.links, robot.joints, robot.warnings)
    assert again.urdf == (ROBOTS / "tree_mimic.urdf").read_text()
    # From text: self-contained, the file is not read again.
    text = mp.Robot.from_urdf_string((ROBOTS / "planar3.urdf").read_text(), source="planar3 (text)")
    blob = pickle.dumps(text)
    assert b"planar3 (text)" in blob and roundtrip(text).source == "planar3 (text)"


def test_chain_pickles_with_its_locked_joints():
    robot = mp.Robot.from_urdf(ROBOTS / "tree_mimic.urdf")
    chain = robot.chain("base_link", "palm", locked={"finger_left_joint": 0.02})
    again = roundtrip(chain)
    assert again.locked == {"finger_left_joint": 0.02} and again.joint_names == chain.joint_names
    q = np.array([0.3, -0.4, 1.1])
    for link, pose in chain.fk(q).items():
        assert np.array_equal(again.fk(q, link), pose), link
    assert np.array_equal(again.jacobian(q, "finger_right", (0.01, 0, 0)), chain.jacobian(q, "finger_right", (0.01, 0, 0)))
    assert np.array_equal(again.crba(q), chain.crba(q))


@pytest.mark.parametrize("path", SCENARIOS, ids=[p.stem for p in SCENARIOS])
def test_scenario_pickles_by_its_text(path):
    scenario = mp.Scenario.load(path)
    again = roundtrip(scenario)
    assert again.text == path.read_text() and again.path == scenario.path
    a, b = scenario.solve(), again.solve()
    assert np.array_equal(a["joint_stiffness"], b["joint_stiffness"]) and a["points"] == b["points"]
    assert roundtrip(scenario.chain).joint_names == scenario.joint_names


def test_controller_from_a_scenario_keeps_its_settings():
    scenario = mp.Scenario.load(SCEN / "iiwa14_obstacle.toml")
    ctl = scenario.controller("active-stiffness", q_d=list(scenario.q + 0.01))
    ctl.evaluate = True
    ctl.set_obstacle_pose("post", [0.25, 0.18, 0.70])
    again = roundtrip(ctl)
    assert again.method == "active-stiffness" and again.evaluate
    assert np.array_equal(again.q_d, ctl.q_d)
    for got, want in zip(again.obstacle_pose("post"), ctl.obstacle_pose("post")):
        np.testing.assert_allclose(got, want, atol=1e-15)
    q = scenario.q + 0.02
    a, b = ctl.step(q, np.zeros(7)), again.step(q, np.zeros(7))
    assert np.array_equal(a.tau, b.tau) and a.evaluation["stable"] == b.evaluation["stable"]


def test_controller_from_arguments_pickles_the_arguments_as_given():
    chain = mp.Robot.from_urdf(ROBOTS / "planar8.urdf").chain("base_link", "link8")
    contact = {"offset": [0.2, 0.0, 0.0], "compliance": [0.001, 0.005, 0.005]}
    points = [{"name": "mid", "link": "link4", "offset": np.array([0.1, 0.0, 0.0]), "compliance": [0.005, 0.001, 0.001]}]
    ctl = mp.Controller(chain, "planar", contact, points=points, object_compliance=[0.001, 0.005, 0.006], damping=0.1)
    # Changing the caller's objects afterwards changes neither the controller nor its pickle.
    contact["compliance"][0] = 99.0
    points[0]["offset"][0] = 0.0
    again = roundtrip(ctl)
    q = np.array([1.0472] + [-0.3491] * 7)
    a = ctl.step(q + 0.01, np.zeros(8), q)
    b = again.step(q + 0.01, np.zeros(8), q)
    assert np.array_equal(a.tau, b.tau) and np.array_equal(a.joint_stiffness, b.joint_stiffness)
    assert again.q_d is None and again.points == ["mid", "contact"]


def stiffness_at(args):
    controller, q = args
    return controller.joint_stiffness(q)


def test_a_process_pool_maps_a_study():
    scenario = mp.Scenario.load(SCEN / "iiwa14_elbow.toml")
    ctl = scenario.controller()
    grid = [scenario.q + np.array([0.0, 0.0, 0.0, d, 0.0, 0.0, 0.0]) for d in np.linspace(-0.2, 0.2, 6)]
    # spawn: fresh interpreters that only see what the pickles carry.
    with multiprocessing.get_context("spawn").Pool(2) as pool:
        remote = pool.map(stiffness_at, [(ctl, q) for q in grid])
    local = [ctl.joint_stiffness(q) for q in grid]
    for r, l in zip(remote, local):
        assert np.array_equal(r, l)
