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

/// `replay.c`'s `mp_options.command` text for `variant` on a chain of `n` joints (the
/// same text, so that both sides build the same options).
fn command_text(variant: &str, n: usize) -> String {
    match variant {
        "limits" => {
            let limits: Vec<&str> = (0..n).map(|j| if j % 2 == 1 { "1000" } else { "3" }).collect();
            format!(
                "preset = \"robot\"\ntorque_rate_limit = 200\nposition_margin = 2.9\nposition_repulsion = 5\ntorque_limit = [{}]\n",
                limits.join(", ")
            )
        }
        "wrench" => {
            "tank = true\ntank_initial = 0\ntank_fill = 0.1\ncontact_detection = \"wrench\"\ncontact_make = 5\ncontact_lose = 2\n".into()
        }
        other => panic!("no command variant {other}"),
    }
}

/// What a replayed walk saw, for the test's coverage checks.
#[derive(Debug, Default)]
struct Seen {
    /// Changes of the number of chosen points.
    changes: usize,
    /// Ticks with a saturated joint, with the tank holding back, out of contact, with a
    /// joint near a position limit.
    saturated: usize,
    held_back: usize,
    free: usize,
    near: usize,
}

/// Compares a C value with Rust's bit for bit.
fn same(label: &str, what: &str, c: f64, rust: f64) {
    assert_eq!(
        c.to_bits(),
        rust.to_bits(),
        "{label}: {what} is {c:e} through C, {rust:e} in Rust"
    );
}

/// Replays one recorded walk.
fn check(scenario: &Path, method: Option<Method>, variant: Option<&str>, replay: &Path) -> Seen {
    let label = format!(
        "{} {} {}",
        scenario.display(),
        method.map_or("-", |m| m.name()),
        variant.unwrap_or("")
    );
    let record = Path::new(env!("CARGO_TARGET_TMPDIR")).join("replay.bin");
    let status = Command::new(replay)
        .arg(scenario)
        .arg(method.map_or("-", |m| m.name()))
        .arg(TICKS.to_string())
        .arg(&record)
        .args(variant)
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
    let mut model = s.model_for(method);
    if let Some(v) = variant {
        let robot = multipoint::command::robot_options_from_toml(&command_text(v, n), "C")
            .unwrap_or_else(|e| panic!("{label}: {e}"));
        model = model.with_robot(robot).unwrap();
    }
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

    let mut seen = Seen::default();
    let mut last_chosen = None;
    for tick in 0..ticks {
        let apply = r.next() == 1.0;
        let (q, qdot, q_d) = (r.take(n), r.take(n), r.take(n));
        let contact = r.next() == 1.0;
        let force = r.take(3);
        let (period, restart) = (r.next(), r.next() == 1.0);
        data.set_contact(contact);
        data.set_measured_force(&force).unwrap();
        data.set_period(period).unwrap();
        if restart {
            data.restart();
        }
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
        let c_kg = r.take(n * n);
        let (c_tank, c_held, c_saturated, c_near, c_contact, c_self) =
            (r.next(), r.next(), r.next(), r.next(), r.next(), r.next());
        let (c_saturation, c_near_joint) = (r.take(n), r.take(n));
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
        let at = format!("{label} tick {tick}");
        for (j, (c, rust)) in c_tau.iter().zip(command.tau().iter()).enumerate() {
            same(&at, &format!("tau[{j}]"), *c, *rust);
        }
        let (k, kg) = (command.joint_stiffness(), command.target_stiffness());
        for i in 0..n {
            for j in 0..n {
                // Row-major on the C side.
                same(&at, &format!("K_j[{i}][{j}]"), c_k[i * n + j], k[(i, j)]);
                same(&at, &format!("K_g[{i}][{j}]"), c_kg[i * n + j], kg[(i, j)]);
            }
        }
        same(
            &at,
            "tank level",
            c_tank,
            command.tank_level().unwrap_or(f64::NAN),
        );
        assert_eq!(c_held == 1.0, command.held_back(), "{at}: held back");
        assert_eq!(c_saturated == 1.0, command.saturated(), "{at}: saturated");
        assert_eq!(c_contact == 1.0, command.in_contact(), "{at}: in contact");
        assert_eq!(c_self, command.self_motion_directions() as f64, "{at}");
        for (j, (c, rust)) in c_saturation
            .iter()
            .zip(command.saturation().iter())
            .enumerate()
        {
            same(&at, &format!("saturation[{j}]"), *c, *rust);
        }
        let near = command.near_position_limit();
        for (j, (c, rust)) in c_near_joint.iter().zip(near).enumerate() {
            assert_eq!(*c == 1.0, *rust, "{at}: near_position_limit[{j}]");
        }
        assert_eq!(c_near == 1.0, near.iter().any(|x| *x), "{at}: near a limit");
        seen.saturated += usize::from(command.saturated());
        seen.held_back += usize::from(command.held_back());
        seen.free += usize::from(!command.in_contact());
        seen.near += usize::from(c_near == 1.0);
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
            seen.changes += 1;
        }
        last_chosen = Some(chosen);
    }
    assert!(
        r.0.next().is_none(),
        "{label}: the record is longer than its ticks"
    );
    seen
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
    let (mut with_policy, mut near, mut held_back) = (0, 0, 0);
    for scenario in &scenarios {
        let policy = Scenario::load(scenario)
            .unwrap()
            .model
            .obstacles()
            .is_some();
        for method in [None].into_iter().chain(Method::ALL.map(Some)) {
            let changes = check(scenario, method, None, &replay).changes;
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
        // The real robot's options set through `mp_options.command`, with the file's
        // method: the limits (saturation, near-limit flags, the tank of the robot preset)
        // and the contact decided from the measured force.
        let limits = check(scenario, None, Some("limits"), &replay);
        // 3 N m on every other joint, at 0.2 N m per tick: the walk's torques exceed it.
        assert!(
            limits.saturated > 0,
            "{}: nothing saturated",
            scenario.display()
        );
        // A margin of 2.9 rad reaches every joint with limits tighter than +-2.9 rad
        // once it swings; the test only needs one tick of it somewhere.
        near += limits.near;
        let wrench = check(scenario, None, Some("wrench"), &replay);
        // The force is 0 .. 8 N against thresholds 2 / 5 N: the contact is lost on
        // part of every 0.7 s period.
        assert!(
            wrench.free > 0,
            "{}: the contact was never lost",
            scenario.display()
        );
        held_back += limits.held_back + wrench.held_back;
    }
    assert!(with_policy >= 2, "the obstacle scenarios are among them");
    assert!(near > 0, "no joint came near a position limit on any walk");
    // The tank held a change back somewhere (the contact lost at a displacement): the
    // flag is reached, not only its default.
    assert!(held_back > 0, "the tank never held a change back");
}
