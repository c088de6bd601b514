"""Forward kinematics, Jacobians (every frame) and RNEA, CRBA, ABA from Python against
Pinocchio 4.1 (the `pin` wheel) on every shipped robot, at seeded random states.

Pinocchio loads the whole URDF (mimic joints as independent joints, continuous joints as
(cos, sin)); a chain maps onto it by joint name through G (nv_pin x m): a chain variable
drives its own joint with 1 and its mimic followers with their multiplier; joints off the
chain stay at 0 (a follower of an off-chain leader at its offset). Then J = J_pin G,
M = G^T M_pin G, tau = G^T rnea_pin(q, G v, G a), and a solves M a = tau - G^T nle_pin.

Tolerance 1e-10 (absolute for poses and Jacobians, whose entries are at most a few m;
relative to max(1, |x|_inf) for the dynamics): both sides are double-precision
evaluations of the same closed forms, which agree to about 1e-14 on these sizes; 1e-10
leaves room for the conditioning of ABA's solve, asserted below it.
"""

import zlib

import numpy as np
import pinocchio as pin
import pytest

import multipoint as mp
from conftest import ROBOTS, UrdfTree

TOL = 1e-10
SAMPLES = 8
FILES = sorted(ROBOTS.glob("*.urdf")) + [ROBOTS / "generated" / f"chain{n}.urdf" for n in (3, 8, 16)]


def chains():
    for path in FILES:
        tree = UrdfTree(path)
        for leaf in tree.leaves:
            yield pytest.param(path, tree, leaf, id=f"{path.stem}:{leaf}")


class PinChain:
    """Pinocchio's model of the whole URDF and the map G from a chain's variables."""

    def __init__(self, path, tree, chain):
        self.model = pin.buildModelFromUrdf(str(path))
        self.data = self.model.createData()
        names = chain.joint_names
        self.G = np.zeros((self.model.nv, len(names)))
        self.joints = []  # (idx_q, nq, idx_v, chain variable or None, multiplier, offset)
        for jid in range(1, self.model.njoints):
            name = self.model.names[jid]
            j = tree.joints[name]
            source, mult, off = None, 1.0, 0.0
            if name in names:
                source = names.index(name)
            elif j["mimic"] is not None:
                leader, mult, off = j["mimic"]
                source = names.index(leader) if leader in names else None
            idx_v = self.model.joints[jid].idx_v
            if source is not None:
                self.G[idx_v, source] = mult
            self.joints.append((self.model.joints[jid].idx_q, self.model.joints[jid].nq, idx_v, source, mult, off))

    def q(self, q):
        out = np.zeros(self.model.nq)
        for idx_q, nq, _, source, mult, off in self.joints:
            value = off + (mult * q[source] if source is not None else 0.0)
            if nq == 2:  # continuous: (cos, sin)
                out[idx_q:idx_q + 2] = (np.cos(value), np.sin(value))
            else:
                out[idx_q] = value
        return out

    def frame(self, link):
        return self.model.getFrameId(link, pin.BODY)


def random_q(rng, tree, chain):
    q = np.empty(chain.nq)
    for k, name in enumerate(chain.joint_names):
        lim = tree.joints[name]["limit"]
        lo, hi = (-np.pi, np.pi) if lim is None or tree.joints[name]["type"] == "continuous" else lim
        q[k] = rng.uniform(lo, hi)
    return q


def close(ours, ref, tol, what):
    err = np.max(np.abs(np.asarray(ours) - np.asarray(ref))) if np.size(ref) else 0.0
    assert err <= tol, f"{what}: max error {err:.3e} > {tol:.1e}"


@pytest.mark.parametrize("path,tree,tip", list(chains()))
def test_fk_and_jacobians(path, tree, tip):
    robot = mp.Robot.from_urdf(path)
    chain = robot.chain(tree.root, tip)
    ref = PinChain(path, tree, chain)
    rng = np.random.default_rng(zlib.crc32(f"{path.name}:{tip}".encode()))
    links = chain.links
    for _ in range(SAMPLES):
        q = random_q(rng, tree, chain)
        qp = ref.q(q)
        pin.forwardKinematics(ref.model, ref.data, qp)
        pin.updateFramePlacements(ref.model, ref.data)
        poses = chain.fk(q)
        assert sorted(poses) == sorted(links)
        for link in links:
            close(poses[link], ref.data.oMf[ref.frame(link)].homogeneous, TOL, f"fk {link}")
        close(chain.fk(q, tip), poses[tip], 0.0, "fk of one link")

        # A random point on a random carried link, its frame added to Pinocchio's model.
        link = links[rng.integers(len(links))]
        point = rng.normal(scale=0.1, size=3)
        body = ref.model.frames[ref.frame(link)]
        fid = ref.model.addFrame(pin.Frame(f"p{_}", body.parentJoint, ref.frame(link),
                                           body.placement * pin.SE3(np.eye(3), point), pin.FrameType.OP_FRAME))
        ref.data = ref.model.createData()
        for frame, rf in (("local_world_aligned", pin.LOCAL_WORLD_ALIGNED), ("local", pin.LOCAL), ("world", pin.WORLD)):
            j_pin = pin.computeFrameJacobian(ref.model, ref.data, qp, fid, rf) @ ref.G
            close(chain.jacobian(q, link, point, frame), j_pin, TOL, f"jacobian {frame} at {link}")
        rot = pin.utils.rpyToMatrix(*rng.uniform(-np.pi, np.pi, 3))
        j_lwa = pin.computeFrameJacobian(ref.model, ref.data, qp, fid, pin.LOCAL_WORLD_ALIGNED) @ ref.G
        rotated = np.vstack([rot.T @ j_lwa[:3], rot.T @ j_lwa[3:]])
        close(chain.jacobian(q, link, point, rot), rotated, TOL, f"jacobian in a rotated frame at {link}")
        assert chain.jacobian(q, link, point).shape == (6, chain.nq)


@pytest.mark.parametrize("path,tree,tip", list(chains()))
def test_rnea_crba_aba(path, tree, tip):
    chain = mp.Robot.from_urdf(path).chain(tree.root, tip)
    ref = PinChain(path, tree, chain)
    rng = np.random.default_rng(zlib.crc32(f"{path.name}:{tip}:dynamics".encode()))
    G = ref.G
    identity = G.shape[0] == G.shape[1] and np.array_equal(G, np.eye(G.shape[0]))
    for _ in range(SAMPLES):
        q = random_q(rng, tree, chain)
        v, a, tau = rng.normal(size=(3, chain.nq))
        g = rng.normal(size=3)
        g *= 9.81 / np.linalg.norm(g)
        ref.model.gravity.linear = g
        qp = ref.q(q)

        M_pin = pin.crba(ref.model, ref.data, qp)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T  # Pinocchio fills the upper triangle
        M = G.T @ M_pin @ G
        M_ours = chain.crba(q)
        scale = max(1.0, np.max(np.abs(M)))
        close(M_ours, M, TOL * scale, "crba")
        close(M_ours, M_ours.T, 0.0, "crba symmetric")

        t = G.T @ pin.rnea(ref.model, ref.data, qp, G @ v, G @ a)
        close(chain.rnea(q, v, a, gravity=g), t, TOL * max(1.0, np.max(np.abs(t))), "rnea")

        nle = G.T @ pin.rnea(ref.model, ref.data, qp, G @ v, np.zeros(ref.model.nv))
        acc = pin.aba(ref.model, ref.data, qp, v, tau) if identity else np.linalg.solve(M, tau - nle)
        # Solving M a = b is accurate to about cond(M) eps (relative): the comparison at
        # TOL means something only while that stays below TOL, so it is asserted.
        assert np.linalg.cond(M) * np.finfo(float).eps < TOL
        close(chain.aba(q, v, tau, gravity=g), acc, TOL * max(1.0, np.max(np.abs(acc))), "aba")


def test_default_gravity_is_the_clis_and_pinocchios():
    chain = mp.Robot.from_urdf(ROBOTS / "iiwa14.urdf").chain("iiwa_link_0", "iiwa_link_ee")
    q, z = np.full(7, 0.3), np.zeros(7)
    assert np.array_equal(chain.rnea(q, z, z), chain.rnea(q, z, z, gravity=(0.0, 0.0, -9.81)))
