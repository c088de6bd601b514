"""The multipoint controller driving a MuJoCo iiwa: the flange held by a compliant object,
a push at the elbow next to a post, under the paper's method and under active stiffness.

    pip install './crates/python[examples]'   # the module, matplotlib and mujoco, pinned
    python examples/python/mujoco_elbow.py [--horizon SECONDS] [--out mujoco_elbow.png]

MuJoCo compiles robots/iiwa14.urdf (primitive collision shapes; inertias from its
<inertial> elements, as the controller reads them) and this script adds what
robots/scenarios/iiwa14_obstacle.toml describes:

- the task object: a body on springs (three slide and three hinge joints along the base
  axes, stiffness 1/C_o of the scenario's [object]), welded to the flange;
- the post: the scenario's sphere, which collides with the arm's links;
- a 1 kHz loop: every millisecond `Controller.step` (eq. 32, K_j re-solved from the
  current state, the elbow point chosen from the distance to the post) gives the joint
  torques MuJoCo applies; no gravity, as in the scenario; the damping of eq. (32) is
  mass-proportional (see BETA below: a uniform 2 I, say, is not stable when sampled at
  1 kHz on the iiwa's wrist);
- the push: 10 N toward the post at the elbow point the controller chose at the start,
  from t = 0.05 s (the scenario's [[simulation.force]]).

It prints how far the elbow moved toward the post under each method and saves a plot of
the elbow link's distance to the post. `--contact-loss` runs the contact lost and
regained instead (`run_contact_loss`, `check_contact_loss`): the object presses the flange
(its z spring preloaded by PRELOAD), the weld is switched off at t = 1 s and on again at
t = 2 s, and the controller is told so (`Controller.set_contact`); its stiffness moves to
the free arm's, which holds q_d in every direction, and back, through the stiffness
transition and the energy tank. What the physics predicts, and what `check`
asserts (crates/python/tests/test_mujoco_elbow.py runs it):

- paper: the closed chain restrains the elbow point with the compliance c = C_true[0,0]
  of its row toward the post (the controller's evaluation). From rest under a step force
  F, energy gives 1/2 x^T K x <= F u for the linearised closed chain (damping only
  dissipates), and Cauchy-Schwarz u^2 <= c x^T K x, so the approach u <= 2 c F, for any
  damping. With 2 c F below the gap to the post, the elbow stays off it.
- active stiffness: K_j = J_m^T K*_c J_m vanishes on the flange Jacobian's null space e
  (the elbow swivel with the flange still), so nothing restrains it (`bounded` is
  false): the push drives that mode against the damping alone, m_e s'' + b_e s' = F with
  s the elbow's approach, m_e = e^T M e, b_e = e^T B_j e (e scaled so that n^T J_elbow e
  = 1), and the elbow meets the post when s reaches the gap. The run lasts twice that
  predicted time.
"""

import argparse
import math
from pathlib import Path

import mujoco
import numpy as np

import multipoint as mp

REPO = Path(__file__).resolve().parents[2]
SCENARIO = REPO / "robots" / "scenarios" / "iiwa14_obstacle.toml"
DT = 1e-3           # [s] the control and simulation period: 1 kHz
PUSH = 10.0         # [N] toward the post, as the scenario's [[simulation.force]]
PUSH_START = 0.05   # [s]
WELD_TIMECONST = 2 * DT  # [s] the weld's constraint time constant: MuJoCo's floor of 2 steps
OBJECT_MASS = 0.2   # [kg] the object body, a 5 cm solid sphere (the scenario's object arm is massless)
# The scenario's numbers ([contact], [object], [[obstacle]], [obstacle_policy]), checked
# against its text below.
CONTACT = {"compliance": [0.002, 0.002, 0.001, 0.1, 0.1, 0.1]}
OBJECT = [0.004, 0.004, 0.002, 0.2, 0.2, 0.2]
POST = {"name": "post", "sphere": 0.05, "xyz": [0.237, 0.17, 0.71]}
POLICY = {"within": 0.1, "compliance": [0.0005], "rows": [0]}
# The damping of eq. (32). A uniform B_j = 2 I suits the scenario's 0.1 ms RK4 simulation
# (the file's own is modal, from M and K_theta at its q); a 1 kHz loop applies it to the
# velocity sampled a period earlier, stable only while T * lambda_max(M^-1 B_j) < 2, and the iiwa's wrist (3e-4 kg m^2 about joint 7) makes
# that 6.7 for 2 I. Mass-proportional damping B_j = BETA M(q0) puts T * BETA = 0.02
# there, and a 50 ms time constant on every free mode.
BETA = 20.0         # [1/s]
PRELOAD = 0.01      # [m] the object's z spring rest below the flange (--contact-loss): 5 N of press
LOSE, REGAIN = 1.0, 2.0  # [s] the contact is lost and made again (--contact-loss)


def rotation_to_quat(r):
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(r).ravel())
    return q


class Setup:
    """The MuJoCo model of the scenario and the controller's view of the start."""

    def __init__(self, method, preload=0.0, command=None):
        self.scenario = mp.Scenario.load(SCENARIO)
        self.q0 = self.scenario.q
        self.method = method
        self.chain = self.scenario.chain
        poses = self.chain.fk(self.q0)
        flange, link7 = poses["iiwa_link_ee"], poses["iiwa_link_7"]

        spec = mujoco.MjSpec.from_file(str(REPO / "robots" / "iiwa14.urdf"))
        spec.option.timestep = DT
        spec.option.gravity = [0.0, 0.0, 0.0]
        # Inertias from the URDF's <inertial> elements only, as the controller reads them
        # (by default MuJoCo gives iiwa_link_ee, which has none, the mass of its geometry).
        spec.compiler.inertiafromgeom = mujoco.mjtInertiaFromGeom.mjINERTIAFROMGEOM_FALSE
        for body in spec.bodies:
            for g in body.geoms:  # links touch the post, not each other
                g.contype, g.conaffinity = 1, 0
        # The flange frame as a site on link 7 (the URDF's link_ee is fused into it),
        # oriented so that it is base-aligned at q0: the scenario's task frame.
        rel = np.linalg.inv(link7) @ flange
        spec.body("iiwa_link_7").add_site(name="flange", pos=rel[:3, 3], quat=rotation_to_quat(link7[:3, :3].T))
        # The object: a body at the flange on springs along (and about) the base axes.
        compliance = np.array(OBJECT)
        assert "compliance = [0.004, 0.004, 0.002, 0.2, 0.2, 0.2]" in self.scenario.text
        obj = spec.worldbody.add_body(name="object", pos=flange[:3, 3], mass=OBJECT_MASS,
                                      inertia=[0.4 * OBJECT_MASS * 0.05**2] * 3, explicitinertial=True)
        for i, axis in enumerate(np.eye(3)):
            obj.add_joint(name=f"object_x{i}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis, stiffness=1 / compliance[i],
                          springref=-preload if i == 2 else 0.0)
        for i, axis in enumerate(np.eye(3)):
            obj.add_joint(name=f"object_r{i}", type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis, stiffness=1 / compliance[3 + i])
        obj.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.05, 0, 0], contype=0, conaffinity=0)
        obj.add_site(name="object")
        spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name1="object", name2="flange",
                          objtype=mujoco.mjtObj.mjOBJ_SITE, solref=[WELD_TIMECONST, 1.0])
        # The post (the scenario's [[obstacle]]).
        assert 'sphere = 0.05\nxyz = [0.237, 0.17, 0.71]' in self.scenario.text
        spec.worldbody.add_geom(name="post", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[POST["sphere"], 0, 0],
                                pos=POST["xyz"], contype=0, conaffinity=1)
        self.model = spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.arm_q = np.array([m.joint(n).qposadr[0] for n in self.chain.joint_names])
        self.arm_v = np.array([m.joint(n).dofadr[0] for n in self.chain.joint_names])
        self.data.qpos[self.arm_q] = self.q0
        mujoco.mj_forward(m, self.data)
        self.post = m.geom("post").id
        # MuJoCo's robot is the controller's: the same link poses and mass matrix at q0
        # (both from the URDF in double precision; 1e-9 is far above either's rounding).
        for link, pose in poses.items():
            if link not in ("iiwa_link_0", "iiwa_link_ee"):  # fused into the world and link 7
                assert np.allclose(self.data.xpos[m.body(link).id], pose[:3, 3], atol=1e-9), link
                assert np.allclose(self.data.xmat[m.body(link).id].reshape(3, 3), pose[:3, :3], atol=1e-9), link
        full = np.zeros((m.nv, m.nv))
        mujoco.mj_fullM(m, self.data, full)
        M = self.chain.crba(self.q0)
        assert np.allclose(full[np.ix_(self.arm_v, self.arm_v)], M, rtol=0, atol=1e-9 * np.abs(M).max())

        # The controller of the scenario's points, object and post, with the damping above.
        text = self.scenario.text
        assert "compliance = [0.002, 0.002, 0.001, 0.1, 0.1, 0.1]" in text and "within = 0.1" in text
        self.controller = mp.Controller(
            self.chain, "spatial", CONTACT, object_compliance=OBJECT, obstacles=[POST], policy=POLICY,
            method=method, damping=BETA * self.chain.crba(self.q0), q_d=self.q0, command=command)
        self.controller.evaluate = True
        first = self.controller.step(self.q0, np.zeros(7))
        self.controller.evaluate = False
        self.controller.reset_selection()
        (point,) = first.chosen_points
        self.point_link, self.point_offset, self.normal = point["link"], point["point"], point["normal"]
        self.body = m.body(self.point_link).id
        self.link_geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] == self.body]
        self.bounded = first.bounded
        c = first.evaluation["true_compliance"]
        self.c = None if c is None else c[0, 0]  # row 0: the near_post point toward the post
        self.gap0 = self.gap()

    def point(self):
        d = self.data
        return d.xpos[self.body] + d.xmat[self.body].reshape(3, 3) @ self.point_offset

    def gap(self):
        """Smallest signed distance from the point's link to the post [m]."""
        return min(mujoco.mj_geomDistance(self.model, self.data, g, self.post, 1.0, None) for g in self.link_geoms)

    def touching(self):
        d = self.data
        return any(self.post in (d.contact.geom1[i], d.contact.geom2[i]) for i in range(d.ncon))

    def swivel_mode(self):
        """The zero-stiffness mode of active stiffness: e spans null(J_flange), scaled so the
        elbow approaches the post by 1 m per unit; its mass and damping."""
        J_m = self.chain.jacobian(self.q0, "iiwa_link_ee")
        e = np.linalg.svd(J_m)[2][-1]
        J_p = self.chain.jacobian(self.q0, self.point_link, self.point_offset)[:3]
        e = e / (self.normal @ J_p @ e)
        M = self.chain.crba(self.q0)
        B = self.controller.damping
        return e, e @ M @ e, e @ B @ e


def time_to_close(gap, force, mass, damping):
    """When m s'' + b s' = F from rest reaches s = gap: s(t) = (F/b)(t - tau(1 - e^(-t/tau)))."""
    tau = mass / damping
    s = lambda t: force / damping * (t - tau * (1 - math.exp(-t / tau)))
    lo, hi = 0.0, 1.0
    while s(hi) < gap:
        hi *= 2
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if s(mid) < gap else (lo, mid)
    return hi


def run(method, horizon):
    """Simulates `horizon` seconds under `method`; returns the time series, whether the
    post was touched, and MuJoCo's count of unstable steps."""
    s = Setup(method)
    m, d = s.model, s.data
    steps = int(round(horizon / DT))
    time, gap, approach, touched = [], [], [], False
    p0 = s.point()
    for k in range(steps):
        t = k * DT
        cmd = s.controller.step(d.qpos[s.arm_q], d.qvel[s.arm_v])
        d.qfrc_applied[:] = 0.0
        d.qfrc_applied[s.arm_v] = cmd.tau
        if t >= PUSH_START:
            mujoco.mj_applyFT(m, d, PUSH * s.normal, np.zeros(3), s.point(), s.body, d.qfrc_applied)
        mujoco.mj_step(m, d)
        time.append(t + DT)
        gap.append(s.gap())
        approach.append(s.normal @ (s.point() - p0))
        touched |= s.touching()
    unstable = int(d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number)
    return {"time": np.array(time), "gap": np.array(gap), "approach": np.array(approach),
            "touched": touched, "unstable": unstable}


def run_contact_loss(horizon=3.0):
    """The object presses the flange; its weld is off in [LOSE, REGAIN): returns the time
    series of |q - q_d|_inf, the tank's level and MuJoCo's count of unstable steps."""
    s = Setup("paper", preload=PRELOAD, command={"tank": True, "tank_initial": 1.0, "tank_max": 5.0})
    s.controller.restart()
    m, d = s.model, s.data
    weld = 0
    time, error, tank = [], [], []
    for k in range(int(round(horizon / DT))):
        t = k * DT
        contact = not (LOSE <= t < REGAIN)
        d.eq_active[weld] = int(contact)
        s.controller.set_contact(contact)
        cmd = s.controller.step(d.qpos[s.arm_q], d.qvel[s.arm_v])
        d.qfrc_applied[:] = 0.0
        d.qfrc_applied[s.arm_v] = cmd.tau
        mujoco.mj_step(m, d)
        time.append(t + DT)
        error.append(np.abs(d.qpos[s.arm_q] - s.q0).max())
        tank.append(cmd.tank_level)
    unstable = int(d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number)
    return {"time": np.array(time), "error": np.array(error), "tank": np.array(tank), "unstable": unstable}


def check_contact_loss(r):
    """Pressed off q_d in contact; free, the error decays toward q_d (halving from
    [1.4, 1.6) s to [1.7, 2) s: no growing oscillation); in contact again, the spread about
    the final state shrinks; the tank never goes negative; MuJoCo stays stable."""
    t, e = r["time"], r["error"]
    window = lambda a, b: e[(t >= a) & (t < b)]
    assert r["unstable"] == 0, "MuJoCo reported an unstable step"
    pressed = window(0.9, LOSE).max()
    assert pressed > 1e-4, pressed
    late, later = window(1.4, 1.6).max(), window(1.7, REGAIN).max()
    assert later <= 0.5 * late + 1e-9 and later < 0.25 * pressed, (pressed, late, later)
    last = e[-1]
    spread = lambda a, b: np.abs(window(a, b) - last).max()
    assert spread(2.7, 3.0) <= spread(2.4, 2.7) + 1e-9, (spread(2.4, 2.7), spread(2.7, 3.0))
    assert np.nanmin(r["tank"].astype(float)) >= 0.0


def predictions():
    """What the physics predicts for both methods (see the module docstring)."""
    paper, active = Setup("paper"), Setup("active-stiffness")
    _, m_e, b_e = active.swivel_mode()
    return {
        "gap0": paper.gap0,
        "paper_bounded": paper.bounded,
        "paper_static": paper.c * PUSH,
        "paper_bound": 2 * paper.c * PUSH,
        "active_bounded": active.bounded,
        "active_time": PUSH_START + time_to_close(active.gap0, PUSH, m_e, b_e),
        "swivel_mass": m_e,
        "swivel_damping": b_e,
    }


def horizon_for(prediction):
    """Twice the predicted time of contact under active stiffness: the one-mode model
    neglects the swivel's inertial coupling to the stiff modes and the post's curvature."""
    return 2 * prediction["active_time"]


def check(results, prediction):
    """What the physics says must happen (see the module docstring); raises if not."""
    paper, active = results["paper"], results["active-stiffness"]
    assert paper["unstable"] == 0 and active["unstable"] == 0, "MuJoCo reported an unstable step"
    # The method: restrained, the energy bound below the gap, so the elbow stays off.
    assert prediction["paper_bounded"] and prediction["paper_bound"] < prediction["gap0"]
    assert paper["approach"].max() <= prediction["paper_bound"], paper["approach"].max()
    assert not paper["touched"] and paper["gap"].min() > 0.0
    # Active stiffness: the elbow is unrestrained and reaches the post.
    assert not prediction["active_bounded"]
    assert active["touched"] and active["gap"].min() <= 0.0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--horizon", type=float, default=None,
                        help="simulated time [s] (default: twice the predicted time of contact under active stiffness)")
    parser.add_argument("--out", default="mujoco_elbow.png", help="the plot (PNG)")
    parser.add_argument("--contact-loss", action="store_true",
                        help="run the contact lost at 1 s and regained at 2 s instead")
    args = parser.parse_args(argv)
    if args.contact_loss:
        r = run_contact_loss()
        check_contact_loss(r)
        t, e = r["time"], r["error"]
        for a, b, what in ((0.9, LOSE, "pressed"), (1.7, REGAIN, "free"), (2.7, 3.0, "pressed again")):
            print(f"{what:>14}: max |q - q_d| {1000 * e[(t >= a) & (t < b)].max():.3f} mrad")
        print(f"tank: lowest {np.nanmin(r['tank'].astype(float)):.3f} J")
        return r
    pred = predictions()
    horizon = args.horizon or horizon_for(pred)
    print(f"gap between the elbow link and the post at the start: {1000 * pred['gap0']:.1f} mm")
    print(f"paper: closed-chain compliance toward the post c = {pred['paper_static'] / PUSH:.2e} m/N: "
          f"static approach c F = {1000 * pred['paper_static']:.2f} mm, bound 2 c F = {1000 * pred['paper_bound']:.2f} mm")
    print(f"active stiffness: the elbow swivel is unrestrained (m_e = {pred['swivel_mass']:.2f} kg, "
          f"b_e = {pred['swivel_damping']:.1f} N s/m): contact predicted at t = {pred['active_time']:.3f} s")
    results = {}
    for method in ("paper", "active-stiffness"):
        r = run(method, horizon)
        results[method] = r
        print(f"{method:>16}: the elbow moved {1000 * r['approach'].max():5.1f} mm toward the post, "
              f"closest {1000 * r['gap'].min():5.1f} mm: {'it TOUCHED the post' if r['touched'] else 'it stayed off the post'}")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4))
    for method, r in results.items():
        ax.plot(r["time"], 1000 * r["gap"], label=method)
    ax.axhline(0.0, color="k", lw=0.8)
    ax.axvline(PUSH_START, color="gray", ls=":", lw=0.8)
    ax.set(xlabel="time [s]", ylabel="elbow link to post [mm]",
           title=f"MuJoCo iiwa at 1 kHz, {PUSH:.0f} N push at the elbow from {PUSH_START} s")
    ax.legend()
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print(f"wrote {args.out}")
    return pred, results


if __name__ == "__main__":
    main()
