"""Bad input raises, with the Rust error's message (file, line, element or field); a panic
becomes `multipoint.InternalError`; nothing a caller passes crashes the interpreter."""

import subprocess
import sys
import textwrap

import numpy as np
import pytest

import multipoint as mp
from conftest import ROBOTS

SCEN = ROBOTS / "scenarios"


@pytest.fixture(scope="module")
def chain():
    return mp.Robot.from_urdf(ROBOTS / "iiwa14.urdf").chain("iiwa_link_0", "iiwa_link_ee")


def test_the_exception_classes():
    assert issubclass(mp.Error, Exception) and issubclass(mp.InternalError, mp.Error)


def test_urdf_errors_name_the_file_and_line(tmp_path):
    with pytest.raises(mp.Error, match="cannot read URDF file .*missing.urdf"):
        mp.Robot.from_urdf(tmp_path / "missing.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text('<robot name="r">\n  <link name="a"/>\n  <link name="b"/>\n'
                   '  <joint name="j" type="revolute"><parent link="a"/><child link="b"/>\n'
                   '    <axis xyz="0 0 zero"/><limit effort="1" velocity="1"/></joint>\n</robot>\n')
    with pytest.raises(mp.Error, match=r"bad\.urdf:5: joint 'j': <axis> xyz=\"0 0 zero\" is not 3 numbers"):
        mp.Robot.from_urdf(bad)
    with pytest.raises(mp.Error, match=r"^arm\.urdf:2: "):
        mp.Robot.from_urdf_string('<robot name="r">\n<link/></robot>', source="arm.urdf")


def test_chain_errors(chain):
    robot = chain.robot
    with pytest.raises(mp.Error, match="unknown link 'nowhere'"):
        robot.chain("iiwa_link_0", "nowhere")
    with pytest.raises(mp.Error, match="iiwa_link_ee"):
        robot.chain("iiwa_link_ee", "iiwa_link_0")  # not an ancestor


def test_joints_a_chain_cannot_lock_are_refused():
    """A locked entry that would change nothing is an error naming the joint and why, not
    an entry of `chain.locked` while `fk` equals the unlocked chain's."""
    robot = mp.Robot.from_urdf(ROBOTS / "tree_mimic.urdf")
    for joint, why in [("elbow_joint", "joint of the chain"), ("finger_right_joint", "mimics 'finger_left_joint'"),
                       ("camera_joint", "fixed joint")]:
        with pytest.raises(mp.Error, match=rf"tree_mimic.urdf:\d+: joint '{joint}' cannot be locked.*{why}"):
            robot.chain("base_link", "palm", locked={joint: 0.01})
    with pytest.raises(mp.Error, match="shoulder_joint' cannot be locked.*not below the base"):
        robot.chain("upper_arm", "palm", locked={"shoulder_joint": 0.3})
    # The leader can be locked, and its follower moves with it.
    chain = robot.chain("base_link", "palm", locked={"finger_left_joint": 0.02})
    free = robot.chain("base_link", "palm")
    q = np.zeros(3)
    assert abs(chain.fk(q, "finger_right")[1, 3] - free.fk(q, "finger_right")[1, 3] + 0.02) < 1e-15



def test_vector_errors(chain):
    z = np.zeros(7)
    with pytest.raises(mp.Error, match=r"q: expected size 7, got 3"):
        chain.jacobian(z[:3], "iiwa_link_ee")
    with pytest.raises(mp.Error, match=r"q\[2\] is not finite"):
        chain.fk([0, 0, np.nan, 0, 0, 0, 0])
    with pytest.raises(mp.Error, match=r"v: expected size 7, got 6"):
        chain.rnea(z, z[:6], z)
    with pytest.raises(mp.Error, match="unknown link 'elbow'"):
        chain.jacobian(z, "elbow")
    with pytest.raises(ValueError, match="frame must be"):
        chain.jacobian(z, "iiwa_link_4", frame="base")
    with pytest.raises(ValueError, match="not a rotation"):
        chain.jacobian(z, "iiwa_link_4", frame=2.0 * np.eye(3))
    with pytest.raises(ValueError, match="could not convert"):
        chain.fk("seven")
    with pytest.raises(TypeError):
        chain.crba(None)


def test_scenario_errors_name_the_file_and_key(tmp_path):
    with pytest.raises(mp.Error, match="nope.toml"):
        mp.Scenario.load(tmp_path / "nope.toml")
    text = (SCEN / "iiwa14_elbow.toml").read_text()
    bad = tmp_path / "bad.toml"
    # Copied beside robots/ is not needed: the URDF path resolves against the given path.
    where = SCEN / "bad.toml"
    with pytest.raises(mp.Error, match=r"bad\.toml:\d+: \[\[point\]\] 'elbow' compliance: has 2 values, expected 1"):
        mp.Scenario.from_toml(text.replace("compliance = [0.0005]", "compliance = [0.0005, 0.001]"), where)
    with pytest.raises(mp.Error, match=r"bad\.toml:3: \[robot\] base: invalid type: integer `7`"):
        mp.Scenario.from_toml("[robot]\nurdf = '../iiwa14.urdf'\nbase = 7\n", where)
    with pytest.raises(mp.Error, match=r"\[solver\] method"):
        mp.Scenario.from_toml(text.replace('method = "paper"', 'method = "papr"'), where)
    bad.write_text(text)  # its URDF path is now wrong: the error names the URDF
    with pytest.raises(mp.Error, match="iiwa14.urdf"):
        mp.Scenario.load(bad)
    scenario = mp.Scenario.load(SCEN / "iiwa14_elbow.toml")
    with pytest.raises(mp.Error, match='unknown method "nope"'):
        scenario.solve("nope")


def test_controller_argument_errors_name_the_argument(chain):
    contact = {"compliance": [0.002, 0.002, 0.001, 0.1, 0.1, 0.1]}
    with pytest.raises(KeyError, match="contact: unknown field `complience`"):
        mp.Controller(chain, "spatial", {"complience": [1.0] * 6})
    with pytest.raises(KeyError, match="contact: missing field `compliance`"):
        mp.Controller(chain, "spatial", {})
    with pytest.raises(mp.Error, match=r"contact compliance: has 3 values, expected 6"):
        mp.Controller(chain, "spatial", {"compliance": [1.0, 1.0, 1.0]})
    with pytest.raises(mp.Error, match=r"point 'elbow' link"):
        mp.Controller(chain, "spatial", contact, points=[{"name": "elbow", "link": "iiwa_link_44", "compliance": [1e-3], "rows": [0]}])
    with pytest.raises(mp.Error, match=r"point 'elbow' compliance"):
        mp.Controller(chain, "spatial", contact, points=[{"name": "elbow", "link": "iiwa_link_4", "compliance": [[1.0, 2.0], [2.0, 1.0]], "rows": [0, 1]}])
    with pytest.raises(mp.Error, match="object_compliance"):
        mp.Controller(chain, "spatial", contact, object_compliance=[-1.0] * 6)
    with pytest.raises(mp.Error, match="damping"):
        mp.Controller(chain, "spatial", contact, damping=np.ones((3, 3)))
    with pytest.raises(mp.Error, match=r'space: must be "planar" or "spatial", got "spherical"'):
        mp.Controller(chain, "spherical", contact)
    with pytest.raises(mp.Error, match="obstacles need a policy"):
        mp.Controller(chain, "spatial", contact, obstacles=[{"sphere": 0.1}])
    with pytest.raises(mp.Error, match="obstacle 'obstacle1': needs exactly one of mesh, box, sphere, cylinder, capsule"):
        mp.Controller(chain, "spatial", contact, obstacles=[{"sphere": 0.1, "box": [1, 1, 1]}], policy={"within": 0.1, "compliance": 1e-3, "rows": [0]})
    with pytest.raises(mp.Error, match="policy within: must be finite and non-negative, got -1"):
        mp.Controller(chain, "spatial", contact, obstacles=[{"sphere": 0.1}], policy={"within": -1.0, "compliance": 1e-3, "rows": [0]})
    with pytest.raises(mp.Error, match="q_d: expected size 7, got 3"):
        mp.Controller(chain, "spatial", contact, q_d=[0.0, 0.0, 0.0])
    ctl = mp.Controller(chain, "spatial", contact, obstacles=[{"name": "ball", "sphere": 0.1, "xyz": [1, 0, 0]}],
                        policy={"within": 0.1, "compliance": 1e-3, "rows": [0]}, q_d=np.zeros(7))
    with pytest.raises(mp.Error, match="no obstacle is named 'wall'"):
        ctl.set_obstacle_pose("wall", [0, 0, 0])
    with pytest.raises(mp.Error, match="ball.*translation"):
        ctl.set_obstacle_pose("ball", [np.nan, 0, 0])
    with pytest.raises(mp.Error, match=r"qdot: expected size 7, got 2"):
        ctl.step(np.zeros(7), np.zeros(2))


def test_controller_and_scenario_refuse_the_same_inputs_with_the_same_message(chain):
    # The iiwa obstacle scenario as Controller arguments; each case breaks one input in both
    # and the two messages must end alike (the field is named by the file's key in one and
    # by the argument in the other; what is wrong is the same words: one spec, one check).
    text = (SCEN / "iiwa14_obstacle.toml").read_text()
    contact = {"compliance": [0.002, 0.002, 0.001, 0.1, 0.1, 0.1]}
    post = {"name": "post", "sphere": 0.05, "xyz": [0.237, 0.17, 0.71]}
    policy = {"within": 0.1, "compliance": [0.0005], "rows": [0]}
    base = dict(object_compliance=[0.004, 0.004, 0.002, 0.2, 0.2, 0.2], obstacles=[post], policy=policy)
    cases = [
        ("within = 0.1", "within = -0.1", dict(policy={**policy, "within": -0.1}), "[obstacle_policy] within", "policy within"),
        ("within = 0.1", "within = 0.1\nmargin = -0.01", dict(policy={**policy, "margin": -0.01}), "[obstacle_policy] margin", "policy margin"),
        ("compliance = [0.0005]", "compliance = [0.0005, 0.001]", dict(policy={**policy, "compliance": [0.0005, 0.001]}), "[obstacle_policy] compliance", "policy compliance"),
        ("sphere = 0.05", "sphere = 0.05\nbox = [0.1, 0.1, 0.1]", dict(obstacles=[{**post, "box": [0.1, 0.1, 0.1]}]), "[[obstacle]] 'post'", "obstacle 'post'"),
        ("compliance = [0.004, 0.004, 0.002, 0.2, 0.2, 0.2]", "compliance = [0.004, -0.004, 0.002, 0.2, 0.2, 0.2]",
         dict(object_compliance=[0.004, -0.004, 0.002, 0.2, 0.2, 0.2]), "[object] compliance", "object_compliance"),
        ("[solver]", "[command]\npreset = \"fast\"\n[solver]", dict(command={"preset": "fast"}), "[command] preset", "command"),
        ("[solver]", "[command]\ntank_max = 3.0\n[solver]", dict(command={"tank_max": 3.0}), "[command] tank_max", "command tank_max"),
        ('method = "paper"', 'method = "papr"', dict(method="papr"), "[solver] method", None),
    ]
    for replace, with_, change, key, argument in cases:
        assert replace in text, replace
        with pytest.raises(mp.Error) as toml_error:
            mp.Scenario.from_toml(text.replace(replace, with_, 1), SCEN / "iiwa14_obstacle.toml")
        message = str(toml_error.value)
        assert f": {key}: " in message, message
        tail = message.split(f": {key}: ", 1)[1]
        with pytest.raises(mp.Error) as python_error:
            mp.Controller(chain, "spatial", contact, **{**base, **change})
        got = str(python_error.value)
        assert got.endswith(tail), (got, tail)
        if argument is not None:
            assert got.startswith(f"{argument}: "), got


def test_a_panic_becomes_an_internal_error_and_the_interpreter_goes_on(chain):
    with pytest.raises(mp.InternalError, match=r"a bug, please report it\): a panic raised on purpose"):
        mp._panic_for_test()
    with pytest.raises(Exception):  # an Exception, so pools and `except Exception` see it
        mp._panic_for_test()
    assert chain.jacobian(np.zeros(7), "iiwa_link_ee").shape == (6, 7)


HOSTILE = textwrap.dedent(r"""
    import itertools, numpy as np, multipoint as mp
    robots = {ROBOTS!r}
    chain = mp.Robot.from_urdf(robots + "/iiwa14.urdf").chain("iiwa_link_0", "iiwa_link_ee")
    scenario = mp.Scenario.load(robots + "/scenarios/iiwa14_obstacle.toml")
    ctl = scenario.controller()
    values = [None, 0, -1, 2**70, 1e308, -np.inf, np.nan, "", "x" * 10000, [], [[]], [1.0] * 7,
              [np.nan] * 7, [1e300] * 7, np.zeros(0), np.zeros(7), np.zeros((7, 7)), np.full(7, 1e154),
              np.arange(14.0)[::2], np.zeros(7, dtype=np.int8), np.zeros(7, dtype=complex), {{}}, object()]
    calls = [
        lambda a, b: chain.fk(a, b), lambda a, b: chain.jacobian(a, "iiwa_link_4", b),
        lambda a, b: chain.jacobian(np.zeros(7), a, frame=b), lambda a, b: chain.rnea(a, b, a),
        lambda a, b: chain.crba(a), lambda a, b: chain.aba(a, b, a, gravity=b),
        lambda a, b: ctl.step(a, b), lambda a, b: ctl.step(a, np.zeros(7), b), lambda a, b: ctl.apply(a, b),
        lambda a, b: ctl.joint_stiffness(a), lambda a, b: ctl.set_obstacle_pose("post", a, b),
        lambda a, b: scenario.solve(a), lambda a, b: scenario.controller(a, b),
        lambda a, b: mp.Robot.from_urdf_string(a), lambda a, b: chain.robot.chain(a, b),
        lambda a, b: mp.Controller(chain, "spatial", a, points=b),
        lambda a, b: mp.Controller(chain, "spatial", {{"compliance": a}}, damping=b),
    ]
    raised = returned = 0
    for call, a, b in itertools.product(calls, values, values):
        try:
            call(a, b)
            returned += 1
        except Exception:
            raised += 1
    print(raised, returned)
""")


def test_hostile_arguments_never_crash_the_interpreter():
    # In a child process: a crash (abort, segfault) shows as its exit status, not as the
    # end of this test run. Every call must return or raise an Exception.
    out = subprocess.run([sys.executable, "-c", HOSTILE.format(ROBOTS=str(ROBOTS))],
                         capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    raised, returned = map(int, out.stdout.split())
    assert raised > 0 and returned > 0 and raised + returned == 17 * 23 * 23
