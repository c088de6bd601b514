//! The static equilibrium of a scenario: [`Scenario::statics`] builds a
//! [`statics::StaticsModel`] from the same setup as the simulation and reports the
//! answer ([`StaticsReport`], `multipoint statics --json`).

use std::time::Instant;

use nalgebra::DVector;
use serde::Serialize;

use control::Point;
use dynamics::ExternalForce;
use simulation::TrackedPoint;
use solver::{Method, Solution};
use statics::{Equilibrium, Gains, Options, StaticsData, StaticsModel};

use crate::error::{Error, Result};
use crate::scenario::Scenario;
use crate::simulate::Setup;

/// One point's line in the statics report.
#[derive(Debug, Clone, Serialize)]
pub struct StaticsPoint {
    /// The point's name.
    pub name: String,
    /// Its displacement at the equilibrium from its pose at the scenario's `q`, in its
    /// frame (l values) \[m, rad\].
    pub displacement: Vec<f64>,
    /// The linear statics `C_true f` at it (l values, untargeted rows 0) \[m, rad\]; null
    /// when some point is unrestrained.
    pub linear: Option<Vec<f64>>,
    /// The rows of its frame the controller targets (the rows `linear` speaks of).
    pub rows: Vec<usize>,
}

/// A direction without (or with negative) stiffness at the equilibrium:
/// [`statics::SingularDirection`], serialised as it is.
pub type SingularReport = statics::SingularDirection;

/// One equilibrium found from the scenario's `q`: [`statics::Found`], serialised as it
/// is (`displacements` in the order of the report's `points`).
pub type EquilibriumReport = statics::Found;

/// `multipoint statics --json`: the closed chain's nonlinear static equilibrium under
/// the scenario's forces. The report's own keys (`method, gains, joints, points`), the
/// [`Equilibrium`] as it serialises (`converged` to `without_stiffness`), then `contact,
/// scale, seconds`.
#[derive(Debug, Clone, Serialize)]
pub struct StaticsReport {
    /// The method whose `K_j` the controller uses.
    pub method: String,
    /// `held` (`K_j` solved at the scenario's `q`, `[simulation] resolve = false`) or
    /// `resolved` (re-solved at every configuration, the default).
    pub gains: String,
    /// Joint names, in the order of `q`.
    pub joints: Vec<String>,
    /// Each point, the contact last.
    pub points: Vec<StaticsPoint>,
    /// The equilibrium (the last iterate if not converged): whether it converged, `q`,
    /// the iterations, the residual, its stability, its directions without or with
    /// negative stiffness, every equilibrium found and whether it is unique.
    #[serde(flatten)]
    pub equilibrium: Equilibrium,
    /// Whether contact with the obstacles was on.
    pub contact: bool,
    /// The force scale applied to the scenario's forces [-].
    pub scale: f64,
    /// Wall-clock time of the solve \[s\].
    pub seconds: f64,
}

/// The linear statics `C_true f` stacked over every targeted row of `points`, for
/// `forces` (point name, value in the point's frame); `None` when some point is
/// unbounded or a force acts at no point.
pub(crate) fn linear_statics(
    initial: &Solution,
    points: &[Point],
    forces: &[(String, Vec<f64>)],
) -> Option<DVector<f64>> {
    let c = initial.evaluation.true_compliance.as_ref()?;
    let frames: Vec<_> = points.iter().map(|p| p.frame).collect();
    let blocks: Vec<_> = virtual_arm::row_blocks(&frames).collect();
    let mut f = DVector::zeros(c.nrows());
    for (name, value) in forces {
        let i = points.iter().position(|p| &p.name == name)?;
        for (k, row) in points[i].frame.rows.iter().enumerate() {
            f[blocks[i].start + k] += value[row];
        }
    }
    Some(c * f)
}

/// The stacked linear statics spread back to each point's l rows (untargeted rows 0).
pub(crate) fn per_point(stacked: &DVector<f64>, points: &[Point], l: usize) -> Vec<Vec<f64>> {
    let frames: Vec<_> = points.iter().map(|p| p.frame).collect();
    virtual_arm::row_blocks(&frames)
        .zip(points)
        .map(|(block, p)| {
            let mut full = vec![0.0; l];
            for (k, row) in p.frame.rows.iter().enumerate() {
                full[row] = stacked[block.start + k];
            }
            full
        })
        .collect()
}

impl Scenario {
    /// The static equilibrium of the scenario with `method` (default: the file's), its
    /// forces scaled by `scale` and the contact switched by `contact` (`None`: the file's,
    /// default on): the setup [`Scenario::simulate`] uses (the controller holding the
    /// joints at the scenario's `q` with `K_j` re-solved or held as `[simulation]
    /// resolve` says, the object spring, the forces, gravity, the contact), solved by
    /// [`statics::equilibrium()`] without time.
    ///
    /// # Errors
    /// Bad simulation fields (naming them), the solver's and the statics' failures. Not
    /// finding an equilibrium is no error: the report says so.
    pub fn statics(
        &self,
        method: Option<Method>,
        scale: f64,
        contact: Option<bool>,
    ) -> Result<StaticsReport> {
        let start = Instant::now();
        let name = self.name();
        let err = |source: statics::Error| Error::Statics {
            file: name.clone(),
            source: Box::new(source),
        };
        let setup: Setup = self.setup(method, scale, contact)?;
        let gains = if setup.resolve {
            Gains::Resolved
        } else {
            Gains::Held
        };
        let mut model = StaticsModel::new(setup.model.clone(), &self.q)
            .map_err(err)?
            .with_gains(gains);
        if let Some(o) = &setup.object {
            model = model.with_object(o.clone()).map_err(err)?;
        }
        for (_, f) in &setup.forces {
            model = model.with_force(f).map_err(err)?;
        }
        if let Some(g) = setup.gravity {
            model = model.with_gravity(g).map_err(err)?;
        }
        let contact_on = setup.contact.is_some();
        if let Some(c) = setup.contact.clone() {
            model = model.with_contact(c.without_damping());
        }
        for p in &setup.points {
            model = model
                .with_point(TrackedPoint {
                    name: p.name.clone(),
                    point: p.frame.point,
                    rotation: p.frame.rotation,
                })
                .map_err(err)?;
        }
        let mut data = StaticsData::new(&model);
        let equilibrium =
            statics::equilibrium(&model, &mut data, &Options::default()).map_err(err)?;
        let seconds = start.elapsed().as_secs_f64();
        let forces: Vec<(String, Vec<f64>)> = setup
            .forces
            .iter()
            .map(|(at, f): &(String, ExternalForce)| {
                (at.clone(), f.value.iter().copied().collect())
            })
            .collect();
        let l = self.space().dim();
        let linear = linear_statics(&setup.initial, &setup.points, &forces)
            .map(|d| per_point(&d, &setup.points, l));
        let report = StaticsReport {
            method: setup.initial.method.name().to_owned(),
            gains: match gains {
                Gains::Held => "held".into(),
                Gains::Resolved => "resolved".into(),
            },
            joints: self
                .chain
                .joint_names()
                .iter()
                .map(|s| (*s).to_owned())
                .collect(),
            points: equilibrium
                .displacements
                .iter()
                .enumerate()
                .map(|(i, (name, d))| StaticsPoint {
                    name: name.clone(),
                    displacement: d.iter().copied().collect(),
                    linear: linear.as_ref().map(|l| l[i].clone()),
                    rows: setup.points[i].frame.rows.to_vec(),
                })
                .collect(),
            equilibrium,
            contact: contact_on,
            scale,
            seconds,
        };
        Ok(report)
    }

    /// [`Scenario::statics`], also returning the equilibrium itself (stiffness, `K_j`):
    /// a copy of the report's [`StaticsReport::equilibrium`].
    ///
    /// # Errors
    /// As [`Scenario::statics`].
    pub fn equilibrium(
        &self,
        method: Option<Method>,
        scale: f64,
        contact: Option<bool>,
    ) -> Result<(StaticsReport, Equilibrium)> {
        let report = self.statics(method, scale, contact)?;
        let equilibrium = report.equilibrium.clone();
        Ok((report, equilibrium))
    }
}

impl StaticsReport {
    /// A human-readable summary (the CLI's output without `--json`).
    pub fn summary(&self) -> String {
        let mut s = format!(
            "method {}, K_j {}, contact {}: ",
            self.method,
            self.gains,
            if self.contact { "on" } else { "off" }
        );
        if self.equilibrium.converged {
            s += &format!(
                "equilibrium found in {} iterations ({} evaluations, {:.2} ms), residual {:.2e} N m (tolerance {:.2e})\n",
                self.equilibrium.iterations,
                self.equilibrium.evaluations,
                1e3 * self.seconds,
                self.equilibrium.residual,
                self.equilibrium.residual_tolerance
            );
        } else {
            s += &format!(
                "NO EQUILIBRIUM FOUND: {}\n",
                self.equilibrium.failure.as_deref().unwrap_or("")
            );
        }
        s += if self.equilibrium.conservative {
            "solved: the minimum of the potential (K_j held)\n"
        } else {
            "solved: the force balance tau(q) = 0 (no potential: K_j re-solved at every configuration, or a constant moment)\n"
        };
        for p in &self.points {
            s += &format!(
                "point {}: displacement {}",
                p.name,
                p.displacement
                    .iter()
                    .map(|v| format!("{v:+.6e}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
            match &p.linear {
                Some(l) => {
                    s += &format!(
                        " | linear C_true f {}\n",
                        l.iter()
                            .map(|v| format!("{v:+.6e}"))
                            .collect::<Vec<_>>()
                            .join(" ")
                    );
                }
                None => s += " | linear statics unbounded\n",
            }
        }
        s += &format!(
            "q: {}\n",
            self.joints
                .iter()
                .zip(&self.equilibrium.q)
                .map(|(j, q)| format!("{j} {q:+.6}"))
                .collect::<Vec<_>>()
                .join(", ")
        );
        s += &format!(
            "{} ({}): {} (smallest eigenvalue of the symmetric part of the stiffness {:.3e} N m/rad)\n",
            if self.equilibrium.converged {
                "at the equilibrium"
            } else {
                "at the last iterate"
            },
            self.equilibrium.search.name(),
            if self.equilibrium.stable {
                "stable, no motion about it grows"
            } else if !self.equilibrium.negative.is_empty() {
                "NOT STABLE: a saddle, with negative stiffness"
            } else {
                "NOT STABLE: a motion about it grows (flutter of the re-solved controller)"
            },
            self.equilibrium.min_stiffness
        );
        if let Some(n) = &self.equilibrium.note {
            s += &format!("note: {n}\n");
        }
        for d in &self.equilibrium.negative {
            s += &format!("NEGATIVE STIFFNESS: {}\n", d.description);
        }
        if self.equilibrium.singular.is_empty() {
            s += &format!(
                "no direction without stiffness (none at most {:.0e} of the largest)\n",
                self.equilibrium.without_stiffness
            );
        }
        for d in &self.equilibrium.singular {
            s += &format!("SINGULAR: {}\n", d.description);
        }
        for (i, e) in self.equilibrium.equilibria.iter().enumerate().skip(1) {
            s += &format!(
                "another equilibrium ({}, #{}): {}, {:.3} rad from this one (smallest stiffness {:.3e} N m/rad), q: {}\n",
                e.search.name(),
                i + 1,
                if e.stable { "stable" } else { "NOT STABLE" },
                e.q.iter()
                    .zip(&self.equilibrium.q)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0f64, f64::max),
                e.min_stiffness,
                e.q.iter()
                    .map(|v| format!("{v:+.6}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
        }
        match &self.equilibrium.uniqueness {
            Some(why) => s += &format!("NOT UNIQUE: {why}\n"),
            None => s += "unique: the closed chain's own stiffness decides the equilibrium\n",
        }
        s
    }
}
