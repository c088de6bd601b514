//! criterion benchmarks of the controller's tick through the public API
//! (`multipoint-control`), ids `<what>/<case>`, with the yardstick the issue states targets
//! in (FK + tip Jacobian of the same arm) measured in the same run:
//!
//! - `fk_jacobian/iiwa14`: `kinematics::fk` then `jacobian_into` at the tip link
//!   (`Frame::LocalWorldAligned`), the yardstick;
//! - `kj/iiwa14_2pt`: `control::joint_stiffness` on `robots/scenarios/iiwa14_elbow.toml`
//!   (the contact and the elbow point, `paper`): fk, virtual arms, the solve, `K_j` alone;
//! - `step/iiwa14_2pt`, `step_evaluated/iiwa14_2pt`: `control::step` on the same (with the
//!   per-tick boundedness test and eq. 32; the second with the whole evaluation on);
//! - `step/iiwa14_sphere`, `step/iiwa14_box`: a whole tick with one primitive obstacle
//!   (`iiwa14_obstacle.toml`'s post, and a 0.1 m box in its place): distances, selection,
//!   the chosen elbow point, the solve, eq. (32);
//! - `step/iiwa14_mesh10k_track`: a whole tick beside a 9 800-triangle UV-sphere mesh along
//!   a smooth 1 kHz trajectory (joint j at `c_j + 0.4 sin(2 pi 0.2 t + j)`, the geometry
//!   bench's `distances/iiwa14_mesh10k_track` path), one `ControlData` reused as a
//!   controller does;
//! - `step/planar8_pillar`: `planar8_obstacle.toml` (the 432-triangle pillar mesh);
//! - `step/<space>_m<M>_p<P>`: growth, generated chains of M = 8..128 joints with P = 1..4
//!   points (the contact, then points at 1/4, 1/2, 3/4 of the chain).
//!
//! Inputs: configurations near each case's `q` from a fixed-seed LCG, cycled (the mesh case:
//! its trajectory); models, data and inputs are built outside the timed closures, and every
//! input is stepped once before timing. With `CONTROL_STEP_PER_CALL=1` in the environment
//! the bench prints percentiles of single-call times instead (see [`per_call`]).

mod common;

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{Criterion, criterion_group};

use common::Lcg;
use control::{ControlData, ControlModel, ObstaclePolicy, TargetSpec};
use geometry::{Obstacle, ObstacleShape, Scene};
use kinematics::{Frame, LinkPoint, LoadOptions, Robot, TaskSpace, fk, jacobian_into};
use multipoint::Scenario;
use nalgebra::{Matrix6xX, Vector3};

/// Configurations per case, cycled.
const CONFIGURATIONS: usize = 16;

/// Half-width of the perturbation of each joint around a case's `q` [rad].
const SPREAD: f64 = 0.02;

/// Generated chain sizes for the growth cases.
const SIZES: [usize; 5] = [8, 16, 32, 64, 128];

fn robots() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots")
}

/// Configurations within `SPREAD` of `q`.
fn near(q: &[f64], seed: u64) -> Vec<Vec<f64>> {
    let mut rng = Lcg(seed);
    (0..CONFIGURATIONS)
        .map(|_| q.iter().map(|v| v + rng.symmetric(SPREAD)).collect())
        .collect()
}

fn load(name: &str) -> Scenario {
    let path = robots().join("scenarios").join(name);
    Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A benchmark: its id and one call of the timed work (state owned by the closure).
type Case = (String, Box<dyn FnMut()>);

/// A case stepping `model` through `qs` (cycled), toward `q_d`, with evaluation on or off.
fn stepping(
    id: &str,
    model: ControlModel,
    qs: Vec<Vec<f64>>,
    q_d: Vec<f64>,
    evaluate: bool,
) -> Case {
    let mut data = ControlData::new(&model);
    data.set_evaluation(evaluate);
    let qdot = vec![0.0; model.dof()];
    for q in &qs {
        control::step(&model, &mut data, q, &qdot, &q_d).unwrap_or_else(|e| panic!("{id}: {e}"));
    }
    let mut i = 0;
    (
        id.to_owned(),
        Box::new(move || {
            i = (i + 1) % qs.len();
            let c = control::step(&model, &mut data, black_box(&qs[i]), &qdot, &q_d).unwrap();
            black_box(c.tau());
        }),
    )
}

/// The iiwa14 obstacle scenario with its post replaced by `shape` at the same place.
fn iiwa_with(shape: &str) -> Scenario {
    let path = robots().join("scenarios/iiwa14_obstacle.toml");
    let text = std::fs::read_to_string(&path).expect("the shipped scenario");
    let text = text.replacen("sphere = 0.05", shape, 1);
    Scenario::from_toml(&text, &path).expect("a valid variant")
}

/// The yardstick and the headline cases.
fn headline() -> Vec<Case> {
    let mut cases: Vec<Case> = Vec::new();
    let elbow = load("iiwa14_elbow.toml");
    let qs = near(&elbow.q, 0x6969_7761_3134);
    {
        let chain = elbow.chain.clone();
        let qs = qs.clone();
        let mut data = kinematics::Data::new(&chain);
        let mut j = Matrix6xX::zeros(chain.nq());
        let tip = LinkPoint::new(chain.tip(), Vector3::zeros());
        let mut i = 0;
        cases.push((
            "fk_jacobian/iiwa14".to_owned(),
            Box::new(move || {
                i = (i + 1) % qs.len();
                let poses = fk(&chain, &mut data, black_box(&qs[i])).unwrap();
                jacobian_into(&chain, poses, &tip, Frame::LocalWorldAligned, &mut j).unwrap();
                black_box(&j);
            }),
        ));
    }
    {
        let model = elbow.model.clone();
        let qs = qs.clone();
        let mut data = ControlData::new(&model);
        for q in &qs {
            control::joint_stiffness(&model, &mut data, q).unwrap();
        }
        let mut i = 0;
        cases.push((
            "kj/iiwa14_2pt".to_owned(),
            Box::new(move || {
                i = (i + 1) % qs.len();
                black_box(control::joint_stiffness(&model, &mut data, black_box(&qs[i])).unwrap());
            }),
        ));
    }
    cases.push(stepping(
        "step/iiwa14_2pt",
        elbow.model.clone(),
        qs.clone(),
        elbow.q.clone(),
        false,
    ));
    cases.push(stepping(
        "step_evaluated/iiwa14_2pt",
        elbow.model.clone(),
        qs,
        elbow.q.clone(),
        true,
    ));
    for (id, s) in [
        ("step/iiwa14_sphere", load("iiwa14_obstacle.toml")),
        ("step/iiwa14_box", iiwa_with("box = [0.1, 0.1, 0.1]")),
        ("step/planar8_pillar", load("planar8_obstacle.toml")),
    ] {
        let qs = near(&s.q, 0x6f62_7374_3134);
        // Every input picks the obstacle point, so each timed tick solves the same sizes.
        let mut data = ControlData::new(&s.model);
        for q in &qs {
            let c = control::step(&s.model, &mut data, q, &vec![0.0; q.len()], &s.q).unwrap();
            assert_eq!(
                c.chosen_points().len(),
                1,
                "{id}: the policy picks one point"
            );
        }
        cases.push(stepping(id, s.model.clone(), qs, s.q.clone(), false));
    }
    // Issue 16: the same tick as the bare law of eq. (32) and with everything on
    // (transition, tank, URDF torque limits, rate limit, position repulsion, self-motion).
    let s = load("iiwa14_obstacle.toml");
    let qs = near(&s.q, 0x6f62_7374_3134);
    for (id, robot) in [
        ("step_bare/iiwa14_sphere", control::RobotOptions::off()),
        (
            "step_robot/iiwa14_sphere",
            control::RobotOptions {
                position_repulsion: Some(10.0),
                ..control::RobotOptions::robot()
            },
        ),
    ] {
        let model = s.model.clone().with_robot(robot).unwrap();
        cases.push(stepping(id, model, qs.clone(), s.q.clone(), false));
    }
    cases.push(mesh_track());
    cases
}

/// `step/iiwa14_mesh10k_track`: the iiwa with the elbow scenario's contact target, a
/// 9 800-triangle UV sphere of radius 0.2 m as the obstacle (policy within 0.3 m, the row
/// toward it targeted), along the geometry bench's smooth trajectory.
fn mesh_track() -> Case {
    let elbow = load("iiwa14_elbow.toml");
    let robot = Robot::from_urdf_file(robots().join("iiwa14.urdf"), &LoadOptions::default())
        .expect("shipped robot");
    let chain = robot.chain("iiwa_link_0", "iiwa_link_ee").expect("chain");
    let mesh = Obstacle::new("mesh10k", ObstacleShape::uv_sphere(0.2, 50, 100))
        .at(Vector3::new(0.6, 0.1, 0.7), Vector3::new(0.0, 0.0, 0.4));
    let scene = Scene::new(&robot, &chain, &[mesh]).expect("scene");
    let contact = elbow.model.contact();
    let model = ControlModel::builder(chain, TaskSpace::Spatial)
        .contact(
            contact.frame.point.offset,
            contact.frame.rotation,
            TargetSpec::new(contact.target.compliance().clone()),
        )
        .object_compliance(elbow.model.object_compliance().unwrap().clone())
        .obstacles(
            scene,
            ObstaclePolicy::new(0.3, TaskSpace::Spatial),
            TargetSpec::diagonal(&[0.0005]).rows(&[0]),
        )
        .damping(nalgebra::DMatrix::identity(7, 7) * 2.0)
        .build()
        .expect("model");
    let centre = [0.6, 0.5, 0.3, -0.9, 0.2, 0.6, 0.0];
    // One 5 s period at 1 kHz.
    let qs: Vec<Vec<f64>> = (0..5000)
        .map(|k| {
            let t = k as f64 * 1e-3;
            (0..7)
                .map(|j| centre[j] + 0.4 * (std::f64::consts::TAU * 0.2 * t + j as f64).sin())
                .collect()
        })
        .collect();
    stepping(
        "step/iiwa14_mesh10k_track",
        model,
        qs,
        centre.to_vec(),
        false,
    )
}

/// A planar chain of `n` revolute links (about z) of length `1.6 / n` m, named as
/// robots/planar8.urdf (`base_link`, `link1`.., `joint1`..); no inertials or collisions
/// (the solve needs neither).
fn planar_urdf(n: usize) -> String {
    let length = 1.6 / n as f64;
    let mut s = format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"planar{n}\">\n  <link name=\"base_link\"/>\n"
    );
    for i in 1..=n {
        s += &format!("  <link name=\"link{i}\"/>\n");
    }
    for i in 1..=n {
        let (parent, x) = if i == 1 {
            ("base_link".to_owned(), 0.0)
        } else {
            (format!("link{}", i - 1), length)
        };
        s += &format!(
            "  <joint name=\"joint{i}\" type=\"revolute\">\n    <parent link=\"{parent}\"/>\n    \
             <child link=\"link{i}\"/>\n    <origin xyz=\"{x} 0 0\"/>\n    <axis xyz=\"0 0 1\"/>\n    \
             <limit lower=\"-3.1416\" upper=\"3.1416\" effort=\"100\" velocity=\"10\"/>\n  </joint>\n"
        );
    }
    s + "</robot>\n"
}

/// The scenario text of a generated chain of `n` joints with `points` points: the
/// contact, then the first `points - 1` of the links at 1/4, 1/2, 3/4 of the chain, each
/// targeting every task row.
fn chain_scenario(spatial: bool, n: usize, points: usize, urdf: &Path, tip_point: f64) -> String {
    // Base configuration: spatial chains bent at random (±0.8 rad per joint), planar
    // chains curled as planar8_contact.toml (joint1 at 60 deg, then its total turn of
    // 7 x -20 deg spread over the other joints).
    let mut rng = Lcg(0x6368_6169_6e00 ^ n as u64);
    let q: Vec<String> = (1..=n)
        .map(|i| {
            let v = if spatial {
                rng.symmetric(0.8)
            } else if i == 1 {
                std::f64::consts::FRAC_PI_3
            } else {
                -std::f64::consts::PI / 9.0 * 7.0 / (n - 1) as f64
            };
            format!("joint{i} = {v}")
        })
        .collect();
    let (space, object, contact, point) = if spatial {
        (
            "spatial",
            "[0.004, 0.004, 0.002, 0.2, 0.2, 0.2]",
            "[0.002, 0.002, 0.001, 0.1, 0.1, 0.1]",
            "[0.001, 0.001, 0.001, 0.05, 0.05, 0.05]",
        )
    } else {
        (
            "planar",
            "[0.001, 0.005, 0.006]",
            "[0.001, 0.005, 0.005]",
            "[0.001, 0.005, 0.001]",
        )
    };
    let mut s = format!(
        "[robot]\nurdf = {urdf:?}\nbase = \"base_link\"\ntip = \"link{n}\"\n\
         tip_point = [{tip_point}, 0.0, 0.0]\n\n[state]\nq = {{ {} }}\n\n\
         [task]\nspace = \"{space}\"\n\n[object]\ncompliance = {object}\n\n\
         [contact]\ncompliance = {contact}\n",
        q.join(", ")
    );
    for (k, quarter) in [1, 2, 3].into_iter().take(points - 1).enumerate() {
        s += &format!(
            "\n[[point]]\nname = \"p{k}\"\nlink = \"link{}\"\ncompliance = {point}\n",
            n * quarter / 4
        );
    }
    s + "\n[solver]\nmethod = \"paper\"\n"
}

/// Growth over chain size and point count.
fn growth_cases() -> Vec<Case> {
    let dir = std::env::temp_dir().join(format!("multipoint-control-step-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    let mut cases: Vec<Case> = Vec::new();
    for spatial in [true, false] {
        let space = if spatial { "spatial" } else { "planar" };
        for n in SIZES {
            let (urdf, tip_point) = if spatial {
                (robots().join(format!("generated/chain{n}.urdf")), 0.0)
            } else {
                let path = dir.join(format!("planar{n}.urdf"));
                std::fs::write(&path, planar_urdf(n)).expect("write the planar URDF");
                (path, 1.6 / n as f64)
            };
            for points in 1..=4 {
                let text = chain_scenario(spatial, n, points, &urdf, tip_point);
                let path = dir.join(format!("{space}{n}_p{points}.toml"));
                let s = Scenario::from_toml(&text, &path)
                    .unwrap_or_else(|e| panic!("{}: {e}\n{text}", path.display()));
                assert_eq!(s.model.points().len() + 1, points);
                let qs = near(&s.q, 0x6772_6f77 ^ (n as u64) << 8 ^ points as u64);
                let id = format!("step/{space}_m{n}_p{points}");
                cases.push(stepping(&id, s.model.clone(), qs, s.q.clone(), false));
            }
        }
    }
    // The scenarios are loaded. Best effort: a leftover temporary directory is harmless.
    let _ = std::fs::remove_dir_all(&dir);
    cases
}

fn headline_benches(c: &mut Criterion) {
    for (id, mut f) in headline() {
        c.bench_function(&id, |b| b.iter(&mut f));
    }
}

fn growth(c: &mut Criterion) {
    for (id, mut f) in growth_cases() {
        c.bench_function(&id, |b| b.iter(&mut f));
    }
}

/// `CONTROL_STEP_PER_CALL=1`: instead of criterion, times each call on its own
/// (`Instant` around one call, about 1 s of calls per case, at most 20 000) and prints
/// percentiles. On a loaded machine most single calls (microseconds) run within one
/// scheduler time slice, so the low percentiles stay close to the quiet-machine time,
/// while criterion's batch means also count the time the thread waits for a core.
fn per_call() {
    const BUDGET: Duration = Duration::from_secs(1);
    println!("per-call times: id | calls | p10 | median | p90");
    for (id, mut f) in headline().into_iter().chain(growth_cases()) {
        let start = std::time::Instant::now();
        let mut warm = 0u32;
        while warm < 10 || start.elapsed() < BUDGET / 5 {
            f();
            warm += 1;
        }
        let one = start.elapsed() / warm;
        let calls = ((BUDGET.as_nanos() / one.as_nanos().max(1)) as usize).clamp(200, 20_000);
        let mut t: Vec<Duration> = (0..calls)
            .map(|_| {
                let start = std::time::Instant::now();
                f();
                start.elapsed()
            })
            .collect();
        t.sort();
        let at = |p: usize| t[calls * p / 100];
        println!(
            "{id} | {calls} | {:?} | {:?} | {:?}",
            at(10),
            at(50),
            at(90)
        );
    }
}

fn config() -> Criterion {
    // Two cores shared with other work: short runs (the command line may override).
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
}

criterion_group!(
    name = benches;
    config = config();
    targets = headline_benches, growth
);

fn main() {
    if std::env::var_os("CONTROL_STEP_PER_CALL").is_some() {
        per_call();
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
