//! The C API's tick is `control::step`'s, bit for bit: `tests/c/replay.c`, compiled by
//! the system's C compiler against this crate's static library and the committed header,
//! walks every shipped scenario with every method through `mp_step` / `mp_apply` /
//! `mp_set_obstacle_pose` and records inputs and outputs; this test replays the same
//! inputs through the facade's `Scenario` -> `control::step` / `control::apply` and
//! compares each `tau` and `K_j` bit for bit (the same code on the same inputs: no
//! tolerance is right), and the flags exactly. On the scenarios with an obstacle policy
//! it also checks that points came and went during the walk, so the selection's changes
//! are covered.

use std::path::{Path, PathBuf};
use std::process::Command;

use multipoint::Scenario;
use multipoint::control::{self, ControlData};
use multipoint::solver::Method;

/// Ticks per walk: 2.5 s at 1 kHz, two sweeps of the obstacles away and back and a half.
const TICKS: usize = 2500;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The static library cargo built for this test (beside the test binary, in `deps`).
fn static_library() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let deps = exe.parent().unwrap();
    for dir in [deps, deps.parent().unwrap()] {
        let lib = dir.join("libmultipoint_capi.a");
        if lib.exists() {
            return lib;
        }
    }
    panic!(
        "libmultipoint_capi.a is not in {} nor its parent",
        deps.display()
    );
}

/// Compiles `tests/c/replay.c` (C99, warnings as errors) against the static library.
fn compile() -> PathBuf {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("replay");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_owned());
    let status = Command::new(&cc)
        .args([
            "-std=c99",
            "-pedantic",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-O2",
            "-I",
        ])
        .arg(root().join("include"))
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/c/replay.c"))
        .arg(static_library())
        .args(["-lm", "-lpthread", "-ldl", "-lrt", "-lutil", "-o"])
        .arg(&out)
        .status()
        .unwrap_or_else(|e| panic!("the C compiler `{cc}` does not run: {e}"));
    assert!(status.success(), "compiling tests/c/replay.c failed");
    out
}

/// Reads the record's doubles in order.
struct Record(std::vec::IntoIter<f64>);

impl Record {
    fn next(&mut self) -> f64 {
        self.0.next().expect("the record ends early")
    }
    fn take(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.next()).collect()
    }
}

/// Replays one recorded walk; returns how often the number of chosen points changed.
fn check(scenario: &Path, method: Option<Method>, replay: &Path) -> usize {
    let label = format!(
        "{} {}",
        scenario.display(),
        method.map_or("-", |m| m.name())
    );
    let record = Path::new(env!("CARGO_TARGET_TMPDIR")).join("replay.bin");
    let status = Command::new(replay)
        .arg(scenario)
        .arg(method.map_or("-", |m| m.name()))
        .arg(TICKS.to_string())
        .arg(&record)
        .status()
        .unwrap();
    assert!(status.success(), "{label}: the C walk failed");
    let bytes = std::fs::read(&record).unwrap();
    let doubles: Vec<f64> = bytes
        .chunks_exact(8)
        .map(|b| f64::from_ne_bytes(b.try_into().unwrap()))
        .collect();
    let mut r = Record(doubles.into_iter());
    let (n, obstacles, ticks) = (r.next() as usize, r.next() as usize, r.next() as usize);
    assert_eq!(ticks, TICKS);

    let s = Scenario::load(scenario).unwrap();
    let model = s.model_for(method);
    assert_eq!(model.dof(), n, "{label}");
    let names: Vec<String> = model.obstacles().map_or_else(Vec::new, |o| {
        (0..o.scene.obstacle_count())
            .map(|i| o.scene.obstacle_name(i).to_owned())
            .collect()
    });
    assert_eq!(names.len(), obstacles, "{label}");
    let mut data = ControlData::new(&model);
    // The C side's first tick (at q, at rest) and the selection reset that follows it.
    control::step(&model, &mut data, &s.q, &vec![0.0; n], &s.q).unwrap();
    data.reset_selection();

    let mut changes = 0;
    let mut last_chosen = None;
    for tick in 0..ticks {
        let apply = r.next() == 1.0;
        let (q, qdot, q_d) = (r.take(n), r.take(n), r.take(n));
        for name in &names {
            let p: [f64; 3] = r.take(3).try_into().unwrap();
            let rot: [f64; 9] = r.take(9).try_into().unwrap();
            let pose = multipoint_capi::obstacle_pose(&p, &rot)
                .unwrap_or_else(|| panic!("{label} tick {tick}: a pose the C side set"));
            data.set_obstacle_pose(name, &pose).unwrap();
        }
        let c_status = r.next();
        let (c_tau, c_k) = (r.take(n), r.take(n * n));
        let (c_chosen, c_rank, c_realizable, c_bounded) = (r.next(), r.next(), r.next(), r.next());
        let result = if apply {
            control::apply(&model, &mut data, &q, &qdot, &q_d)
        } else {
            control::step(&model, &mut data, &q, &qdot, &q_d)
        };
        let command = match result {
            Ok(c) => c,
            Err(e) => {
                assert_ne!(
                    c_status, 0.0,
                    "{label} tick {tick}: Rust failed ({e}), C did not"
                );
                continue;
            }
        };
        assert_eq!(c_status, 0.0, "{label} tick {tick}: C failed, Rust did not");
        for (j, (c, rust)) in c_tau.iter().zip(command.tau().iter()).enumerate() {
            assert_eq!(
                c.to_bits(),
                rust.to_bits(),
                "{label} tick {tick}: tau[{j}] is {c:e} through C, {rust:e} in Rust"
            );
        }
        let k = command.joint_stiffness();
        for i in 0..n {
            for j in 0..n {
                // Row-major on the C side.
                assert_eq!(
                    c_k[i * n + j].to_bits(),
                    k[(i, j)].to_bits(),
                    "{label} tick {tick}: K_j[{i}][{j}]"
                );
            }
        }
        let chosen = command.chosen_points().len();
        assert_eq!(
            c_chosen, chosen as f64,
            "{label} tick {tick}: chosen points"
        );
        assert_eq!(c_rank, command.rank() as f64, "{label} tick {tick}: rank");
        assert_eq!(
            c_realizable == 1.0,
            command.realizable(),
            "{label} tick {tick}"
        );
        assert_eq!(c_bounded == 1.0, command.bounded(), "{label} tick {tick}");
        if last_chosen.is_some_and(|l| l != chosen) {
            changes += 1;
        }
        last_chosen = Some(chosen);
    }
    assert!(
        r.0.next().is_none(),
        "{label}: the record is longer than its ticks"
    );
    changes
}

#[test]
fn the_c_tick_is_control_step_bit_for_bit_on_every_shipped_scenario() {
    let replay = compile();
    let mut scenarios: Vec<PathBuf> = std::fs::read_dir(root().join("robots/scenarios"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenarios.sort();
    assert!(scenarios.len() >= 7, "the shipped scenarios are found");
    let mut with_policy = 0;
    for scenario in &scenarios {
        let policy = Scenario::load(scenario)
            .unwrap()
            .model
            .obstacles()
            .is_some();
        for method in [None].into_iter().chain(Method::ALL.map(Some)) {
            let changes = check(scenario, method, &replay);
            if policy {
                // A point leaves as the obstacle sweeps away and comes back as it
                // returns (the arm's own swing shifts when): at least leave, come
                // back, leave again, three changes of the chosen set in 2.5 s.
                assert!(
                    changes >= 3,
                    "{}: points came and went only {changes} times",
                    scenario.display()
                );
            }
        }
        with_policy += usize::from(policy);
    }
    assert!(with_policy >= 2, "the obstacle scenarios are among them");
}
