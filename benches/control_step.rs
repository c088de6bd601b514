//! criterion benchmarks of whole control steps through the facade, ids `<what>/<model>`:
//!
//! - `kinematics/iiwa14_2pt`: `fk` and the two point Jacobians of
//!   `robots/scenarios/iiwa14_elbow.toml` (contact in the task frame, elbow in its frame),
//!   the floor under (2);
//! - `solve_paper/iiwa14_2pt`: `multipoint::solve_points` on the same scenario (fk, virtual
//!   arms, the paper's solve, evaluation) with a reused `Step`;
//! - `control_step/iiwa14_obstacle`, `control_step/planar8_obstacle`: fk,
//!   `Obstacles::update` (distances + selection), `Obstacles::points`, `solve_points`;
//! - `solve_points/<space>_m<M>_p<P>`: `solve_points` on generated chains of M joints with
//!   P points (the contact, then points on the links at 1/4, 1/2, 3/4 of the chain):
//!   spatial `robots/generated/chain<M>.urdf`, planar chains written to a temporary
//!   directory by this bench. (Not `solve_paper/...`: benches/solver.rs owns those ids for
//!   synthetic arms, and criterion would mix the two in `target/criterion`.)
//! - `parts/<model>_<part>`: the sub-steps of the above on their own (fk + virtual arms,
//!   `Problem::new`, validation, the solver, the evaluation, `Obstacles::update`,
//!   `Obstacles::points`, the obstacle cases' `solve_points`), for the breakdown in
//!   benches/README.md.
//!
//! With `CONTROL_STEP_PER_CALL=1` in the environment the bench skips criterion and prints
//! percentiles of single-call times of (1)-(5) instead (see [`per_call`]).
//!
//! Inputs: a few configurations near each scenario's `q` from a fixed-seed LCG, cycled;
//! scenarios, `Step`s, obstacles and inputs are built outside the timed closures, and every
//! input is solved once before timing so that a failing case stops the bench.

mod common;

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{Criterion, criterion_group};

use common::Lcg;
use kinematics::{Frame, fk, jacobian_into};
use multipoint::{Scenario, Step, solve_points};
use nalgebra::Matrix6xX;
use solver::Problem;
use virtual_arm::{Points, VirtualArms, compute_virtual_arms};

/// Configurations per case, cycled.
const CONFIGURATIONS: usize = 16;

/// Half-width of the perturbation of each joint around the scenario's `q` [rad].
const SPREAD: f64 = 0.02;

/// Generated chain sizes for the growth cases.
const SIZES: [usize; 5] = [8, 16, 32, 64, 128];

fn robots() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("robots")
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

/// One solve of `scenario`'s own points at `q`.
fn solve_at(s: &Scenario, name: &str, q: &[f64], step: &mut Step) -> solver::Solution {
    solve_points(
        name,
        &s.chain,
        &s.points,
        s.object_stiffness.as_ref(),
        s.options,
        s.method,
        q,
        step,
    )
    .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// A benchmark: its id and one call of the timed work (state owned by the closure).
type Case = (String, Box<dyn FnMut()>);

/// (1) to (4), the headline cases.
fn headline() -> Vec<Case> {
    let mut cases: Vec<Case> = Vec::new();

    // (1) and (2): the 7-joint arm with the contact and the elbow point.
    let s = load("iiwa14_elbow.toml");
    let name = s.name();
    let qs = near(&s.q, 0x6969_7761_3134);
    let mut step = Step::new(&s.chain, &s.points);
    for q in &qs {
        solve_at(&s, &name, q, &mut step);
    }
    assert_eq!(
        s.points.len(),
        2,
        "iiwa14_elbow has the contact and one point"
    );
    {
        let (s, qs) = (s.clone(), qs.clone());
        let mut data = kinematics::Data::new(&s.chain);
        let mut jacobians = [
            Matrix6xX::zeros(s.chain.nq()),
            Matrix6xX::zeros(s.chain.nq()),
        ];
        let mut i = 0;
        cases.push((
            "kinematics/iiwa14_2pt".to_owned(),
            Box::new(move || {
                i = (i + 1) % qs.len();
                let poses = fk(&s.chain, &mut data, black_box(&qs[i])).unwrap();
                for (p, out) in s.points.iter().zip(&mut jacobians) {
                    jacobian_into(&s.chain, poses, &p.point, Frame::Oriented(p.rotation), out)
                        .unwrap();
                }
                black_box(&jacobians);
            }),
        ));
    }
    let mut i = 0;
    cases.push((
        "solve_paper/iiwa14_2pt".to_owned(),
        Box::new(move || {
            i = (i + 1) % qs.len();
            black_box(solve_at(&s, &name, black_box(&qs[i]), &mut step));
        }),
    ));

    // (3) and (4): a whole control step with obstacles.
    for (id, file, seed) in [
        (
            "control_step/iiwa14_obstacle",
            "iiwa14_obstacle.toml",
            0x6f62_7374_3134,
        ),
        (
            "control_step/planar8_obstacle",
            "planar8_obstacle.toml",
            0x6f62_7374_0008,
        ),
    ] {
        let s = load(file);
        let name = s.name();
        let mut obstacles = s
            .obstacles()
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .expect("the scenario has obstacles");
        let qs = near(&s.q, seed);
        let mut step = Step::new(&s.chain, &s.points);
        let base = s.points.len();
        let mut control_step = move |q: &[f64]| {
            let poses = fk(&s.chain, &mut step.data, q).unwrap();
            obstacles.update(&name, poses).unwrap();
            let points = obstacles.points(&s.points);
            let solution = solve_points(
                &name,
                &s.chain,
                &points,
                s.object_stiffness.as_ref(),
                s.options,
                s.method,
                q,
                &mut step,
            )
            .unwrap_or_else(|e| panic!("{name}: {e}"));
            (solution, points.len())
        };
        // Every input picks the obstacle point, so each timed step solves the same sizes.
        for q in &qs {
            let (_, n) = control_step(q);
            assert_eq!(n, base + 1, "{file}: the policy picks one point");
        }
        let mut i = 0;
        cases.push((
            id.to_owned(),
            Box::new(move || {
                i = (i + 1) % qs.len();
                black_box(control_step(black_box(&qs[i])));
            }),
        ));
    }
    cases
}

fn headline_benches(c: &mut Criterion) {
    for (id, mut f) in headline() {
        c.bench_function(&id, |b| b.iter(&mut f));
    }
}

/// `CONTROL_STEP_PER_CALL=1`: instead of criterion, times each call of (1)-(5) on its own
/// (`Instant` around one call, about 1 s of calls per case, at most 20 000) and prints
/// percentiles. On a loaded machine most single calls (tens of µs) run within one
/// scheduler time slice, so the low percentiles stay close to the quiet-machine time,
/// while criterion's batch means also count the time the thread waits for a core.
fn per_call() {
    const BUDGET: Duration = Duration::from_secs(1);
    println!("per-call times: id | calls | p10 | median | p90");
    for (id, mut f) in headline().into_iter().chain(growth_cases()) {
        // Warm-up, and a first estimate of one call.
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

/// (5): growth over chain size and point count.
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
                let name = s.name();
                assert_eq!(s.points.len(), points);
                let qs = near(&s.q, 0x6772_6f77 ^ (n as u64) << 8 ^ points as u64);
                let mut step = Step::new(&s.chain, &s.points);
                for q in &qs {
                    solve_at(&s, &name, q, &mut step);
                }
                let mut i = 0;
                cases.push((
                    format!("solve_points/{space}_m{n}_p{points}"),
                    Box::new(move || {
                        i = (i + 1) % qs.len();
                        black_box(solve_at(&s, &name, black_box(&qs[i]), &mut step));
                    }),
                ));
            }
        }
    }
    // The scenarios are loaded. Best effort: a leftover temporary directory is harmless.
    let _ = std::fs::remove_dir_all(&dir);
    cases
}

fn growth(c: &mut Criterion) {
    for (id, mut f) in growth_cases() {
        c.bench_function(&id, |b| b.iter(&mut f));
    }
}

/// `Problem::new` exactly as `solve_points` calls it, from arms already computed.
fn problem_from_arms(s: &Scenario, points: &Points, arms: &VirtualArms) -> Problem {
    let (c_star, w) = points.targets();
    let contact_rows = points.row_blocks().last().cloned().unwrap_or(0..0);
    Problem::new(
        arms.j0.clone(),
        arms.j1.clone(),
        arms.a.clone(),
        arms.jm.clone(),
        s.object_stiffness.clone(),
        c_star,
        w,
        contact_rows,
        points.contact.rows.clone(),
        s.options,
    )
    .expect("a valid problem")
}

/// Where the time of (2)-(4) goes: their sub-steps timed on their own, ids
/// `parts/<model>_<part>`.
fn parts(c: &mut Criterion) {
    let s = load("iiwa14_elbow.toml");
    let qs = near(&s.q, 0x6969_7761_3134);
    let mut step = Step::new(&s.chain, &s.points);
    let problems: Vec<Problem> = qs
        .iter()
        .map(|q| {
            let poses = fk(&s.chain, &mut step.data, q).unwrap();
            compute_virtual_arms(&s.chain, poses, &s.points, &mut step.arms).unwrap();
            problem_from_arms(&s, &s.points, &step.arms)
        })
        .collect();
    let stiffnesses: Vec<_> = problems
        .iter()
        .map(|p| {
            solver::solve_with(p, s.method, &mut step.workspace)
                .unwrap()
                .joint_stiffness
        })
        .collect();

    // fk and the virtual arms (J_0, J_1, A, J_m).
    let mut i = 0;
    c.bench_function("parts/iiwa14_2pt_arms", |b| {
        b.iter(|| {
            i = (i + 1) % qs.len();
            let poses = fk(&s.chain, &mut step.data, black_box(&qs[i])).unwrap();
            compute_virtual_arms(&s.chain, poses, &s.points, &mut step.arms).unwrap();
            black_box(&step.arms);
        })
    });
    // Problem::new: the clones of the arms and of K_o, C* and W, and the validation.
    c.bench_function("parts/iiwa14_2pt_problem_new", |b| {
        b.iter(|| black_box(problem_from_arms(&s, &s.points, black_box(&step.arms))))
    });
    // The validation alone (Problem::new runs it, and each solver entry runs it again).
    let mut i = 0;
    c.bench_function("parts/iiwa14_2pt_validate", |b| {
        b.iter(|| {
            i = (i + 1) % problems.len();
            problems[i].validate().unwrap();
        })
    });
    // The solver on a built problem: the paper's fit, then the evaluation.
    let mut i = 0;
    c.bench_function("parts/iiwa14_2pt_solve", |b| {
        b.iter(|| {
            i = (i + 1) % problems.len();
            black_box(solver::solve_with(&problems[i], s.method, &mut step.workspace).unwrap())
        })
    });
    // The evaluation alone (with its own validation and eigen-decomposition of K_j).
    let mut i = 0;
    c.bench_function("parts/iiwa14_2pt_evaluate", |b| {
        b.iter(|| {
            i = (i + 1) % problems.len();
            black_box(solver::evaluate(&problems[i], &stiffnesses[i]).unwrap())
        })
    });

    // The obstacle steps: fk + Obstacles::update, and solve_points on the chosen points.
    for (model, file, seed) in [
        ("iiwa14_obstacle", "iiwa14_obstacle.toml", 0x6f62_7374_3134),
        (
            "planar8_obstacle",
            "planar8_obstacle.toml",
            0x6f62_7374_0008,
        ),
    ] {
        let s = load(file);
        let name = s.name();
        let mut obstacles = s.obstacles().unwrap().expect("the scenario has obstacles");
        let qs = near(&s.q, seed);
        let mut step = Step::new(&s.chain, &s.points);
        let mut i = 0;
        c.bench_function(&format!("parts/{model}_update"), |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                let poses = fk(&s.chain, &mut step.data, black_box(&qs[i])).unwrap();
                obstacles.update(&name, poses).unwrap();
                black_box(&obstacles.selection);
            })
        });
        let poses = fk(&s.chain, &mut step.data, &s.q).unwrap();
        obstacles.update(&name, poses).unwrap();
        let points = obstacles.points(&s.points);
        c.bench_function(&format!("parts/{model}_points"), |b| {
            b.iter(|| black_box(obstacles.points(black_box(&s.points))))
        });
        let mut i = 0;
        c.bench_function(&format!("parts/{model}_solve"), |b| {
            b.iter(|| {
                i = (i + 1) % qs.len();
                black_box(
                    solve_points(
                        &name,
                        &s.chain,
                        &points,
                        s.object_stiffness.as_ref(),
                        s.options,
                        s.method,
                        black_box(&qs[i]),
                        &mut step,
                    )
                    .unwrap(),
                )
            })
        });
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
    targets = headline_benches, parts, growth
);

fn main() {
    if std::env::var_os("CONTROL_STEP_PER_CALL").is_some() {
        per_call();
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
