//! `multipoint simulate` and the output it writes (also used by `reproduce`).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use multipoint::kinematics::{Data, Frame, TaskSpace, fk, jacobian};
use multipoint::solver::Method;
use multipoint::{Outcome, Scenario};
use nalgebra::{Matrix3, Point3};
use plotters::style::RGBColor;

use crate::plot::{self, ArmShape, Configuration, PointMark};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// paper | active-stiffness | free-end | exact (default: the scenario's `[solver]` method).
    #[arg(long)]
    method: Option<String>,
    /// Output directory (created): trace.csv, summary.json, configuration.svg, response.svg,
    /// replay.html (the run in 3D, one file that opens offline).
    #[arg(long)]
    out: PathBuf,
    /// No contact with the obstacles (the default follows `[simulation] contact`, on).
    #[arg(long)]
    no_contact: bool,
}

/// A progress bar that appears only once a run has taken more than a second.
pub fn progress(label: String) -> impl FnMut(f64) {
    let start = Instant::now();
    let bar = indicatif::ProgressBar::hidden();
    bar.set_length(1000);
    let mut shown = false;
    move |fraction: f64| {
        if !shown && start.elapsed() > Duration::from_secs(1) {
            bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            bar.set_style(
                indicatif::ProgressStyle::with_template("{msg} [{bar:40}] {percent}% ({elapsed})")
                    .expect("static template")
                    .progress_chars("=> "),
            );
            bar.set_message(label.clone());
            shown = true;
        }
        bar.set_position((fraction * 1000.0) as u64);
        if fraction >= 1.0 {
            bar.finish_and_clear();
        }
    }
}

pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Scenario::load(&args.scenario)?;
    let method: Option<Method> = args.method.as_deref().map(str::parse).transpose()?;
    let label = format!("simulating {}", args.scenario.display());
    let contact = args.no_contact.then_some(false);
    let started = Instant::now();
    // The page's meshes do not depend on the run: they are read on a second thread while
    // the simulation runs (for a robot with large mesh files that is most of the page's
    // cost).
    let (outcome, geometry, simulated) = std::thread::scope(|scope| {
        let geometry = scope.spawn(|| {
            let t = Instant::now();
            (scenario.replay_geometry(), t.elapsed())
        });
        let outcome = scenario.simulate_with(method, 1.0, contact, progress(label));
        let simulated = started.elapsed();
        let geometry = geometry
            .join()
            .expect("the page's geometry thread does not panic");
        (outcome, geometry, simulated)
    });
    // Any wait for the geometry after the run counts as the page's time.
    let wait = started.elapsed() - simulated;
    let outcome = outcome?;
    let (geometry, read) = geometry;
    let page = write_outputs(
        &scenario,
        &outcome,
        &args.out,
        &format!("{} ({})", scenario.title(), outcome.method.name()),
        Some((geometry?, wait)),
    )?;
    println!("{}", serde_json::to_string_pretty(&outcome.summary)?);
    println!("{}", settled_line(&outcome));
    println!(
        "replay.html: {:.2} MB, written in {:.3} s (the simulation took {:.3} s; the page's meshes were read in {:.3} s beside it)",
        page.bytes as f64 / 1e6,
        page.seconds,
        simulated.as_secs_f64(),
        read.as_secs_f64()
    );
    println!("wrote {}", args.out.display());
    Ok(())
}

/// One line on whether the run settled, with the slowest time constant next to the
/// duration; a run that did not says so and why.
pub fn settled_line(out: &Outcome) -> String {
    let s = &out.summary;
    let tau = s
        .time_constant
        .map_or_else(|| "none (nothing decays)".into(), |t| format!("{t:.3} s"));
    if s.settled {
        format!(
            "settled: yes (slowest time constant {tau}, run {} s)",
            s.duration
        )
    } else {
        let mut why = Vec::new();
        let r = &s.settling.rates;
        if r.joint_speed > r.joint_speed_threshold {
            why.push(format!(
                "joint speed {:.2e} > {:.2e}",
                r.joint_speed, r.joint_speed_threshold
            ));
        }
        for p in &r.points {
            if p.linear_rate > p.linear_threshold {
                why.push(format!(
                    "{} moves at {:.2e} m/s > {:.2e}",
                    p.name, p.linear_rate, p.linear_threshold
                ));
            }
            if p.angular_rate > p.angular_threshold {
                why.push(format!(
                    "{} turns at {:.2e} rad/s > {:.2e}",
                    p.name, p.angular_rate, p.angular_threshold
                ));
            }
        }
        format!(
            "NOT SETTLED: over the last tenth of the run {} (slowest time constant {tau}, run {} s): the final displacements are not a steady state",
            why.join(", "),
            s.duration
        )
    }
}

fn io_err(path: &Path, e: std::io::Error) -> String {
    format!("{}: {e}", path.display())
}

/// The replay page written by [`write_outputs`].
#[derive(Debug, Clone, Copy)]
pub struct PageStats {
    /// Its size \[bytes\].
    pub bytes: usize,
    /// The time the page added after the simulation \[s\]: waiting for its geometry
    /// (when read beside the run), its frames, the HTML and the write.
    pub seconds: f64,
}

/// trace.csv, summary.json, the two plots and replay.html. `geometry`: the page's
/// geometry read beside the run, with the time waited for it after the run (counted in
/// the page's time); `None` reads it here.
pub fn write_outputs(
    s: &Scenario,
    out: &Outcome,
    dir: &Path,
    title: &str,
    geometry: Option<(multipoint::replay::run::Geometry, Duration)>,
) -> Result<PageStats, Box<dyn std::error::Error>> {
    std::fs::create_dir_all(dir).map_err(|e| io_err(dir, e))?;
    let csv_path = dir.join("trace.csv");
    let mut csv = std::io::BufWriter::new(
        std::fs::File::create(&csv_path).map_err(|e| io_err(&csv_path, e))?,
    );
    write_trace(&mut csv, out).map_err(|e| io_err(&csv_path, e))?;
    let summary = dir.join("summary.json");
    std::fs::write(&summary, serde_json::to_string_pretty(&out.summary)?)
        .map_err(|e| io_err(&summary, e))?;
    plot::configuration(
        &dir.join("configuration.svg"),
        s.space(),
        &configuration(s, out, title)?,
    )?;
    let clearance = out
        .clearance
        .as_ref()
        .map(|c| (c.obstacles.as_slice(), c.per_obstacle.as_slice()));
    plot::responses(&dir.join("response.svg"), title, &out.trace, clearance)?;
    let started = Instant::now();
    let (scene, warnings, waited) = match geometry {
        Some((g, wait)) => {
            let (scene, warnings) = s.replay_scene_with(g, out, title)?;
            (scene, warnings, wait)
        }
        None => {
            let (scene, warnings) = s.replay_scene(out, title)?;
            (scene, warnings, Duration::ZERO)
        }
    };
    for w in &warnings {
        eprintln!("warning: replay.html: {w}");
    }
    let page = dir.join("replay.html");
    let html = multipoint::replay::html(&scene)?;
    std::fs::write(&page, &html).map_err(|e| io_err(&page, e))?;
    Ok(PageStats {
        bytes: html.len(),
        seconds: (started.elapsed() + waited).as_secs_f64(),
    })
}

/// The dynamics trace's columns, then one `dist_<obstacle>` column per obstacle, then the
/// contact's columns (`force_<obstacle>` \[N\], `pen_<obstacle>` \[m\]): new columns go last,
/// so scripts that read the older ones by position still find them.
fn write_trace(w: &mut impl Write, out: &Outcome) -> std::io::Result<()> {
    let mut base = out.trace.clone();
    base.channels.clear();
    base.channel_values.clear();
    let mut text = Vec::new();
    base.write_csv(&mut text)?;
    let text = String::from_utf8(text).map_err(std::io::Error::other)?;
    for (i, line) in text.lines().enumerate() {
        w.write_all(line.as_bytes())?;
        if let Some(c) = &out.clearance {
            if i == 0 {
                for name in &c.obstacles {
                    write!(w, ",dist_{name}")?;
                }
            } else if let Some(row) = c.per_obstacle.get(i - 1) {
                for d in row {
                    write!(w, ",{d}")?;
                }
            }
        }
        if i == 0 {
            for name in &out.trace.channels {
                write!(w, ",{name}")?;
            }
        } else if let Some(row) = out.trace.channel_values.get(i - 1) {
            for x in row.iter() {
                write!(w, ",{x}")?;
            }
        }
        writeln!(w)?;
    }
    Ok(())
}

fn configuration(
    s: &Scenario,
    out: &Outcome,
    title: &str,
) -> Result<Configuration, Box<dyn std::error::Error>> {
    let chain = &s.chain;
    let contact = s.model.contact().frame.point;
    let mut data = Data::new(chain);
    let arm =
        |q: &[f64], data: &mut Data| -> Result<Vec<Point3<f64>>, Box<dyn std::error::Error>> {
            let poses = fk(chain, data, q)?;
            let mut line: Vec<Point3<f64>> = chain
                .path()
                .iter()
                .map(|l| Point3::from(poses.link(*l).translation.vector))
                .collect();
            line.push(poses.point(&contact));
            line.dedup_by(|a, b| (*a - *b).norm() < 1e-9);
            Ok(line)
        };
    let q_end: Vec<f64> = out
        .trace
        .q
        .last()
        .map_or_else(|| s.q.clone(), |q| q.iter().copied().collect());
    let initial = arm(&s.q, &mut data)?;
    let last = arm(&q_end, &mut data)?;
    let poses = fk(chain, &mut data, &s.q)?;
    let k = &out.initial.evaluation.closed_chain_stiffness;
    let tolerance = s.model.options().rank_tolerance;
    let points = out
        .points
        .iter()
        .map(|p| {
            let j = jacobian(chain, poses, &p.frame.point, Frame::LocalWorldAligned)?;
            let jt = j.fixed_rows::<3>(0).into_owned();
            let jt = if s.space() == TaskSpace::Planar {
                let mut planar = jt.clone();
                planar.row_mut(2).fill(0.0);
                planar
            } else {
                jt
            };
            // The point's translational compliance in base axes, J_t K_theta^+ J_t^T, by
            // the solver's own closed-chain test (None when unrestrained).
            let jt = nalgebra::DMatrix::from_fn(3, jt.ncols(), |r, c| jt[(r, c)]);
            let full = multipoint::solver::compliance(k, &jt, tolerance)?;
            Ok(PointMark {
                name: p.name.clone(),
                position: poses.point(&p.frame.point),
                compliance: full.map(|c| Matrix3::from_fn(|r, col| c[(r, col)])),
            })
        })
        .collect::<Result<Vec<_>, Box<dyn std::error::Error>>>()?;
    let mut obstacles = Vec::new();
    for o in s.obstacle_list()? {
        obstacles.push((o.name.clone(), multipoint::geometry::obstacle_vertices(&o)?));
    }
    let force = s
        .file
        .simulation
        .as_ref()
        .and_then(|sim| sim.forces.first())
        .map_or(10.0, |f| {
            f.value.iter().take(3).map(|v| v * v).sum::<f64>().sqrt()
        });
    Ok(Configuration {
        title: title.to_owned(),
        arms: vec![
            ArmShape {
                label: "initial".into(),
                color: RGBColor(150, 150, 150),
                polyline: initial,
            },
            ArmShape {
                label: "final".into(),
                color: RGBColor(31, 90, 200),
                polyline: last,
            },
        ],
        points,
        obstacles,
        object: s.model.object_stiffness().map(|_| poses.point(&contact)),
        ellipse_force: force,
    })
}
