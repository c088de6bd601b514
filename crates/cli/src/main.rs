//! The `multipoint` command line: it parses arguments, calls the crates through the
//! facade, and prints; the algorithms live in the library crates.

mod chain_args;
mod dynamics_cmd;
mod inspect;
mod kinematics_cmd;
mod plot;
mod reproduce_cmd;
mod simulate_cmd;
mod solve_cmd;
mod statics_cmd;
mod step_cmd;
mod sweep_cmd;
mod view_cmd;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Multi-point compliance control of manipulators constrained by task objects.
#[derive(Debug, Parser)]
#[command(name = "multipoint", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print a URDF's tree, chains, joints, masses and load warnings.
    Inspect {
        /// The URDF file.
        urdf: PathBuf,
        /// Roots for package:// URIs (repeatable).
        #[arg(long = "package-path")]
        package_paths: Vec<PathBuf>,
    },
    /// Forward kinematics and the Jacobian of a point on the tip link.
    Kinematics(kinematics_cmd::Args),
    /// Mass matrix, bias torques and forward dynamics of a chain at one state.
    Dynamics(dynamics_cmd::Args),
    /// Solve a scenario's joint stiffness.
    Solve(solve_cmd::Args),
    /// The controller's command (eq. 32: torques, K_j, chosen points) at states of a scenario.
    Step(step_cmd::Args),
    /// Simulate a scenario's closed chain: trace.csv, summary.json and SVG plots.
    Simulate(simulate_cmd::Args),
    /// The closed chain's nonlinear static equilibrium under the scenario's forces.
    Statics(statics_cmd::Args),
    /// Reproduce the paper's Figs. 4-7 from the shipped scenarios, with a table.
    Reproduce(reproduce_cmd::Args),
    /// A 3D page of a robot at a configuration: link frames, joint axes, collision shapes.
    View(view_cmd::Args),
    /// Solve (or simulate) a scenario at every sample of a grid, in parallel: samples.csv,
    /// summary.json, heatmaps.
    Sweep(sweep_cmd::Args),
}

fn run(cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    match cli.command {
        Command::Inspect {
            urdf,
            package_paths,
        } => inspect::run(&urdf, package_paths),
        Command::Kinematics(args) => kinematics_cmd::run(&args),
        Command::Dynamics(args) => dynamics_cmd::run(&args),
        Command::Solve(args) => solve_cmd::run(&args),
        Command::Step(args) => step_cmd::run(&args),
        Command::Simulate(args) => simulate_cmd::run(&args),
        Command::Statics(args) => statics_cmd::run(&args),
        Command::Reproduce(args) => reproduce_cmd::run(&args),
        Command::View(args) => view_cmd::run(&args),
        Command::Sweep(args) => sweep_cmd::run(&args),
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            for cause in multipoint::error::causes(e.as_ref()) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::FAILURE
        }
    }
}
