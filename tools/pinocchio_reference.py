#!/usr/bin/env python3
"""Reference kinematics and dynamics from Pinocchio, written as JSON fixtures.

    python3 -m venv /tmp/pinref && /tmp/pinref/bin/pip install -r tools/requirements.txt
    /tmp/pinref/bin/python tools/pinocchio_reference.py        # from the repository root

For each robot below, loads robots/<robot>.urdf with pinocchio.buildModelFromUrdf (fixed
base), draws 5 seeded random states (q uniform within the joint limits; v, a, tau standard
normal) and writes tests/fixtures/pinocchio/<robot>.json. Before writing, every sample is
checked against independent computations (closed-form forward kinematics where there is
one, finite differences of the point positions, the shifted-Jacobian identity, M a + nle =
tau); the script stops with an error if any check fails. Output is deterministic for a given
Pinocchio and NumPy version.

Conventions in the files (see tests/fixtures/pinocchio/README.md): SI units; everything in
the base link's frame ("world" in Pinocchio); Jacobians LOCAL_WORLD_ALIGNED, i.e. the
velocity of the given point (not of the link origin) and the link's angular velocity, both
in base coordinates, rows [linear; angular]; matrices as lists of rows.
"""

import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "tests", "fixtures", "pinocchio")
SAMPLES = 5
POINT = [0.05, -0.02, 0.03]       # in the tip link's frame
MID_POINT = [0.02, 0.01, 0.0]     # in the mid link's frame

# robot, tip link, mid link (the 4th moving link; planar3 has only 3, so its 2nd), gravity, seed
ROBOTS = [
    ("planar8", "link8", "link4", [0.0, -9.81, 0.0], 1008),
    ("planar3", "link3", "link2", [0.0, -9.81, 0.0], 1003),
    ("iiwa14", "iiwa_link_ee", "iiwa_link_4", [0.0, 0.0, -9.81], 1014),
    ("ur5", "tool0", "wrist_1_link", [0.0, 0.0, -9.81], 1005),
    # Not one of the four asked-for robots: a generated chain with rotated joint frames,
    # off-axis centres of mass and axes z, y, x (tools/gen_chain.py).
    ("chain8", "link8", "link4", [0.0, 0.0, -9.81], 1108),
]
URDF_PATHS = {"chain8": "robots/generated/chain8.urdf"}

UR5_DH = {
    "d": (0.089159, 0.0, 0.0, 0.10915, 0.09465, 0.0823),
    "a": (0.0, -0.425, -0.39225, 0.0, 0.0, 0.0),
    "alpha": (math.pi / 2, 0.0, 0.0, math.pi / 2, -math.pi / 2, 0.0),
}


def rows(m):
    return [[float(x) for x in r] for r in np.asarray(m)]


def flat(v):
    return [float(x) for x in np.asarray(v).ravel()]


def skew(r):
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


def check(cond, what):
    if not cond:
        raise SystemExit(f"check failed: {what}")


def close(a, b, tol, what):
    err = float(np.max(np.abs(np.asarray(a) - np.asarray(b)))) if np.size(a) else 0.0
    check(err <= tol, f"{what}: max abs error {err:.3e} > {tol:.1e}")
    return err


def dh_fk(q):
    """UR5 flange pose from the standard DH product A1 ... A6 (closed form)."""
    T = np.eye(4)
    for i in range(6):
        c, s = math.cos(q[i]), math.sin(q[i])
        ca, sa = math.cos(UR5_DH["alpha"][i]), math.sin(UR5_DH["alpha"][i])
        a, d = UR5_DH["a"][i], UR5_DH["d"][i]
        A = np.array([[c, -s * ca, s * sa, a * c],
                      [s, c * ca, -c * sa, a * s],
                      [0, sa, ca, d],
                      [0, 0, 0, 1]])
        T = T @ A
    return T


def planar_fk(q, lengths):
    """Origin and heading of every link of a planar arm whose joint i+1 is lengths[i] along link i."""
    out, x, y, th = [], 0.0, 0.0, 0.0
    for i, qi in enumerate(q):
        if i > 0:
            x += lengths[i - 1] * math.cos(th)
            y += lengths[i - 1] * math.sin(th)
        th += qi
        out.append((x, y, th))
    return out


def rpy_matrix(r, p, y):
    """URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def axis_angle(axis, angle):
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = skew(k)
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def urdf_fk(path, qmap):
    """Link poses by walking the URDF's joints directly (independent of Pinocchio's parser):
    T_child = T_parent * T(origin) * Rot(axis, q) for revolute joints (no prismatic here)."""
    joints = {}
    for j in ET.parse(path).getroot().findall("joint"):
        o = j.find("origin")
        xyz = [float(x) for x in o.get("xyz", "0 0 0").split()] if o is not None else [0.0] * 3
        rpy = [float(x) for x in o.get("rpy", "0 0 0").split()] if o is not None else [0.0] * 3
        ax = j.find("axis")
        axis = [float(x) for x in ax.get("xyz").split()] if ax is not None else [1.0, 0.0, 0.0]
        check(j.get("type") in ("revolute", "fixed"), "urdf_fk handles revolute and fixed joints only")
        joints[j.find("child").get("link")] = (j.get("name"), j.get("type"), j.find("parent").get("link"), xyz, rpy, axis)
    poses = {}

    def pose(name):
        if name not in poses:
            if name not in joints:
                poses[name] = np.eye(4)
            else:
                jn, jt, parent, xyz, rpy, axis = joints[name]
                T = np.eye(4)
                T[:3, :3] = rpy_matrix(*rpy)
                T[:3, 3] = xyz
                if jt == "revolute":
                    Rq = np.eye(4)
                    Rq[:3, :3] = axis_angle(axis, qmap[jn])
                    T = T @ Rq
                poses[name] = pose(parent) @ T
        return poses[name]
    return pose


def add_point_frame(model, link, point, name):
    """An OP_FRAME rigidly attached to `link` at `point` (link coordinates), same orientation."""
    fid = model.getFrameId(link, pin.FrameType.BODY)
    check(fid < len(model.frames), f"no BODY frame {link}")
    parent = model.frames[fid]
    placement = parent.placement * pin.SE3(np.eye(3), np.array(point))
    return model.addFrame(pin.Frame(name, parent.parentJoint, fid, placement, pin.FrameType.OP_FRAME))


def frame_position(model, data, q, fid):
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[fid].translation.copy()


def check_jacobian(model, data, q, fid_origin, fid_point, point, what):
    """The point Jacobian three ways: Pinocchio at the added frame, shifted from the link
    origin (v_p = v_o + w x r, r = R p), and central finite differences of the position."""
    J_o = pin.computeFrameJacobian(model, data, q, fid_origin, pin.LOCAL_WORLD_ALIGNED)
    J_p = pin.computeFrameJacobian(model, data, q, fid_point, pin.LOCAL_WORLD_ALIGNED)
    pin.framesForwardKinematics(model, data, q)
    r = data.oMf[fid_origin].rotation @ np.array(point)
    shifted = J_o.copy()
    shifted[:3, :] = J_o[:3, :] - skew(r) @ J_o[3:, :]
    close(J_p, shifted, 1e-12, f"{what}: added-frame vs shifted Jacobian")
    close(J_p[3:, :], J_o[3:, :], 1e-14, f"{what}: angular rows")
    eps = 1e-6
    fd = np.zeros((3, model.nv))
    for k in range(model.nv):
        dq = np.zeros(model.nv)
        dq[k] = eps
        fd[:, k] = (frame_position(model, data, pin.integrate(model, q, dq), fid_point)
                    - frame_position(model, data, pin.integrate(model, q, -dq), fid_point)) / (2 * eps)
    close(J_p[:3, :], fd, 1e-7, f"{what}: finite differences")
    return J_o, J_p


def build(robot):
    rel = URDF_PATHS.get(robot, f"robots/{robot}.urdf")
    model = pin.buildModelFromUrdf(os.path.join(ROOT, rel))
    return rel, model


def generate(robot, tip, mid, gravity, seed):
    rel, model = build(robot)
    check(model.nq == model.nv, f"{robot}: nq != nv (continuous joints would use cos/sin)")
    model.gravity = pin.Motion(np.array(gravity), np.zeros(3))
    tip_fid = model.getFrameId(tip, pin.FrameType.BODY)
    mid_fid = model.getFrameId(mid, pin.FrameType.BODY)
    tip_pt = add_point_frame(model, tip, POINT, "fixture_tip_point")
    mid_pt = add_point_frame(model, mid, MID_POINT, "fixture_mid_point")
    data = model.createData()

    joint_names = list(model.names)[1:]
    bodies = [(i, f.name) for i, f in enumerate(model.frames) if f.type == pin.FrameType.BODY]
    # The 4th moving link: the BODY frame carried directly by the 4th joint (planar3: 2nd).
    moving = [name for i, name in bodies if model.frames[i].parentJoint > 0
              and model.frames[model.frames[i].parentFrame].type == pin.FrameType.JOINT]
    check(mid == moving[3 if len(moving) >= 6 else 1], f"{robot}: mid link {mid} vs {moving}")

    rng = np.random.default_rng(seed)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    samples = []
    errs = {}
    for s in range(SAMPLES):
        q = rng.uniform(lo, hi)
        v = rng.standard_normal(model.nv)
        a = rng.standard_normal(model.nv)
        tau = rng.standard_normal(model.nv)

        pin.framesForwardKinematics(model, data, q)
        poses = {name: {"translation": flat(data.oMf[i].translation), "rotation": rows(data.oMf[i].rotation)}
                 for i, name in bodies}
        tip_point_pos = flat(data.oMf[tip_pt].translation)
        mid_point_pos = flat(data.oMf[mid_pt].translation)

        J_tip, J_point = check_jacobian(model, data, q, tip_fid, tip_pt, POINT, f"{robot}[{s}] tip")
        _, J_mid = check_jacobian(model, data, q, mid_fid, mid_pt, MID_POINT, f"{robot}[{s}] mid")

        tau_rnea = pin.rnea(model, data, q, v, a).copy()
        nle = pin.nonLinearEffects(model, data, q, v).copy()
        grav = pin.computeGeneralizedGravity(model, data, q).copy()
        close(nle, pin.rnea(model, data, q, v, np.zeros(model.nv)), 1e-10, f"{robot}[{s}] nle")
        close(grav, pin.rnea(model, data, q, np.zeros(model.nv), np.zeros(model.nv)), 1e-10, f"{robot}[{s}] gravity")
        M = pin.crba(model, data, q).copy()
        # Pinocchio's CRBA fills only the upper triangle: mirror it.
        M = np.triu(M) + np.triu(M, 1).T
        close(M @ a + nle, tau_rnea, 1e-9 * max(1.0, np.max(np.abs(tau_rnea))), f"{robot}[{s}] M a + nle = rnea")
        check(np.min(np.linalg.eigvalsh(M)) > 0, f"{robot}[{s}] M positive definite")
        ddq = pin.aba(model, data, q, v, tau).copy()
        errs["aba"] = max(errs.get("aba", 0.0), close(M @ ddq + nle, tau, 1e-9, f"{robot}[{s}] M aba + nle = tau"))

        # Closed-form forward kinematics, where there is one.
        if robot == "ur5":
            pin.framesForwardKinematics(model, data, q)   # the finite differences moved data
            T = dh_fk(q)
            errs["fk"] = max(errs.get("fk", 0.0), close(data.oMf[tip_fid].homogeneous, T, 1e-12, f"{robot}[{s}] DH"))
        if robot.startswith("planar"):
            lengths = [0.2] * 8 if robot == "planar8" else [0.3, 0.25, 0.2]
            for k, (x, y, th) in enumerate(planar_fk(q, lengths), start=1):
                p = poses[f"link{k}"]
                R = np.array([[math.cos(th), -math.sin(th), 0], [math.sin(th), math.cos(th), 0], [0, 0, 1]])
                e = max(close(p["translation"], [x, y, 0.0], 1e-12, f"{robot}[{s}] link{k} position"),
                        close(p["rotation"], R, 1e-12, f"{robot}[{s}] link{k} rotation"))
                errs["fk"] = max(errs.get("fk", 0.0), e)

        # Link poses from the URDF text itself.
        walk = urdf_fk(os.path.join(ROOT, rel), dict(zip(joint_names, q)))
        for name, p in poses.items():
            T = walk(name)
            e = max(close(p["translation"], T[:3, 3], 1e-12, f"{robot}[{s}] {name} position (URDF walk)"),
                    close(p["rotation"], T[:3, :3], 1e-12, f"{robot}[{s}] {name} rotation (URDF walk)"))
            errs["urdf_walk"] = max(errs.get("urdf_walk", 0.0), e)
        # Gravity torque from the centre-of-mass Jacobian: G = -m_total Jcom^T g.
        Jcom = pin.jacobianCenterOfMass(model, data, q)
        g_com = -sum(model.inertias[i].mass for i in range(1, model.njoints)) * Jcom.T @ np.array(gravity)
        errs["gravity_com"] = max(errs.get("gravity_com", 0.0), close(grav, g_com, 1e-10, f"{robot}[{s}] gravity via com"))

        samples.append({
            "q": flat(q), "v": flat(v), "a": flat(a), "tau": flat(tau),
            "link_poses": poses,
            "tip_point_position": tip_point_pos,
            "mid_point_position": mid_point_pos,
            "jacobian_tip_origin": rows(J_tip),
            "jacobian_point": rows(J_point),
            "jacobian_mid_link": rows(J_mid),
            "rnea": flat(tau_rnea),
            "nle": flat(nle),
            "gravity_torque": flat(grav),
            "mass_matrix": rows(M),
            "aba": flat(ddq),
        })

    doc = {
        "robot": robot,
        "urdf": rel,
        "generator": "tools/pinocchio_reference.py",
        "pinocchio_version": pin.__version__,
        "numpy_version": np.__version__,
        "seed": seed,
        "sampling": "q ~ U(lower, upper) per joint; v, a, tau ~ N(0, 1); numpy default_rng(seed), drawn q, v, a, tau per sample",
        "conventions": ("base link frame = world; jacobians LOCAL_WORLD_ALIGNED (velocity of the stated point and "
                        "angular velocity of its link, base coordinates), rows [linear; angular], columns = joint_names; "
                        "matrices are lists of rows; link_poses are the BODY frames' world placements"),
        "joint_names": joint_names,
        "links": [name for _, name in bodies],
        "tip_link": tip,
        "point": POINT,
        "mid_link": {"link": mid, "point": MID_POINT},
        "gravity": gravity,
        "samples": samples,
    }
    os.makedirs(OUT, exist_ok=True)
    path = os.path.join(OUT, f"{robot}.json")
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    checks = ", ".join(f"{k} err {v:.1e}" for k, v in sorted(errs.items()))
    print(f"{robot:8s} nv={model.nv:2d} joints={joint_names[0]}..{joint_names[-1]} links={len(bodies)} "
          f"tip={tip} mid={mid} -> {os.path.relpath(path, ROOT)} ({checks})")
    s0 = samples[0]
    print(f"         sample0 tip point {np.round(s0['tip_point_position'], 4)}, "
          f"|rnea| {np.linalg.norm(s0['rnea']):.4g}, |gravity| {np.linalg.norm(s0['gravity_torque']):.4g}, "
          f"cond(M) {np.linalg.cond(np.array(s0['mass_matrix'])):.3g}")


def main(argv):
    wanted = set(argv)
    print(f"pinocchio {pin.__version__}, numpy {np.__version__}")
    for robot, tip, mid, gravity, seed in ROBOTS:
        if not wanted or robot in wanted:
            generate(robot, tip, mid, gravity, seed)


if __name__ == "__main__":
    main(sys.argv[1:])
