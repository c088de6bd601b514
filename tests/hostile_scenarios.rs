//! Hostile scenario files never panic: the shipped `robots/scenarios/*.toml` mutated
//! thousands of ways, deterministically, each given to `Scenario::from_toml` (with the
//! shipped file's path, so its relative paths still resolve) and, when it loads, to
//! `Scenario::solve(None)`. Every outcome must be an `Err` whose message names the
//! scenario file, or an `Ok`, never a panic. Only `Scenario::from_toml`, `Scenario::load`
//! and `Scenario::solve` are used (the facade's other entry points are being rewritten).
//!
//! The mutations: truncation at evenly spread and at random offsets; lines deleted,
//! duplicated (duplicate keys and tables) and swapped; keys renamed; numbers made huge,
//! tiny, negative, zero, non-finite or of the wrong type; strings emptied or pointed at
//! nothing; arrays emptied, lengthened and nested; values of the wrong type; and
//! combinations of these. Arrays and tables nested 100 000 deep run in a child process
//! (a stack overflow aborts a process, which `catch_unwind` cannot catch), one per case.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::Command;

use multipoint::Scenario;

/// Random mutations per shipped scenario (plus the systematic truncations).
const MUTATIONS: usize = 250;

/// Evenly spread truncation offsets per scenario.
const TRUNCATIONS: usize = 60;

/// Depth of the deep nesting cases [levels].
const DEEP: usize = 100_000;

/// Environment variable that hands the child process its case file.
const CASE_ENV: &str = "MULTIPOINT_HOSTILE_SCENARIO_CASE";

fn scenarios() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/scenarios");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 7, "the shipped scenarios are there");
    files
}

// The seeded generator, so every run mutates the same way.
use testkit::SplitMix64 as Rng;

const NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "1e-308",
    "5e-324",
    "0",
    "-0.0",
    "-1",
    "-1e-9",
    "nan",
    "inf",
    "-inf",
    "1e9",
    "123456789012345678901234567890",
    "0x10",
    "\"1\"",
    "true",
    "[]",
    "[1, 2]",
    "{}",
    "1.",
    "..",
    "",
];

const VALUES: &[&str] = &[
    "\"\"",
    "\"nowhere\"",
    "\"../nowhere.urdf\"",
    "\"link4\"",
    "\"base_link\"",
    "\"joint1\"",
    "\"spatial\"",
    "\"planar\"",
    "\"exact\"",
    "\"free-end\"",
    "\"active-stiffness\"",
    "\"paper\"",
    "\"bogus\"",
    "[]",
    "[[]]",
    "[0.0]",
    "[1e308, 1e308, 1e308]",
    "[nan, nan, nan]",
    "[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]",
    "{}",
    "{ joint1 = nan }",
    "{ ghost = 1.0 }",
    "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]",
    "[[1.0, 2.0], [3.0]]",
    "0",
    "-1",
    "true",
    "\"\\u0000\"",
];

const KEYS: &[&str] = &[
    "urdf",
    "base",
    "tip",
    "tip_point",
    "q",
    "space",
    "rpy",
    "compliance",
    "weight",
    "name",
    "link",
    "offset",
    "rows",
    "mesh",
    "box",
    "sphere",
    "cylinder",
    "xyz",
    "within",
    "method",
    "rank_tolerance",
    "duration",
    "dt",
    "damping",
    "at",
    "value",
    "start",
    "bogus",
];

fn floor(text: &str, mut at: usize) -> usize {
    at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

/// One random mutation of `text`.
fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let n = lines.len();
    match rng.below(10) {
        0 => {
            let mut s = text.to_owned();
            s.truncate(floor(text, rng.below(text.len())));
            return s;
        }
        1 => {
            lines.remove(rng.below(n));
        }
        2 => {
            let i = rng.below(n);
            let line = lines[i].clone();
            lines.insert(i, line);
        }
        3 => lines.swap(rng.below(n), rng.below(n)),
        4 => {
            // Replace one number.
            let i = rng.below(n);
            let line = &lines[i];
            let at: Vec<usize> = line
                .char_indices()
                .filter(|&(k, c)| {
                    (c.is_ascii_digit() || c == '-')
                        && (k == 0 || !line.as_bytes()[k - 1].is_ascii_alphanumeric())
                })
                .map(|(k, _)| k)
                .collect();
            if let Some(&k) = at.get(rng.below(at.len())) {
                let end = line[k..]
                    .find(|c: char| !(c.is_ascii_alphanumeric() || "+-.".contains(c)))
                    .map_or(line.len(), |e| k + e);
                let mut l = line.clone();
                let number = *rng.pick(NUMBERS);
                l.replace_range(k..end, number);
                lines[i] = l;
            }
        }
        5 => {
            // Replace a whole value.
            let i = rng.below(n);
            if let Some(eq) = lines[i].find(" = ") {
                let key = lines[i][..eq].to_owned();
                lines[i] = format!("{key} = {}", rng.pick(VALUES));
            }
        }
        6 => {
            // Rename a key, or bring in a key from elsewhere.
            let i = rng.below(n);
            if let Some(eq) = lines[i].find(" = ") {
                let value = lines[i][eq..].to_owned();
                lines[i] = format!("{}{value}", rng.pick(KEYS));
            }
        }
        7 => {
            // Rename or duplicate a table header.
            let headers: Vec<usize> = (0..n).filter(|&i| lines[i].starts_with('[')).collect();
            if let Some(&i) = headers.get(rng.below(headers.len())) {
                let t = *rng.pick(&[
                    "[robot]",
                    "[state]",
                    "[task]",
                    "[object]",
                    "[contact]",
                    "[[point]]",
                    "[[obstacle]]",
                    "[obstacle_policy]",
                    "[solver]",
                    "[simulation]",
                    "[[simulation.force]]",
                    "[bogus]",
                    "[robot.urdf]",
                    "[[robot]]",
                ]);
                if rng.below(2) == 0 {
                    lines[i] = t.to_owned();
                } else {
                    lines.insert(i, t.to_owned());
                }
            }
        }
        8 => {
            // A stray character.
            let i = rng.below(n);
            let c = *rng.pick(&['\0', '"', '[', ']', '{', '}', '=', '#', '\\', '\u{feff}']);
            let at = floor(&lines[i], rng.below(lines[i].len() + 1));
            lines[i].insert(at, c);
        }
        _ => {
            let mut s = text.to_owned();
            for _ in 0..2 + rng.below(2) {
                s = mutate(&s, rng);
            }
            return s;
        }
    }
    lines.join("\n")
}

/// Loads and solves; `Err(rule)` when an error does not name the scenario file.
fn exercise(text: &str, path: &Path) -> Result<bool, String> {
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    match Scenario::from_toml(text, path) {
        Err(e) => {
            let msg = e.to_string();
            if msg.contains(&name) {
                Ok(false)
            } else {
                Err(format!("load error does not name {name}: {msg}"))
            }
        }
        Ok(scenario) => match scenario.solve(None) {
            Ok(_) => Ok(true),
            Err(e) => {
                // A solve error need not name the file, but must say something.
                if e.to_string().is_empty() {
                    Err("solve error with an empty message".into())
                } else {
                    Ok(true)
                }
            }
        },
    }
}

#[test]
fn mutated_scenarios_never_panic() {
    let panics = testkit::PanicLog::install();
    let mut broken = Vec::new();
    let (mut loaded, mut refused) = (0usize, 0usize);
    for (k, path) in scenarios().iter().enumerate() {
        let text = std::fs::read_to_string(path).unwrap();
        let mut cases: Vec<(String, String)> = (0..TRUNCATIONS)
            .map(|i| {
                let cut = floor(&text, i * text.len() / TRUNCATIONS);
                (format!("cut at {cut}"), text[..cut].to_owned())
            })
            .collect();
        let mut rng = Rng::new(0x5ce7_a710 + k as u64);
        cases.extend((0..MUTATIONS).map(|m| (format!("mutation {m}"), mutate(&text, &mut rng))));
        for (what, case) in cases {
            match catch_unwind(AssertUnwindSafe(|| exercise(&case, path))) {
                Ok(Ok(true)) => loaded += 1,
                Ok(Ok(false)) => refused += 1,
                Ok(Err(rule)) => broken.push(format!("{}: {what}: {rule}", path.display())),
                Err(_) => {
                    let place = panics.last();
                    broken.push(format!(
                        "{}: {what}: PANIC {place}\n--- input ---\n{case}\n---",
                        path.display()
                    ));
                }
            }
        }
    }
    let _ = std::panic::take_hook();
    assert!(
        broken.is_empty(),
        "{} cases broke a rule:\n{}",
        broken.len(),
        broken.join("\n")
    );
    println!("hostile scenarios: {loaded} loaded and solved, {refused} refused, no panic");
    // The mutations must reach both outcomes, or they test less than they claim.
    assert!(
        loaded > 100 && refused > 100,
        "{loaded} loaded, {refused} refused"
    );
}

/// A scenario with a value nested `DEEP` levels (arrays, inline tables, dotted tables).
fn deep_cases(text: &str) -> Vec<(&'static str, String)> {
    vec![
        (
            "nested arrays",
            text.replacen(
                "tip_point = [0.2, 0.0, 0.0]",
                &format!("tip_point = {}0.2{}", "[".repeat(DEEP), "]".repeat(DEEP)),
                1,
            ),
        ),
        (
            "nested inline tables",
            text.replacen(
                "[state]\n",
                &format!(
                    "[state]\nx = {}1{}\n",
                    "{ a = ".repeat(DEEP),
                    " }".repeat(DEEP)
                ),
                1,
            ),
        ),
        (
            "dotted table header",
            format!("{text}\n[{}]\n", vec!["a"; DEEP].join(".")),
        ),
    ]
}

/// Runs each deeply nested case in a child process (this test binary, running only
/// `deep_case_child`), so that a stack overflow, which aborts, is reported, not fatal.
#[test]
fn deeply_nested_scenarios_never_crash() {
    let path = scenarios()
        .into_iter()
        .find(|p| p.ends_with("planar8_contact.toml"))
        .unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let dir = std::env::temp_dir().join(format!("multipoint-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut crashed = Vec::new();
    for (what, case) in deep_cases(&text) {
        let file = dir.join("case.toml");
        std::fs::write(&file, &case).unwrap();
        let out = Command::new(std::env::current_exe().unwrap())
            .args(["--exact", "deep_case_child", "--ignored", "--nocapture"])
            .env(CASE_ENV, &file)
            .env("MULTIPOINT_HOSTILE_SCENARIO_PATH", &path)
            .output()
            .unwrap();
        if !out.status.success() {
            let stderr = String::from_utf8_lossy(&out.stderr);
            let tail: Vec<&str> = stderr.lines().rev().take(12).collect();
            crashed.push(format!(
                "{what}: {} ({})",
                out.status,
                tail.into_iter().rev().collect::<Vec<_>>().join("\n")
            ));
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    assert!(crashed.is_empty(), "{}", crashed.join("\n\n"));
}

/// The child of `deeply_nested_scenarios_never_crash`: one case, must not panic.
#[test]
#[ignore = "run by deeply_nested_scenarios_never_crash in a child process"]
fn deep_case_child() {
    let case = std::env::var(CASE_ENV).expect("run by deeply_nested_scenarios_never_crash");
    let path = PathBuf::from(std::env::var("MULTIPOINT_HOSTILE_SCENARIO_PATH").unwrap());
    let text = std::fs::read_to_string(case).unwrap();
    let outcome = exercise(&text, &path);
    assert!(outcome.is_ok(), "{outcome:?}");
}
