//! Issue 16 through the scenario file: the object taken away and put back
//! (`[simulation] object_removed`) on the shipped scenarios, planar and spatial, with and
//! without obstacle points, the contact told or measured; its checks at load; and the
//! summary's modes with the self-motion stiffness the controller applies.

use multipoint::{Error, Outcome, Scenario};

fn path(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots/scenarios")
        .join(name)
}

/// The shipped scenario `name` with each `(from, to)` replaced once (each must be there),
/// `simulation` added to its `[simulation]` section and `command` as its `[command]`.
fn variant(name: &str, edits: &[(&str, &str)], simulation: &str, command: &str) -> String {
    let mut text = std::fs::read_to_string(path(name)).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "test setup: '{from}' not in {name}");
        text = text.replacen(from, to, 1);
    }
    let text = text.replacen(
        "[simulation]\n",
        &format!("[simulation]\n{simulation}\n"),
        1,
    );
    format!("{text}\n[command]\n{command}\n")
}

fn load(name: &str, text: &str) -> Scenario {
    Scenario::from_toml(text, &path(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The largest `|q - q_d|_inf` over the records in `[a, b)` \[s\] (`q_d` the scenario's
/// configuration, where the run starts at rest).
fn max_error(s: &Scenario, out: &Outcome, a: f64, b: f64) -> f64 {
    errors(s, out)
        .filter(|(t, _)| *t >= a && *t < b)
        .map(|(_, e)| e)
        .fold(0.0, f64::max)
}

fn errors<'a>(s: &'a Scenario, out: &'a Outcome) -> impl Iterator<Item = (f64, f64)> + 'a {
    out.trace.time.iter().zip(&out.trace.q).map(|(t, q)| {
        let e = q
            .iter()
            .zip(&s.q)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        (*t, e)
    })
}

/// The object is taken away at t = 1 s and put back at 2 s, the 10 N push at the contact
/// going and coming with it (it pushes on the object). In contact the push holds the arm
/// off `q_d`; while the object is away the stiffness moves (continuously, through the
/// tank) to the free arm's, which holds `q_d` in every direction, so the arm settles back
/// there with no growing oscillation; once the object is back the push presses it again.
/// The bounds are those of `crates/control/tests/robot.rs`, whose runs have the same
/// timing and gains (B_j = 1 N m s/rad planar, 5 N m s/rad on the iiwa; the tank with 1 J
/// of 5): the free arm's softest direction has the floor's stiffness, a tenth of the
/// targets' mean, and is the slowest to settle.
#[test]
fn the_arm_settles_at_q_d_while_the_object_is_removed() {
    const TANK: &str = "tank = true\ntank_initial = 1.0\ntank_max = 5.0\n";
    const WRENCH: &str = "contact_detection = \"wrench\"\ncontact_make = 1.0\ncontact_lose = 0.3\n";
    let planar_push = ("", "");
    let spatial_push = (
        "value = [10.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
        "value = [0.0, 0.0, -10.0, 0.0, 0.0, 0.0]",
    );
    // (scenario, its push's point, its damping line, B_j, the push, measured force)
    let cases = [
        (
            "planar8_contact.toml",
            "",
            "damping = 0.5",
            "1.0",
            planar_push,
            false,
        ),
        (
            "planar8_obstacle.toml",
            "at = \"near_pillar\"",
            "damping = \"modal\"",
            "1.0",
            planar_push,
            true,
        ),
        (
            "iiwa14_elbow.toml",
            "at = \"elbow\"",
            "damping = \"modal\"",
            "5.0",
            spatial_push,
            false,
        ),
        (
            "iiwa14_obstacle.toml",
            "at = \"near_post\"",
            "damping = \"modal\"",
            "5.0",
            spatial_push,
            true,
        ),
    ];
    for (name, at, damping_line, b, push, wrench) in cases {
        let mut edits = vec![
            ("duration = 2.0", "duration = 3.0".to_owned()),
            (damping_line, format!("damping = {b}")),
        ];
        if !at.is_empty() {
            edits.push((at, "at = \"contact\"".to_owned()));
        }
        if !push.0.is_empty() {
            edits.push((push.0, push.1.to_owned()));
        }
        let edits: Vec<(&str, &str)> = edits.iter().map(|(a, b)| (*a, b.as_str())).collect();
        let command = if wrench {
            format!("{TANK}{WRENCH}")
        } else {
            TANK.to_owned()
        };
        let text = variant(
            name,
            &edits,
            "object_removed = [{ from = 1.0, until = 2.0 }]",
            &command,
        );
        let s = load(name, &text);
        let out = s.simulate(None, |_| {}).unwrap();
        let pressed = max_error(&s, &out, 0.9, 1.0);
        assert!(
            pressed > 1e-3,
            "{name}: the push displaces the arm ({pressed})"
        );
        // Away: decaying toward q_d (the error at least halves from [1.4, 1.6) s to
        // [1.7, 2) s) and down to a quarter of the pressed displacement.
        let (late, later) = (max_error(&s, &out, 1.4, 1.6), max_error(&s, &out, 1.7, 2.0));
        assert!(
            later <= 0.5 * late + 1e-9 && later < 0.25 * pressed,
            "{name}: free arm error {late} then {later} (pressed {pressed})"
        );
        // Back: near the pressed equilibrium again, its distance from the final state
        // shrinking.
        let last = errors(&s, &out).last().unwrap().1;
        println!(
            "{name}: |q - q_d| pressed {pressed:.3e}, away {late:.3e} then {later:.3e}, back {last:.3e} rad; contact changes {:?}",
            out.summary.command.contact_changes
        );
        let spread = |a: f64, b: f64| {
            errors(&s, &out)
                .filter(|(t, _)| *t >= a && *t < b)
                .map(|(_, e)| (e - last).abs())
                .fold(0.0, f64::max)
        };
        let (again, end) = (spread(2.4, 2.7), spread(2.7, 3.0));
        assert!(
            end <= again + 1e-9 && (last - pressed).abs() < 0.2 * pressed,
            "{name}: object back: spread {again} then {end}, error {last} (pressed {pressed})"
        );
        // The removed object exerts nothing on the record.
        for (t, f) in out.trace.time.iter().zip(&out.trace.contact_force) {
            if (1.0..2.0).contains(t) {
                assert_eq!(f.amax(), 0.0, "{name}: contact force at {t} s");
            }
        }
        // summary.json says when the controller saw the contact lost and made again: told
        // at the first sample of each change, or from the force at once when it drops to
        // zero (below contact_lose) and within the pressed window once it is back (above
        // contact_make, before the window that checks the pressed state).
        let dt = s.file.simulation.as_ref().unwrap().dt.unwrap();
        let changes = &out.summary.command.contact_changes;
        let lost = changes
            .iter()
            .find(|c| !c.in_contact && c.time >= 1.0)
            .unwrap_or_else(|| panic!("{name}: the loss is seen: {changes:?}"));
        assert!(lost.time < 1.0 + 1.5 * dt, "{name}: {changes:?}");
        let made = changes.last().unwrap();
        assert!(made.in_contact && made.time >= 2.0, "{name}: {changes:?}");
        if wrench {
            assert!(made.time < 2.4, "{name}: {changes:?}");
        } else {
            assert!(made.time < 2.0 + 1.5 * dt, "{name}: {changes:?}");
            assert_eq!(changes.len(), 2, "{name}: {changes:?}");
        }
        let json = serde_json::to_value(&out.summary).unwrap();
        assert_eq!(
            json["command"]["contact_changes"][changes.len() - 1]["in_contact"],
            serde_json::Value::Bool(true),
            "{name}"
        );
    }
}

/// Bad `[simulation] object_removed` entries are refused at load, naming the file, the
/// line and the key.
#[test]
fn object_removed_is_checked_at_load() {
    let bad = [
        (
            "planar8_contact.toml",
            "object_removed = [{ from = 1.0, until = 0.5 }]",
            "until = 0.5 s must be after from = 1 s",
        ),
        (
            "planar8_contact.toml",
            "object_removed = [{ from = 1.0, until = 2.0 }, { from = 1.5 }]",
            "#2: from = 1.5 s is before #1 puts the object back",
        ),
        (
            "planar8_contact.toml",
            "object_removed = [{ from = -1.0 }]",
            "from = -1 s must be finite and >= 0",
        ),
        (
            "planar8_free_end.toml",
            "object_removed = [{ from = 1.0 }]",
            "applies only with an [object]",
        ),
    ];
    for (name, line, expected) in bad {
        let text = variant(name, &[], line, "");
        let e = Scenario::from_toml(&text, &path(name)).expect_err(line);
        let msg = e.to_string();
        let at = text
            .lines()
            .position(|l| l.starts_with("object_removed"))
            .unwrap()
            + 1;
        match &e {
            Error::Field {
                file, line, field, ..
            } => {
                assert!(file.ends_with(name), "{msg}");
                assert_eq!(*line, Some(at), "{msg}");
                assert_eq!(field, "[simulation] object_removed", "{msg}");
            }
            other => panic!("{line}: {other}"),
        }
        assert!(msg.contains(expected), "{msg}");
    }
    // A misspelt key of an entry is the parser's error, with its line.
    let text = variant(
        "planar8_contact.toml",
        &[],
        "object_removed = [{ form = 1.0 }]",
        "",
    );
    let msg = Scenario::from_toml(&text, &path("planar8_contact.toml"))
        .expect_err("unknown key")
        .to_string();
    assert!(
        msg.contains("form") && msg.contains("object_removed"),
        "{msg}"
    );
}

/// The summary's modes are those of the stiffness the controller applies: on the 8-link
/// two-point case `paper`'s `K_j` leaves the closed chain a direction without stiffness
/// (a neutral mode), and the self-motion stiffness (`[command] self_motion_stiffness`)
/// fills exactly those directions (`crates/control/tests/robot.rs`), so with it the
/// linearised chain has none.
#[test]
fn the_summary_modes_count_the_self_motion_stiffness() {
    let name = "planar8_two_point.toml";
    let short = [("duration = 2.0", "duration = 0.01")];
    let off = load(name, &variant(name, &short, "", ""));
    let on = load(
        name,
        &variant(name, &short, "", "self_motion_stiffness = \"default\""),
    );
    let neutral = |s: &Scenario| {
        let out = s.simulate(None, |_| {}).unwrap();
        (
            out.summary.settling.neutral_modes,
            out.summary.time_constant,
        )
    };
    let (without, tau_off) = neutral(&off);
    let (with, tau_on) = neutral(&on);
    println!(
        "neutral modes: {without} without, {with} with the self-motion stiffness; time constants {tau_off:?} s, {tau_on:?} s"
    );
    assert!(without >= 1, "paper's K_j leaves a direction: {without}");
    assert_eq!(with, 0, "the self-motion stiffness fills it");
    assert!(tau_off.is_some() && tau_on.is_some());
}
