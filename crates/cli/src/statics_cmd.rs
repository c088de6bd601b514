//! `multipoint statics`: the closed chain's nonlinear static equilibrium.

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
    /// Scale every `[[simulation.force]]` by this factor.
    #[arg(long, default_value_t = 1.0)]
    scale: f64,
    /// No contact with the obstacles (the default follows `[simulation] contact`, on).
    #[arg(long)]
    no_contact: bool,
}

pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Scenario::load(&args.scenario)?;
    let method: Option<Method> = args.method.as_deref().map(str::parse).transpose()?;
    if !args.scale.is_finite() {
        return Err(format!("--scale must be finite, got {}", args.scale).into());
    }
    let contact = args.no_contact.then_some(false);
    let report = scenario.statics(method, args.scale, contact)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", report.summary());
    }
    if report.equilibrium.converged {
        Ok(())
    } else {
        Err(format!(
            "{}: no equilibrium found ({})",
            args.scenario.display(),
            report.equilibrium.failure.as_deref().unwrap_or("")
        )
        .into())
    }
}
