//! Issue 16 sec. 1: along 1 kHz walks past primitive and mesh obstacles, planar and
//! spatial, the command is one a torque interface accepts. With the stiffness transition
//! on and the limits off, the per-tick `|d tau|` stays within 1 N m (libfranka's
//! 1000 N m/s at 1 ms) and the per-tick `|d K_j|` within the transition's stated bound;
//! the same walks with the bare law (`RobotOptions::off`) jump, so the walks do cross the
//! switches the transition smooths.

use multipoint::Scenario;
use multipoint::control::{self, ControlData, ControlModel, RobotOptions};
use nalgebra::{DMatrix, DVector};
use testkit::SplitMix64;

const DT: f64 = 1e-3;

fn scenario(name: &str, edit: impl Fn(String) -> String) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots/scenarios")
        .join(name);
    let text = edit(std::fs::read_to_string(&path).unwrap());
    Scenario::from_toml(&text, &path).unwrap()
}

/// A smooth random walk from rest at `q_d + offset`: each joint's speed is a sum of
/// three sines (0.2-2 Hz) scaled to at most `speed` [rad/s], eased in over the first
/// 0.2 s; `swing` adds a slow large motion of one joint (to carry a link through an
/// obstacle's zone). Returns the states (q, qdot) at 1 kHz.
fn walk(
    rng: &mut SplitMix64,
    q_d: &[f64],
    ticks: usize,
    speed: f64,
    swing: Option<(usize, f64)>,
) -> Vec<(Vec<f64>, Vec<f64>)> {
    let m = q_d.len();
    let waves: Vec<[(f64, f64, f64); 3]> = (0..m)
        .map(|_| {
            [0, 1, 2].map(|_| {
                (
                    rng.uniform(-1.0, 1.0),
                    rng.uniform(0.2, 2.0) * std::f64::consts::TAU,
                    rng.uniform(0.0, std::f64::consts::TAU),
                )
            })
        })
        .collect();
    // Pushed 0.1 rad off q_d (each joint either way), as in the walk.
    let mut q: Vec<f64> = q_d
        .iter()
        .map(|x| {
            x + if rng.uniform(-1.0, 1.0) < 0.0 {
                -0.1
            } else {
                0.1
            }
        })
        .collect();
    let mut out = Vec::with_capacity(ticks);
    for k in 0..ticks {
        let t = k as f64 * DT;
        let ease = (t / 0.2).min(1.0);
        let ease = ease * ease * (3.0 - 2.0 * ease);
        let mut qdot: Vec<f64> = waves
            .iter()
            .map(|w| {
                let sum: f64 = w.iter().map(|(a, f, p)| a * (f * t + p).sin()).sum();
                ease * speed / 3.0 * sum * 0.3
            })
            .collect();
        if let Some((j, amplitude)) = swing {
            // amplitude sin(omega t) with amplitude omega <= 0.7 speed.
            let omega = 0.7 * speed / amplitude;
            qdot[j] += ease * amplitude * omega * (omega * t).cos();
        }
        for v in &mut qdot {
            *v = v.clamp(-speed, speed);
        }
        out.push((q.clone(), qdot.clone()));
        for (qi, vi) in q.iter_mut().zip(&qdot) {
            *qi += vi * DT;
        }
    }
    out
}

/// The largest per-tick `|d tau|` and `|d K_j|` (entry) from the second tick on, and the
/// first tick's `|tau - g(q_0)|` (its step from the gravity-compensation command).
struct Steps {
    tau: f64,
    stiffness: f64,
    first: f64,
    points_changed: bool,
    /// The largest per-tick torque change the motion makes at the applied gains,
    /// `|K_a dq| + |B dqdot| + |dg|` (inf-norms).
    motion: f64,
}

fn run(model: &ControlModel, q_d: &[f64], states: &[(Vec<f64>, Vec<f64>)]) -> Steps {
    let mut data = ControlData::new(model);
    let taudot_dt = model
        .robot()
        .transition
        .map_or(f64::INFINITY, |t| t.torque_rate * DT);
    // The previous tick: tau, K_a, the chosen points, q, qdot, g(q).
    type Previous = (Vec<f64>, DMatrix<f64>, usize, Vec<f64>, Vec<f64>, Vec<f64>);
    let mut prev: Option<Previous> = None;
    let mut steps = Steps {
        tau: 0.0,
        stiffness: 0.0,
        first: 0.0,
        points_changed: false,
        motion: 0.0,
    };
    let b = model.damping();
    for (q, qdot) in states {
        let c = control::step(model, &mut data, q, qdot, q_d).unwrap();
        let tau: Vec<f64> = c.tau().iter().copied().collect();
        let chosen = c.chosen_points().len();
        let g = gravity(model, q);
        let inf = |v: DVector<f64>| v.amax();
        match &prev {
            None => {
                steps.first = tau
                    .iter()
                    .zip(&g)
                    .fold(0.0_f64, |a, (t, g)| a.max((t - g).abs()));
            }
            Some((t0, k0, n0, q0, v0, g0)) => {
                let dt = tau
                    .iter()
                    .zip(t0)
                    .fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()));
                // d tau = -dK_a e - K_a(k-1) dq - B dqdot + dg, and |dK_a e| <= taudot dt
                // (the transition's bound): the rest is the motion's.
                let dq = DVector::from_iterator(q.len(), q.iter().zip(q0).map(|(a, b)| a - b));
                let dv = DVector::from_iterator(q.len(), qdot.iter().zip(v0).map(|(a, b)| a - b));
                let dg = DVector::from_iterator(q.len(), g.iter().zip(g0).map(|(a, b)| a - b));
                let motion = inf(k0 * &dq) + inf(b * &dv) + inf(dg);
                assert!(
                    dt <= taudot_dt + motion + 1e-9 * (1.0 + dt),
                    "|d tau| {dt} > {taudot_dt} + motion {motion}"
                );
                steps.motion = steps.motion.max(motion);
                steps.tau = steps.tau.max(dt);
                steps.stiffness = steps.stiffness.max((c.joint_stiffness() - k0).amax());
                steps.points_changed |= *n0 != chosen;
            }
        }
        prev = Some((
            tau,
            c.joint_stiffness().clone(),
            chosen,
            q.clone(),
            qdot.clone(),
            g,
        ));
    }
    steps
}

fn gravity(model: &ControlModel, q: &[f64]) -> Vec<f64> {
    match model.gravity() {
        Some(g) => {
            let dm = multipoint::dynamics::Model::new(model.chain());
            let mut dd = multipoint::dynamics::Data::new(&dm);
            multipoint::dynamics::gravity_torque(&dm, &mut dd, q, g)
                .unwrap()
                .iter()
                .copied()
                .collect()
        }
        None => vec![0.0; model.dof()],
    }
}

/// Runs `walks` random walks on a scenario, with the transition (default options) and
/// with the bare law; asserts the bounds and returns whether the bare law jumped on some
/// walk (the walks cross a switch).
fn check(s: &Scenario, walks: usize, seed: u64, speed: f64, swing: Option<(usize, f64)>) -> bool {
    let smooth = s.model.clone().with_robot(RobotOptions::default()).unwrap();
    let bare = s.model.clone().with_robot(RobotOptions::off()).unwrap();
    let t = RobotOptions::default().transition.unwrap();
    let mut rng = SplitMix64::new(seed);
    let mut jumped = false;
    for w in 0..walks {
        let states = walk(&mut rng, &s.q, 1500, speed, swing);
        let a = run(&smooth, &s.q, &states);
        // The transition's bound (robot.rs): max_ij |d K_a| <= stiffness_rate * dt.
        assert!(
            a.stiffness <= t.stiffness_rate * DT * (1.0 + 1e-9),
            "{} walk {w}: |dK| {} per tick",
            s.name(),
            a.stiffness
        );
        // libfranka's torque-rate limit: 1000 N m/s = 1 N m per 1 ms tick, met by
        // continuity alone (no torque-rate limit is on) wherever the motion's own share
        // leaves room for the transition's 0.3 N m (run() checks the split every tick).
        if a.motion <= 1.0 - t.torque_rate * DT {
            assert!(
                a.tau <= 1.0,
                "{} walk {w}: |d tau| {} per tick",
                s.name(),
                a.tau
            );
        }
        assert!(
            a.first <= 1.0,
            "{} walk {w}: first tick {} N m from gravity compensation",
            s.name(),
            a.first
        );
        let b = run(&bare, &s.q, &states);
        eprintln!(
            "{} walk {w}: transition |d tau| {:.3} (motion {:.3}) |dK| {:.3} first {:.3}; bare |d tau| {:.3} |dK| {:.3} points changed {}",
            s.name(),
            a.tau,
            a.motion,
            a.stiffness,
            a.first,
            b.tau,
            b.stiffness,
            b.points_changed
        );
        jumped |= b.tau > 1.0 || b.stiffness > 10.0 * t.stiffness_rate * DT;
    }
    jumped
}

#[test]
fn iiwa_past_a_sphere_post_and_a_box_post() {
    // Joint 1 swings link 3 through the post's 0.1 m zone (the walk).
    let sphere = scenario("iiwa14_obstacle.toml", |t| t);
    assert!(
        check(&sphere, 4, 16, 1.0, Some((0, 0.4))),
        "the walks cross a switch"
    );
    let boxed = scenario("iiwa14_obstacle.toml", |t| {
        t.replace(
            "sphere = 0.05",
            "box = [0.08, 0.08, 0.4]\nrpy = [0.0, 0.0, 0.5]",
        )
    });
    assert!(
        check(&boxed, 4, 17, 1.0, Some((0, 0.4))),
        "the walks cross a switch"
    );
}

#[test]
fn planar8_past_a_mesh_pillar_and_a_box() {
    // planar8's targets (1 mm/N at the contact) make K_j entries of several 1000 N m/rad:
    // at 1 rad/s the motion alone changes tau by more than 1 N m per tick, so the 1 N m
    // check applies at 0.3 rad/s there and the split of d tau is checked at 1 rad/s.
    let mesh = scenario("planar8_obstacle.toml", |t| t);
    for speed in [1.0, 0.3] {
        assert!(
            check(&mesh, 3, 18, speed, Some((0, 0.3))),
            "the walks cross a switch"
        );
    }
    let boxed = scenario("planar8_obstacle.toml", |t| {
        t.replace(
            "mesh = \"../meshes/pillar.stl\"        # 0.1 x 0.1 x 0.3 m box, 432 triangles",
            "box = [0.1, 0.1, 0.3]",
        )
    });
    for speed in [1.0, 0.3] {
        assert!(
            check(&boxed, 3, 19, speed, Some((0, 0.3))),
            "the walks cross a switch"
        );
    }
}
