"""The per-call fast paths of `Chain` and `Controller` give exactly what the general paths
give: a contiguous `float64` joint vector (copied from its buffer, held inline up to 16
entries) against lists, tuples, integer, `float32`, strided, reversed, unaligned,
big-endian and subclassed arrays (through `numpy.asarray`) and vectors longer than 16;
a link name found by identity (the last `str` object looked up) against one found by
name; results written straight into a new C-order array against their meaning (shape,
layout, a new array each call).

"Exactly" is bit for bit: every path ends in the same `[f64]` before any arithmetic, so
any difference would be a bug in the conversion, not rounding.
"""

import sys

import numpy as np
import pytest

import multipoint as mp
from conftest import ROBOTS


class Sub(np.ndarray):
    """An ndarray subclass: numpy's type check accepts it, as the fast path does."""


def kinds(q):
    """The same joint values as every accepted kind of argument, with whether the values
    are those of `q` (True) or of `q` rounded on the way (float32)."""
    n = len(q)
    raw = np.zeros(8 * n + 1, np.uint8)
    unaligned = raw[1:].view(np.float64)
    unaligned[:] = q
    assert not unaligned.flags.aligned or n == 0
    return {
        "list": (list(q), True),
        "tuple": (tuple(q), True),
        "strided": (np.repeat(q, 2)[::2], True),
        "reversed": (q[::-1].copy()[::-1], True),
        "unaligned": (unaligned, True),
        "big-endian": (q.astype(">f8"), True),
        "subclass": (q.copy().view(Sub), True),
        "read-only": (np.frombuffer(q.tobytes(), np.float64), True),
        "float32": (q.astype(np.float32), False),
    }


def calls(chain, link, q):
    """Every `Chain` call that takes a joint vector, as name -> result."""
    return {
        "jacobian": chain.jacobian(q, link),
        "jacobian local point": chain.jacobian(q, link, [0.1, -0.2, 0.3], "local"),
        "jacobian world": chain.jacobian(q, link, (0.0, 0.0, 0.05), "world"),
        "fk link": chain.fk(q, link),
        "rnea": chain.rnea(q, q, q),
        "crba": chain.crba(q),
        "aba": chain.aba(q, q, q),
        **{f"fk {name}": pose for name, pose in chain.fk(q).items()},
    }


def same(a, b, what):
    assert set(a) == set(b), what
    for key in a:
        assert a[key].shape == b[key].shape and a[key].dtype == b[key].dtype, (what, key)
        assert a[key].tobytes() == b[key].tobytes(), (what, key)


@pytest.mark.parametrize("urdf, base, tip", [
    ("iiwa14.urdf", "iiwa_link_0", "iiwa_link_ee"),
    ("tree_mimic.urdf", "base_link", "palm"),
    ("generated/chain16.urdf", None, None),  # 16 entries: the most held inline
    ("generated/chain32.urdf", None, None),  # more: on the heap
])
def test_every_kind_of_joint_vector_gives_the_fast_paths_results(urdf, base, tip):
    robot = mp.Robot.from_urdf(ROBOTS / urdf)
    chain = robot.chain(base or robot.root, tip or robot.links[-1])
    rng = np.random.default_rng(14)
    q = rng.uniform(-1.5, 1.5, chain.nq)
    link = chain.links[len(chain.links) // 2]
    fast = calls(chain, link, q)
    for name, (x, exact) in kinds(q).items():
        slow = calls(chain, link, x)
        if exact:
            same(fast, slow, name)
        else:  # the float32 values, widened: what the fast path gives for them
            same(calls(chain, link, q.astype(np.float32).astype(np.float64)), slow, name)
    # Integers through numpy.asarray are the floats of the same values.
    same(calls(chain, link, np.arange(chain.nq) % 3), calls(chain, link, (np.arange(chain.nq) % 3).astype(float)), "int")


def test_controller_calls_take_every_kind_alike():
    # A controller keeps state from tick to tick (chosen points, the last gains), so each
    # kind runs the same three calls on a fresh one.
    scenario = mp.Scenario.load(ROBOTS / "scenarios" / "iiwa14_obstacle.toml")
    q = scenario.q + 0.01
    qdot = np.full(7, 0.05)

    def run(x, v):
        ctl = scenario.controller()
        return ctl.step(x, v).tau, ctl.apply(x, v), ctl.joint_stiffness(x)

    fast = run(q, qdot)
    for name, (x, exact) in kinds(q).items():
        if exact:
            for a, b in zip(fast, run(x, kinds(qdot)[name][0])):
                assert a.tobytes() == b.tobytes(), name


def test_bad_joint_vectors_raise_the_same_errors_whatever_their_kind():
    chain = mp.Robot.from_urdf(ROBOTS / "iiwa14.urdf").chain("iiwa_link_0", "iiwa_link_ee")
    bad = {
        r"q: expected size 7, got 3": [np.zeros(3), [0.0] * 3, np.zeros(6)[::2], np.zeros(3, int)],
        r"q: expected size 7, got 20": [np.zeros(20), [0.0] * 20, np.zeros(40)[::2]],  # past the inline 16
        r"q\[2\] is not finite": [np.array([0, 0, np.nan, 0, 0, 0, 0.0]), [0, 0, np.nan, 0, 0, 0, 0],
                                  np.array([0, 0, np.inf, 0, 0, 0, 0.0])[::-1][::-1]],
    }
    for message, values in bad.items():
        for q in values:
            for call in (lambda: chain.jacobian(q, "iiwa_link_4"), lambda: chain.fk(q, "iiwa_link_4"),
                         lambda: chain.crba(q)):
                with pytest.raises(mp.Error, match=message):
                    call()
    for q in (np.zeros((1, 7)), np.float64(0.0), "seven", [[0.0] * 7]):
        with pytest.raises((TypeError, ValueError)):
            chain.jacobian(q, "iiwa_link_4")


def test_links_found_by_identity_agree_with_links_found_by_name():
    chain = mp.Robot.from_urdf(ROBOTS / "iiwa14.urdf").chain("iiwa_link_0", "iiwa_link_ee")
    q = np.linspace(-1.0, 1.0, 7)
    expected = {link: chain.jacobian(q, "".join(list(link))).tobytes() for link in chain.links}
    # Alternating names (each call a miss of the last-link cache, then hits), the same
    # name as a new object each call, a `str` subclass: all give the link's Jacobian.

    class Name(str):
        pass

    for _ in range(3):
        for link in chain.links:
            for name in (link, link, "".join(list(link)), Name(link)):
                assert chain.jacobian(q, name).tobytes() == expected[link], name
                assert chain.fk(q, name).tobytes() == chain.fk(q)[link].tobytes(), name
    # An unknown name after a known one is still refused, and the known one still found.
    with pytest.raises(mp.Error, match="unknown link 'iiwa_link_44'"):
        chain.jacobian(q, "iiwa_link_44")
    assert chain.jacobian(q, "iiwa_link_4").tobytes() == expected["iiwa_link_4"]
    # A `str` subclass instance is not held by the chain (it could hold the chain back).
    name = Name("iiwa_link_3")
    before = sys.getrefcount(name)
    chain.jacobian(q, name)
    assert sys.getrefcount(name) == before


def test_results_are_new_c_order_float64_arrays():
    robot = mp.Robot.from_urdf(ROBOTS / "iiwa14.urdf")
    chain = robot.chain("iiwa_link_0", "iiwa_link_ee")
    q = np.linspace(-1.0, 1.0, 7)
    for call, shape in [(lambda: chain.jacobian(q, "iiwa_link_ee"), (6, 7)), (lambda: chain.fk(q, "iiwa_link_4"), (4, 4)),
                        (lambda: chain.crba(q), (7, 7))]:
        a, b = call(), call()
        assert a.shape == shape and a.dtype == np.float64
        assert a.flags.c_contiguous and a.flags.owndata and a.flags.writeable and a.flags.aligned
        assert a is not b and not np.shares_memory(a, b)
        keep = b.copy()
        a[...] = np.nan  # the caller owns its result: writing it changes no later result
        assert call().tobytes() == keep.tobytes()
    # Rows are [linear; angular] and column k is joint k's: the last joint's column at the
    # flange is its axis (rows 3..6, unit length) and a linear part orthogonal to it.
    j = chain.jacobian(q, "iiwa_link_ee")
    axis = j[3:, 6]
    assert abs(np.linalg.norm(axis) - 1.0) < 1e-12
    assert abs(axis @ j[:3, 6]) < 1e-12
    # A chain of no variables: 6 x 0 and 0 x 0.
    empty = robot.chain("iiwa_link_0", "iiwa_link_0")
    assert empty.nq == 0
    assert empty.jacobian([], "iiwa_link_0").shape == (6, 0) and empty.crba(np.zeros(0)).shape == (0, 0)
    assert empty.fk([], "iiwa_link_0").tobytes() == np.eye(4).tobytes()
