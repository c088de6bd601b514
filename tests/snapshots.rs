//! insta snapshots of the solved stiffness for every shipped scenario and method:
//! `K_j`, `K` (eq. 25), `G` (eq. 26) and `C_true`, printed with fixed precision (entries
//! below 1e-9 of the matrix's largest are printed as 0 so rounding noise cannot flip a
//! snapshot). The properties behind them are asserted as numbers in `paper.rs`.

use multipoint::solver::Method;
use multipoint::{Scenario, SolveReport};
use nalgebra::DMatrix;

fn matrix(m: &DMatrix<f64>) -> String {
    let rows = multipoint::report::rows(m);
    let max = rows.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
    rows.iter()
        .map(|r| {
            r.iter()
                .map(|&v| {
                    let v = if v.abs() <= 1e-9 * max { 0.0 } else { v };
                    format!("{v:>13.5e}")
                })
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join("\n")
}

fn text(report: &SolveReport) -> String {
    let (solution, e) = (&report.solution, &report.solution.evaluation);
    let mut s = format!(
        "method {} | m {} l {} | points {:?} rows {:?}\nrank {} realizable {} bounded {} stable {} free_arm_stable {}\n",
        report.method,
        report.dof,
        report.task_dim,
        report.points,
        report.rows,
        solution.rank,
        solution.realizable,
        e.bounded,
        e.stable,
        e.free_arm_stable
    );
    // G is a residual of a least-squares fit: print it relative to ||K*|| so exact fits
    // (1e-13 noise) read as 0 and inexact ones keep 6 digits.
    let k_star: f64 = multipoint::report::rows(&solution.target_stiffness)
        .iter()
        .flatten()
        .map(|v| v * v)
        .sum::<f64>()
        .sqrt();
    let g = if solution.residual <= 1e-9 * k_star {
        0.0
    } else {
        solution.residual
    };
    s += &format!("G {g:.5e}\n");
    if let Some(e) = e.compliance_error {
        let e = if e < 1e-9 { 0.0 } else { e };
        s += &format!("compliance_error {e:.5e}\n");
    }
    for c in &report.chosen_points {
        s += &format!(
            "chosen {} on {} at [{:.4}, {:.4}, {:.4}] distance {:.4} normal [{:.4}, {:.4}, {:.4}]\n",
            c.name,
            c.link,
            c.point[0],
            c.point[1],
            c.point[2],
            c.distance,
            c.normal[0],
            c.normal[1],
            c.normal[2]
        );
    }
    s += &format!(
        "K_j\n{}\nK\n{}\n",
        matrix(&solution.joint_stiffness),
        matrix(&solution.model_stiffness)
    );
    match &e.true_compliance {
        Some(c) => s += &format!("C_true\n{}\n", matrix(c)),
        None => s += "C_true unbounded\n",
    }
    s
}

fn scenario(name: &str) -> Scenario {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots/scenarios")
        .join(name);
    Scenario::load(path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

macro_rules! snapshot_all_methods {
    ($($test:ident => $file:literal),* $(,)?) => {$(
        #[test]
        fn $test() {
            let s = scenario($file);
            for method in Method::ALL {
                let report = s.solve(Some(method)).unwrap_or_else(|e| panic!("{}: {e}", $file));
                insta::assert_snapshot!(format!("{}__{}", stringify!($test), method.name()), text(&report));
            }
        }
    )*};
}

snapshot_all_methods! {
    planar8_contact => "planar8_contact.toml",
    planar8_two_point => "planar8_two_point.toml",
    planar8_free_end => "planar8_free_end.toml",
    planar3_overdetermined => "planar3_overdetermined.toml",
    iiwa14_elbow => "iiwa14_elbow.toml",
    planar8_obstacle => "planar8_obstacle.toml",
    iiwa14_obstacle => "iiwa14_obstacle.toml",
}
