//! `multipoint solve`: the joint stiffness of a scenario.

use std::path::PathBuf;

use multipoint::Scenario;
use multipoint::solver::Method;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// paper | active-stiffness | free-end | exact (default: the scenario's `[solver]` method).
    #[arg(long)]
    method: Option<String>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Scenario::load(&args.scenario)?;
    let method: Option<Method> = args.method.as_deref().map(str::parse).transpose()?;
    let report = scenario.solve(method)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{}", report.summary());
    }
    Ok(())
}
