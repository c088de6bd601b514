//! One simulation of a shipped scenario for a set duration, for instruction counts:
//!
//!   valgrind --tool=callgrind target/release/deps/issue14_once-* SCENARIO.toml SECONDS
//!
//! The difference of two durations is the cost of the steps between them (loading and
//! the setup cancel).

use multipoint::Scenario;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (file, seconds) = match &args[..] {
        [_, file, seconds, ..] => (file.clone(), seconds.clone()),
        _ => {
            eprintln!("usage: issue14_once SCENARIO.toml SECONDS");
            std::process::exit(2);
        }
    };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../robots/scenarios")
        .join(&file);
    let text = std::fs::read_to_string(&path).expect("scenario file");
    let text = text.replace("duration = 2.0", &format!("duration = {seconds}"));
    let s = Scenario::from_toml(&text, &path).expect("scenario");
    let out = s.simulate_with(None, 1.0, None, |_| {}).expect("runs");
    println!("{} records", out.trace.len());
}
