//! Hostile input never panics: the shipped robots (`robots/*.urdf`, real arms among them)
//! mutated thousands of ways, deterministically, each loaded and then driven through
//! every chain the result has (root to every link), fk and a Jacobian. Every outcome must
//! be an `Err` whose message names the file and a line (`<string>:LINE:`), or an `Ok`
//! whose warnings each have a line, never a panic. The mutations: truncation at evenly
//! spread and at random offsets; tags renamed, swapped and unclosed; numbers made huge,
//! subnormal, non-finite, hexadecimal, empty or malformed; attribute values emptied or
//! given the wrong type; elements duplicated; stray control and non-XML characters;
//! elements nested 100 000 deep; and combinations of these.

mod common;

use std::panic::{AssertUnwindSafe, catch_unwind};

use kinematics::{Data, Frame, LinkPoint, LoadOptions, Robot, fk, jacobian};
use nalgebra::Vector3;

/// The shipped URDFs mutated here (repository root relative).
const SOURCES: &[&str] = &[
    "robots/iiwa14.urdf",
    "robots/ur5.urdf",
    "robots/planar8.urdf",
    "robots/planar3.urdf",
    "robots/tree_mimic.urdf",
    "robots/generated/chain8.urdf",
];

/// Random mutations per source file (plus the systematic truncations).
const MUTATIONS: usize = 600;

/// Evenly spread truncation offsets per source file.
const TRUNCATIONS: usize = 200;

/// Depth of the deep nesting cases [elements]: the 100 000-link test's size.
const DEEP: usize = 100_000;

/// The deepest nesting the crate reads, as TinyXML2 (`TINYXML2_MAX_ELEMENT_DEPTH` = 500
/// counts the document and each open element; reaching it is an error) [elements]: the
/// robot element plus 497 more. Checked against urdfdom 6: 497 load, 498 are refused.
const DEEPEST_READ: usize = 498;

// The seeded generator, so every run mutates the same way.
use testkit::SplitMix64 as Rng;

const TAGS: &[&str] = &[
    "robot",
    "link",
    "joint",
    "origin",
    "axis",
    "limit",
    "mimic",
    "parent",
    "child",
    "inertial",
    "mass",
    "inertia",
    "visual",
    "collision",
    "geometry",
    "mesh",
    "box",
    "sphere",
    "cylinder",
    "dynamics",
    "material",
    "xacro:include",
    "plane",
    "a",
];

const NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "1e400",
    "-1e400",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "infinity",
    "1e-320",
    "0",
    "-0",
    "99999999999999999999999",
    "0x10",
    "",
    " ",
    "1.2.3",
    "1,2",
    "1 2 3 4 5",
    "--1",
    "+",
    ".",
    "e5",
    "1e",
    "${pi}",
    "$(arg x)",
];

const VALUES: &[&str] = &[
    "",
    " ",
    "abc",
    "3",
    "-1",
    "revolute",
    "fixed",
    "floating",
    "planar",
    "spherical",
    "continuous",
    "prismatic",
    "hinge",
    "base_link",
    "link1",
    "joint1",
    "package://",
    "\u{7f}",
    "a b c",
    "0 0 0",
    "0 0 0 0",
];

/// Byte offsets of the starts of every match of `pat`.
fn starts(text: &str, pat: &str) -> Vec<usize> {
    text.match_indices(pat).map(|(i, _)| i).collect()
}

/// The char boundary at or before `at`.
fn floor(text: &str, mut at: usize) -> usize {
    at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at
}

/// One random mutation of `text`.
fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut s = text.to_owned();
    match rng.below(10) {
        0 => s.truncate(floor(&s, rng.below(s.len()))),
        1 => {
            // Rename a tag (opening or closing).
            let at = starts(&s, "<");
            let i = *rng.pick(&at) + 1;
            let i = if s[i..].starts_with('/') { i + 1 } else { i };
            let end = s[i..]
                .find(|c: char| c.is_whitespace() || c == '>' || c == '/')
                .map_or(s.len(), |e| i + e);
            let tag = *rng.pick(TAGS);
            s.replace_range(i..end, tag);
        }
        2 => {
            // Swap two tags' names everywhere.
            let (a, b) = (*rng.pick(TAGS), *rng.pick(TAGS));
            s = s
                .replace(&format!("<{a}"), "<\u{1}")
                .replace(&format!("<{b}"), &format!("<{a}"))
                .replace("<\u{1}", &format!("<{b}"));
        }
        3 => {
            // Replace one number.
            let at: Vec<usize> = s
                .char_indices()
                .filter(|&(i, c)| {
                    (c.is_ascii_digit() || c == '-')
                        && (i == 0 || !s.as_bytes()[i - 1].is_ascii_alphanumeric())
                })
                .map(|(i, _)| i)
                .collect();
            if let Some(&i) = at.get(rng.below(at.len())) {
                let end = s[i..]
                    .find(|c: char| !(c.is_ascii_alphanumeric() || "+-.".contains(c)))
                    .map_or(s.len(), |e| i + e);
                let number = *rng.pick(NUMBERS);
                s.replace_range(i..end, number);
            }
        }
        4 => {
            // Empty or retype one attribute value.
            let at = starts(&s, "=\"");
            if let Some(&i) = at.get(rng.below(at.len()))
                && let Some(end) = s[i + 2..].find('"')
            {
                let value = *rng.pick(VALUES);
                s.replace_range(i + 2..i + 2 + end, value);
            }
        }
        5 => {
            // Duplicate an element (a link or joint, with its body).
            let tag = *rng.pick(&["<link", "<joint", "<axis", "<origin", "<limit", "<mimic"]);
            let at = starts(&s, tag);
            if let Some(&i) = at.get(rng.below(at.len())) {
                let close = format!("</{}>", &tag[1..]);
                let end = s[i..]
                    .find(&close)
                    .map(|e| i + e + close.len())
                    .or_else(|| s[i..].find("/>").map(|e| i + e + 2))
                    .unwrap_or(s.len());
                let copy = s[i..end].to_owned();
                s.insert_str(end, &copy);
            }
        }
        6 => {
            // A stray character somewhere.
            let c = *rng.pick(&[
                '\0', '\u{1}', '\u{fffe}', '<', '>', '&', '"', '\'', '\u{2028}',
            ]);
            let at = floor(&s, rng.below(s.len()));
            s.insert(at, c);
        }
        7 => {
            // Drop a closing tag.
            let at = starts(&s, "</");
            if let Some(&i) = at.get(rng.below(at.len())) {
                let end = s[i..].find('>').map_or(s.len(), |e| i + e + 1);
                s.replace_range(i..end, "");
            }
        }
        8 => {
            // Delete a random span.
            let a = floor(&s, rng.below(s.len()));
            let b = floor(&s, a + rng.below(200));
            s.replace_range(a..b, "");
        }
        _ => {
            // Two or three of the above.
            for _ in 0..2 + rng.below(2) {
                s = mutate(&s, rng);
            }
        }
    }
    s
}

/// Text nested `depth` elements deep at `at` (a byte offset of `text`).
fn nested(text: &str, at: usize, depth: usize) -> String {
    let at = floor(text, at);
    let mut s = String::with_capacity(text.len() + 8 * depth);
    s.push_str(&text[..at]);
    s.push_str(&"<a>".repeat(depth));
    s.push_str(&"</a>".repeat(depth));
    s.push_str(&text[at..]);
    s
}

/// Loads `text` and drives every chain of the result; `Err(message)` for a broken rule
/// other than a panic (which the caller catches).
fn exercise(text: &str) -> Result<bool, String> {
    let robot = match Robot::from_urdf_str(text, &LoadOptions::default()) {
        Ok(robot) => robot,
        Err(e) => {
            let msg = e.to_string();
            let located = msg
                .strip_prefix("<string>:")
                .and_then(|rest| rest.split(':').next())
                .is_some_and(|line| line.parse::<u32>().is_ok_and(|l| l >= 1));
            return if located {
                Ok(false)
            } else {
                Err(format!("error without a line: {msg}"))
            };
        }
    };
    if let Some(w) = robot.warnings.iter().find(|w| w.line == 0) {
        return Err(format!("warning without a line: {w}"));
    }
    let root = robot.link(robot.root).name.clone();
    for link in &robot.links {
        let Ok(chain) = robot.chain(&root, &link.name) else {
            continue;
        };
        let mut data = Data::new(&chain);
        let q = vec![0.3; chain.nq()];
        let poses = fk(&chain, &mut data, &q).map_err(|e| format!("fk: {e}"))?;
        let point = LinkPoint::new(chain.tip(), Vector3::new(0.1, 0.0, 0.0));
        jacobian(&chain, poses, &point, Frame::LocalWorldAligned)
            .map_err(|e| format!("jacobian: {e}"))?;
    }
    Ok(true)
}

/// One case, a panic caught by `catch_unwind` and reported with the place the panic log
/// saw.
fn run_case(
    what: &str,
    text: &str,
    panics: &testkit::PanicLog,
    broken: &mut Vec<String>,
) -> Option<bool> {
    match catch_unwind(AssertUnwindSafe(|| exercise(text))) {
        Ok(Ok(loaded)) => Some(loaded),
        Ok(Err(rule)) => {
            broken.push(format!("{what}: {rule}"));
            None
        }
        Err(_) => {
            let place = panics.last();
            broken.push(format!("{what}: PANIC {place}\n--- input ---\n{text}"));
            None
        }
    }
}

#[test]
fn mutated_real_urdfs_never_panic() {
    let panics = testkit::PanicLog::install();
    let mut broken = Vec::new();
    let (mut loaded, mut refused) = (0usize, 0usize);
    let mut tally = |outcome: Option<bool>| match outcome {
        Some(true) => loaded += 1,
        Some(false) => refused += 1,
        None => {}
    };
    let root = common::repo_root();
    for (k, source) in SOURCES.iter().enumerate() {
        let text = std::fs::read_to_string(root.join(source)).unwrap();
        for i in 0..TRUNCATIONS {
            let cut = floor(&text, i * text.len() / TRUNCATIONS);
            tally(run_case(
                &format!("{source} cut at {cut}"),
                &text[..cut],
                &panics,
                &mut broken,
            ));
        }
        let mut rng = Rng::new(0x5eed_0000 + k as u64);
        for m in 0..MUTATIONS {
            let mutated = mutate(&text, &mut rng);
            tally(run_case(
                &format!("{source} mutation {m}"),
                &mutated,
                &panics,
                &mut broken,
            ));
        }
        // Deep nesting inside the robot, inside the first link and around everything.
        let link = text
            .find("<link")
            .map_or(0, |i| i + text[i..].find('>').unwrap() + 1);
        let body = text
            .find("<robot")
            .map_or(0, |i| i + text[i..].find('>').unwrap() + 1);
        for (where_, at) in [("in <robot>", body), ("in the first <link>", link)] {
            let deep = nested(&text, at, DEEP);
            tally(run_case(
                &format!("{source} nested {where_}"),
                &deep,
                &panics,
                &mut broken,
            ));
        }
        let wrapped = format!("{}{text}{}", "<a>".repeat(DEEP), "</a>".repeat(DEEP));
        tally(run_case(
            &format!("{source} wrapped"),
            &wrapped,
            &panics,
            &mut broken,
        ));
        // At the limit: the robot (depth 1) holding 497 nested unknown elements loads,
        // one more is refused, naming the line.
        let at_limit = nested(&text, body, DEEPEST_READ - 1);
        let e = Robot::from_urdf_str(&at_limit, &LoadOptions::default()).map(|_| ());
        assert!(e.is_ok(), "{source}: {e:?}");
        let over = nested(&text, body, DEEPEST_READ);
        let e = Robot::from_urdf_str(&over, &LoadOptions::default()).unwrap_err();
        assert!(e.to_string().contains("elements nested 499 deep"), "{e}");
    }
    drop(panics);
    assert!(
        broken.is_empty(),
        "{} cases broke a rule:\n{}",
        broken.len(),
        broken.join("\n")
    );
    println!("hostile URDFs: {loaded} loaded, {refused} refused, no panic");
    // The mutations must reach both outcomes, or they test less than they claim.
    let total = SOURCES.len() * (TRUNCATIONS + MUTATIONS + 3);
    assert_eq!(loaded + refused, total);
    assert!(
        loaded > total / 10 && refused > total / 10,
        "{loaded} loaded, {refused} refused"
    );
}
