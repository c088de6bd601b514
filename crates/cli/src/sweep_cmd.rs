//! `multipoint sweep`: a scenario solved (or simulated) at every sample of a grid, in
//! parallel (crates/sweep); this file parses the flags, shows the progress bar, writes
//! the files and draws the heatmaps.

use std::path::PathBuf;
use std::time::Instant;

use multipoint::Scenario;
use multipoint::solver::Method;
use sweep::{Grid, Heatmap, Options, Space, Summary, Sweep, Table};

use crate::plot;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// The grid: items KEY=VALUES (a joint, object_scale, force_scale, obstacle.NAME.x|y|z,
    /// configurations=FILE.csv, samples, seed; VALUES lo:hi:n, a,b,c or lo~hi), or a file of them.
    #[arg(long)]
    grid: String,
    /// paper | active-stiffness | free-end | exact (default: the scenario's `[solver]` method).
    #[arg(long)]
    method: Option<String>,
    /// Output directory (created): samples.csv, summary.json, heatmap_METRIC.svg, sweep.html (and samples.parquet).
    #[arg(long)]
    out: PathBuf,
    /// A simulation per sample (settled, peak contact force, displacement error) besides the solve.
    #[arg(long)]
    simulate: bool,
    /// With --simulate: the simulated time per sample, in seconds (default: `[simulation] duration`).
    #[arg(long)]
    duration: Option<f64>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    threads: Option<usize>,
    /// The two joints the heatmaps span, `X,Y` (default: the grid's first two joint axes).
    #[arg(long)]
    heatmap: Option<String>,
    /// The metric sweep.html colours the samples by first (the page switches): one of the
    /// heatmaps' (default compliance_error).
    #[arg(long)]
    color: Option<String>,
    /// Also write samples.parquet, the same columns (needs the `parquet` cargo feature).
    #[arg(long)]
    parquet: bool,
}

pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    if args.parquet && !cfg!(feature = "parquet") {
        return Err(
            "--parquet: this multipoint was built without the `parquet` feature \
             (cargo build --release -p multipoint-cli --features parquet)"
                .into(),
        );
    }
    let text = std::fs::read_to_string(&args.scenario).map_err(|source| multipoint::Error::Io {
        path: args.scenario.clone(),
        source,
    })?;
    let scenario = Scenario::from_toml(&text, &args.scenario)?;
    let method: Option<Method> = args.method.as_deref().map(str::parse).transpose()?;
    let grid = Grid::from_arg(&args.grid, &Space::of(&scenario))?;
    let options = Options {
        method,
        simulate: args.simulate,
        duration: args.duration,
        threads: args.threads,
    };
    let sweep = Sweep::new(&scenario, &text, grid, options)?;
    let pair = match &args.heatmap {
        None => None,
        Some(p) => Some(
            p.split_once(',')
                .ok_or_else(|| format!("--heatmap: '{p}' must be two joints, X,Y"))?,
        ),
    };
    let axes = sweep::heatmap::axes(&sweep, pair)?;
    let metrics = sweep::heatmap::metrics(args.simulate);
    if let Some(c) = &args.color
        && !metrics.contains(&c.as_str())
    {
        return Err(format!("--color: '{c}' is not one of {}", metrics.join(", ")).into());
    }
    std::fs::create_dir_all(&args.out).map_err(|source| multipoint::Error::Io {
        path: args.out.clone(),
        source,
    })?;

    let n = sweep.len();
    let bar = indicatif::ProgressBar::new(n as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} ({elapsed}, {eta} left)",
        )
        .expect("static template")
        .progress_chars("=> "),
    );
    bar.set_message(format!("sweeping {}", args.scenario.display()));
    let start = Instant::now();
    let records = sweep.run(&|_| bar.inc(1));
    let seconds = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let threads = args.threads.unwrap_or_else(rayon_threads);

    let table = Table::new(&sweep, &records);
    sweep::write_csv(&table, &args.out.join("samples.csv"))?;
    #[cfg(feature = "parquet")]
    if args.parquet {
        sweep::write_parquet(&table, &args.out.join("samples.parquet"))?;
    }
    let summary = Summary::new(&sweep, &records, threads, seconds);
    sweep::write_summary(&summary, &args.out.join("summary.json"))?;
    if let Some([x, y]) = &axes {
        for metric in sweep::heatmap::metrics(args.simulate) {
            let Some(map) = Heatmap::new(&sweep, &records, &table, metric, x, y) else {
                continue;
            };
            let path = args.out.join(format!("heatmap_{metric}.svg"));
            plot::heatmap(
                &path,
                &plot::Heatmap {
                    title: format!(
                        "{}: {metric} ({}, {})",
                        scenario.title(),
                        sweep.method(),
                        match n / (x.1.len() * y.1.len()) {
                            1 => "one sample per cell".to_owned(),
                            k => format!("mean over {k} samples per cell"),
                        }
                    ),
                    x_label: &map.x.0,
                    y_label: &map.y.0,
                    xs: &map.x.1,
                    ys: &map.y.1,
                    cells: &map.cells,
                    value_label: metric,
                },
            )?;
        }
    }
    let title = format!("{}: {n} samples ({})", scenario.title(), sweep.method());
    sweep::write_page(
        &sweep,
        &records,
        &table,
        &title,
        args.color.as_deref(),
        &args.out.join("sweep.html"),
    )?;
    println!(
        "{n} samples in {seconds:.2} s on {threads} threads: {} realizable, {} bounded, {} stable, {} errors{}",
        summary.realizable,
        summary.bounded,
        summary.stable,
        summary.errors,
        summary
            .settled
            .map_or_else(String::new, |s| format!(", {s} settled"))
    );
    println!("wrote {}", args.out.display());
    Ok(())
}

/// The threads rayon's global pool runs on.
fn rayon_threads() -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
}
