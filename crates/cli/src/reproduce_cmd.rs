//! `multipoint reproduce`: the paper's Figs. 4-7 from the shipped scenarios, with a table
//! per figure of the simulated displacement at the end of the run (and whether it
//! settled), the nonlinear static equilibrium, the linear statics and the deviation
//! between the last two, next to the paper's values.

use std::path::PathBuf;

use multipoint::solver::Method;
use multipoint::{Outcome, Scenario};
use nalgebra::DVector;
use serde::Serialize;

use crate::simulate_cmd::{progress, write_outputs};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directory (created): one folder per figure, table.md, table.json.
    #[arg(long)]
    out: PathBuf,
    /// Where the shipped scenarios are (default: the repository's robots/scenarios).
    #[arg(long)]
    scenarios: Option<PathBuf>,
}

/// One figure of the paper.
struct Figure {
    id: &'static str,
    what: &'static str,
    scenario: &'static str,
    method: Method,
    /// The point the paper reports on, and what it reports (METHOD.md section 4).
    point: &'static str,
    paper: &'static str,
    paper_values: Option<[f64; 2]>,
}

const FIGURES: [Figure; 4] = [
    Figure {
        id: "fig4",
        what: "contact force [10, -10, 0] N, the method (eq. 30)",
        scenario: "planar8_contact.toml",
        method: Method::Paper,
        point: "contact",
        paper: "+1 cm, -5 cm (= C* f)",
        paper_values: Some([0.010, -0.050]),
    },
    Figure {
        id: "fig5",
        what: "contact force [10, -10, 0] N, active stiffness control",
        scenario: "planar8_contact.toml",
        method: Method::ActiveStiffness,
        point: "contact",
        paper: "+0.5 cm, -2.5 cm (stiffer: object in parallel)",
        paper_values: Some([0.005, -0.025]),
    },
    Figure {
        id: "fig6",
        what: "force [-10, -10, 0] N at the link-4 point, the method",
        scenario: "planar8_two_point.toml",
        method: Method::Paper,
        point: "link4_mid",
        paper: "barely moves toward the obstacle (-y)",
        paper_values: None,
    },
    Figure {
        id: "fig7",
        what: "force [-10, -10, 0] N at the link-4 point, active stiffness control",
        scenario: "planar8_two_point.toml",
        method: Method::ActiveStiffness,
        point: "link4_mid",
        paper: "moves far and hits the obstacle",
        paper_values: None,
    },
];

#[derive(Serialize)]
struct Row {
    figure: String,
    scenario: String,
    method: String,
    point: String,
    /// Simulated displacement (x, y, rot z) in the point's frame at the end of the run.
    simulated: Vec<f64>,
    /// The simulated time of `simulated` \[s\] (the run's duration).
    time: f64,
    /// Whether the run settled (summary.json's `settled`).
    settled: bool,
    /// The slowest time constant of the linearised closed chain \[s\].
    time_constant: Option<f64>,
    /// The linear statics `C_true f` of the solver's evaluation (null: unbounded).
    statics: Option<Vec<f64>>,
    /// ||simulated - statics|| / ||statics||.
    nonlinear_deviation: Option<f64>,
    /// The nonlinear static equilibrium's displacement (`multipoint statics`; null: none
    /// found).
    equilibrium: Option<Vec<f64>>,
    /// Whether the equilibrium fixes the point's displacement (no direction without
    /// stiffness moves it).
    equilibrium_determined: bool,
    /// ||equilibrium - statics|| / ||statics||: the nonlinear deviation at 10 N, measured
    /// without time.
    equilibrium_deviation: Option<f64>,
    paper: String,
    paper_values: Option<[f64; 2]>,
    collided: bool,
    min_distance: Option<f64>,
    /// The largest contact force on an obstacle over the run \[N\] (null: no contact).
    peak_contact_force: Option<f64>,
    /// The deepest penetration into an obstacle over the run \[m\] (null: no contact).
    peak_penetration: Option<f64>,
}

/// `C_true f` at the given point (all l rows; untargeted rows 0), `None` when unbounded.
fn statics(s: &Scenario, out: &Outcome, point: usize) -> Option<Vec<f64>> {
    let d = out.statics()?;
    let block = out.row_blocks().get(point)?.clone();
    let p = out.points.get(point)?;
    let mut full = vec![0.0; s.space().dim()];
    for (k, row) in p.frame.rows.iter().enumerate() {
        full[row] = d[block.start + k];
    }
    Some(full)
}

pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let dir = args.scenarios.clone().unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots/scenarios")
    });
    std::fs::create_dir_all(&args.out).map_err(|e| format!("{}: {e}", args.out.display()))?;
    let mut rows = Vec::new();
    for fig in &FIGURES {
        let s = Scenario::load(dir.join(fig.scenario))?;
        let label = format!("{} ({}, {})", fig.id, fig.scenario, fig.method.name());
        let out = s.simulate(Some(fig.method), progress(label))?;
        let title = format!("{}: {}", fig.id, fig.what);
        write_outputs(&s, &out, &args.out.join(fig.id), &title, None)?;
        let index = out
            .points
            .iter()
            .position(|p| p.name == fig.point)
            .ok_or("figure point missing")?;
        let simulated = out.summary.points[index].final_displacement.clone();
        let statics = statics(&s, &out, index);
        let deviation = |x: &[f64]| {
            statics.as_ref().map(|st| {
                let a = DVector::from_column_slice(x);
                let b = DVector::from_column_slice(st);
                (a - &b).norm() / b.norm()
            })
        };
        let nonlinear_deviation = deviation(&simulated);
        let eq = s.statics(Some(fig.method), 1.0, None)?;
        let equilibrium = eq
            .equilibrium
            .converged
            .then(|| eq.points.get(index).map(|p| p.displacement.clone()))
            .flatten();
        let equilibrium_deviation = equilibrium.as_deref().and_then(deviation);
        eprintln!("{}: {} {:?}", fig.id, fig.point, simulated);
        rows.push(Row {
            figure: fig.id.into(),
            scenario: fig.scenario.into(),
            method: fig.method.name().into(),
            point: fig.point.into(),
            simulated,
            time: out.summary.duration,
            settled: out.summary.settled,
            time_constant: out.summary.time_constant,
            statics,
            nonlinear_deviation,
            equilibrium,
            equilibrium_determined: eq.equilibrium.converged
                && eq.equilibrium.singular.iter().all(|d| d.points_determined),
            equilibrium_deviation,
            paper: fig.paper.into(),
            paper_values: fig.paper_values,
            collided: out.summary.collided,
            min_distance: out.summary.points[index].min_distance,
            peak_contact_force: out.summary.peak_contact_force,
            peak_penetration: out.summary.peak_penetration,
        });
    }
    std::fs::write(
        args.out.join("table.json"),
        serde_json::to_string_pretty(&rows)?,
    )?;
    std::fs::write(args.out.join("table.md"), markdown(&rows))?;
    print!("{}", markdown(&rows));
    println!("\nwrote {}", args.out.display());
    Ok(())
}

fn cm(v: &[f64]) -> String {
    format!("{:+.2}, {:+.2}", 100.0 * v[0], 100.0 * v[1])
}

fn markdown(rows: &[Row]) -> String {
    let mut s = String::from(
        "# The paper's Figs. 4-7, reproduced\n\n\
         Displacement of the reported point in its own frame (x, y) [cm]: simulated at the end of\n\
         the run (and whether the run settled: rates over its last tenth against the slowest time\n\
         constant, see summary.json), the nonlinear static equilibrium (`multipoint statics`: no\n\
         time, so no damping and no settling), the linear statics `C_true f` of the solver's\n\
         evaluation, and the nonlinear deviation between the last two, at the paper's 10 N.\n\
         An equilibrium marked * has a direction without stiffness that moves the point: its\n\
         displacement is one of a family, and the simulation may rest at another member.\n\
         Contact with the obstacle is on: the peak force says whether the arm touched it.\n\n\
         | figure | method | point | simulated [cm] | settled | equilibrium [cm] | linear C_true f [cm] | nonlinear deviation | paper | contact |\n\
         |---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let contact = match (r.peak_contact_force, r.peak_penetration) {
            (Some(f), Some(p)) if f > 0.0 => format!("{f:.1} N, {:.2} mm in", 1e3 * p),
            (Some(_), _) => "none".into(),
            _ => "off".into(),
        };
        s += &format!(
            "| {} | {} | {} | {} at {} s | {} | {} | {} | {} | {} | {} |\n",
            r.figure,
            r.method,
            r.point,
            cm(&r.simulated),
            r.time,
            if r.settled { "yes" } else { "no" },
            r.equilibrium
                .as_deref()
                .map_or("none found".into(), |e| format!(
                    "{}{}",
                    cm(e),
                    if r.equilibrium_determined { "" } else { " *" }
                )),
            r.statics.as_deref().map_or("unbounded".into(), cm),
            r.equilibrium_deviation
                .map_or("-".into(), |d| format!("{:.1} %", 100.0 * d)),
            r.paper,
            contact
        );
    }
    s
}
