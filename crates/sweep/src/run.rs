//! [`Sweep`]: a scenario run at every sample of a [`Grid`], in parallel with rayon: a
//! solve per sample (`control::solve` with the closed-chain evaluation), or with
//! [`Options::simulate`] a short simulation of the sample's variant of the scenario.

use std::ops::Range;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Mutex, PoisonError};

use nalgebra::{DMatrix, Isometry3, Translation3};
use rayon::prelude::*;

use multipoint::Scenario;
use multipoint::control::{self, ControlData, ControlModel};
use multipoint::solver::Method;

use crate::error::{Error, Result};
use crate::grid::{Grid, Sample, Space};
use crate::variant;

/// How a sweep runs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Options {
    /// The method (default: the scenario's).
    pub method: Option<Method>,
    /// A simulation per sample instead of a solve alone.
    pub simulate: bool,
    /// With `simulate`: the simulated time per sample \[s\] (default: the scenario's
    /// `[simulation] duration`).
    pub duration: Option<f64>,
    /// Worker threads (default: rayon's, one per core).
    pub threads: Option<usize>,
}

/// A point chosen near an obstacle in a sample's solve.
#[derive(Debug, Clone, PartialEq)]
pub struct Chosen {
    /// The obstacle's name.
    pub obstacle: String,
    /// The link the point is on.
    pub link: String,
    /// Its distance to the obstacle \[m\] (negative: penetration).
    pub distance: f64,
}

/// What the solve at a sample says (METHOD.md sec. 5).
#[derive(Debug, Clone, PartialEq)]
pub struct Metrics {
    /// The target is met exactly in the method's model.
    pub realizable: bool,
    /// The rank s of what the method inverts.
    pub rank: usize,
    /// The number of target rows r (realizable needs s = r for the paper's method).
    pub rows: usize,
    /// `||C_true - C*||_F / ||C*||_F` (`None` when unbounded) \[-\].
    pub compliance_error: Option<f64>,
    /// Every point is restrained by the closed chain.
    pub bounded: bool,
    /// `sym(K_theta)` is positive semidefinite.
    pub stable: bool,
    /// The smallest eigenvalue of `sym(K_theta)`, `K_theta = K_j + J_m^T K_o J_m` the
    /// closed chain's joint stiffness \[N m/rad\]: the stability margin.
    pub min_eigenvalue: f64,
    /// The points chosen near obstacles.
    pub chosen: Vec<Chosen>,
}

/// What a sample's simulation says.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulated {
    /// The run settled ([`multipoint::Summary::settled`]).
    pub settled: bool,
    /// The largest contact force on any obstacle \[N\] (`None` without contact).
    pub peak_contact_force: Option<f64>,
    /// `||x(T) - C* f|| / ||C* f||` over every targeted row: how far the final
    /// displacements are from what the target compliance promises under the applied
    /// forces `f` (`None` without forces) \[-\].
    pub displacement_error: Option<f64>,
}

/// One sample's result.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// The sample.
    pub sample: Sample,
    /// The solve's metrics (`None` when the solve failed).
    pub metrics: Option<Metrics>,
    /// The simulation's (with [`Options::simulate`]; `None` when it failed).
    pub simulation: Option<Simulated>,
    /// Why the sample is not a success: the error, or the first of not realizable,
    /// unbounded, unstable, not settled. `None` when all hold.
    pub failure: Option<String>,
}

/// A scenario ready to sweep over a grid: the model, the nominal obstacle poses, the
/// grid over the scenario's joints and obstacles.
#[derive(Debug)]
pub struct Sweep<'s> {
    scenario: &'s Scenario,
    text: String,
    grid: Grid,
    space: Space,
    model: ControlModel,
    poses: Vec<Isometry3<f64>>,
    options: Options,
    /// The pool of [`Options::threads`] threads, built once: building one per run costs
    /// its threads' start and stop each time (on 2 cores a 256-sample sweep ran 1.2-1.5x
    /// faster on 2 threads than on 1 with a pool per run, 1.85-2.0x with this one).
    pool: Option<rayon::ThreadPool>,
}

/// A worker's scratch: one [`ControlData`] (every buffer sized once) and the model of
/// the last object scale it met.
#[derive(Debug)]
pub struct Worker {
    data: ControlData,
    scaled: Option<(u64, ControlModel)>,
}

impl Space {
    /// What `scenario` offers a grid: its chain's joints and its obstacles.
    pub fn of(scenario: &Scenario) -> Space {
        Space {
            joints: scenario
                .chain
                .joint_names()
                .into_iter()
                .map(str::to_owned)
                .collect(),
            q: scenario.q.clone(),
            obstacles: scenario.scene.as_ref().map_or_else(Vec::new, |s| {
                (0..s.obstacle_count())
                    .map(|i| s.obstacle_name(i).to_owned())
                    .collect()
            }),
            object: scenario.model.object_compliance().is_some(),
        }
    }
}

/// An error with its causes, on one line.
fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut source = e.source();
    while let Some(c) = source {
        s += &format!(": {c}");
        source = c.source();
    }
    s
}

impl<'s> Sweep<'s> {
    /// A sweep of `scenario` (loaded from `text`) over `grid` (parsed against
    /// [`Space::of`] the same scenario).
    ///
    /// # Errors
    /// [`Error::Options`] for `force_scale` without `simulate`, `simulate` without a
    /// `[simulation]` section, a non-positive duration, zero threads or a thread pool
    /// the system refuses.
    pub fn new(
        scenario: &'s Scenario,
        text: &str,
        grid: Grid,
        options: Options,
    ) -> Result<Sweep<'s>> {
        if grid.scales_forces() && !options.simulate {
            return Err(Error::Options(
                "force_scale changes only a simulation (--simulate): K_j does not depend on the forces"
                    .into(),
            ));
        }
        if options.simulate && scenario.file.simulation.is_none() {
            return Err(Error::Options(format!(
                "{}: --simulate needs a [simulation] section",
                scenario.name()
            )));
        }
        if let Some(d) = options.duration
            && !(d.is_finite() && d > 0.0)
        {
            return Err(Error::Options(format!(
                "the duration must be positive, got {d}"
            )));
        }
        if options.threads == Some(0) {
            return Err(Error::Options("threads must be at least 1".into()));
        }
        let pool = options
            .threads
            .map(|n| {
                rayon::ThreadPoolBuilder::new()
                    .num_threads(n)
                    .build()
                    .map_err(|e| Error::Options(format!("a pool of {n} threads: {e}")))
            })
            .transpose()?;
        let model = scenario.model_for(options.method);
        // The obstacles' poses in the file, also when no policy chooses points from them
        // (a simulation's contact still meets them).
        let poses = scenario.scene.as_ref().map_or_else(Vec::new, |scene| {
            let d = multipoint::geometry::Distances::new(scene);
            (0..scene.obstacle_count())
                .map(|i| *d.obstacle_pose(i))
                .collect()
        });
        Ok(Sweep {
            space: Space::of(scenario),
            scenario,
            text: text.to_owned(),
            grid,
            model,
            poses,
            options,
            pool,
        })
    }

    /// The grid.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// What the grid varies.
    pub fn space(&self) -> &Space {
        &self.space
    }

    /// The options.
    pub fn options(&self) -> &Options {
        &self.options
    }

    /// The scenario.
    pub fn scenario(&self) -> &Scenario {
        self.scenario
    }

    /// The method's name.
    pub fn method(&self) -> &'static str {
        self.model.method().name()
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.grid.len()
    }

    /// Whether there is no sample (never: a grid has one at least).
    pub fn is_empty(&self) -> bool {
        self.grid.is_empty()
    }

    /// A worker's scratch for this sweep.
    pub fn worker(&self) -> Worker {
        Worker {
            data: ControlData::new(&self.model),
            scaled: None,
        }
    }

    /// Every sample, in parallel; `progress` is called with the count done after each.
    pub fn run(&self, progress: &(dyn Fn(usize) + Sync)) -> Vec<Record> {
        self.run_range(0..self.len(), progress)
    }

    /// The samples `range` (within `0..len()`), in parallel over rayon's threads (or
    /// [`Options::threads`] of them), in index order. A sample's result depends on its
    /// index alone, not on the thread or the other samples: each one sets every
    /// obstacle's pose and forgets the selection's hysteresis before it solves.
    ///
    /// The range is cut into contiguous blocks, each run in order on one [`Worker`]; a
    /// finished block hands its worker to the next one, so that at most one worker (a
    /// [`ControlData`], about a solve's cost) is built per thread and its cached
    /// object-scale model carries over: for solves at least `MIN_BLOCK` (4) samples a
    /// block, at least one and at most `BLOCKS_PER_THREAD` (16) blocks per thread; for
    /// simulations a block per sample.
    ///
    /// # Panics
    /// If `range` reaches past `len()`.
    pub fn run_range(&self, range: Range<usize>, progress: &(dyn Fn(usize) + Sync)) -> Vec<Record> {
        assert!(
            range.end <= self.len(),
            "samples {range:?} of {}",
            self.len()
        );
        let done = AtomicUsize::new(0);
        let job = || {
            let pieces = blocks(
                range.clone(),
                rayon::current_num_threads(),
                self.options.simulate,
            );
            // Workers a finished block handed back: at most one per thread is ever built.
            // Boxed: a `Worker` is large (its `ControlData` holds its buffers inline), and
            // moving it into and out of this list by value copied it twice per block
            // (callgrind: 10.8 k instructions of memcpy per move, 21.6 k per block, about
            // an eighth of a sample).
            let spare: Mutex<Vec<Box<Worker>>> = Mutex::new(Vec::new());
            let take = || spare.lock().unwrap_or_else(PoisonError::into_inner).pop();
            let out: Vec<Vec<Record>> = pieces
                .into_par_iter()
                .map(|block| {
                    let mut worker = take().unwrap_or_else(|| Box::new(self.worker()));
                    let records = block
                        .map(|i| {
                            let record = self.run_one(i, &mut worker);
                            progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                            record
                        })
                        .collect();
                    spare
                        .lock()
                        .unwrap_or_else(PoisonError::into_inner)
                        .push(worker);
                    records
                })
                .collect();
            out.into_iter().flatten().collect()
        };
        match &self.pool {
            None => job(),
            Some(pool) => pool.install(job),
        }
    }

    /// The records of samples `range` that never came back (a chunk lost on a cluster):
    /// their samples, no metrics, and `why` as the failure, so a caller reports them
    /// instead of leaving a hole.
    ///
    /// # Panics
    /// If `range` reaches past `len()`.
    pub fn lost(&self, range: Range<usize>, why: &str) -> Vec<Record> {
        range
            .map(|i| Record {
                sample: self.grid.sample(i, &self.space),
                metrics: None,
                simulation: None,
                failure: Some(why.to_owned()),
            })
            .collect()
    }

    /// One sample with `worker`'s scratch.
    pub fn run_one(&self, index: usize, worker: &mut Worker) -> Record {
        let sample = self.grid.sample(index, &self.space);
        let metrics = self.solve(&sample, worker);
        let simulation = self.options.simulate.then(|| self.simulate(&sample));
        let failure = match (&metrics, &simulation) {
            (Err(e), _) | (_, Some(Err(e))) => Some(e.clone()),
            (Ok(m), s) => reason(m, s.as_ref().and_then(|s| s.as_ref().ok())),
        };
        Record {
            metrics: metrics.ok(),
            simulation: simulation.and_then(std::result::Result::ok),
            failure,
            sample,
        }
    }

    /// The model at the sample's object scale (the worker keeps the last one built).
    fn model<'w>(
        &'w self,
        scale: f64,
        scaled: &'w mut Option<(u64, ControlModel)>,
    ) -> std::result::Result<&'w ControlModel, String> {
        // A scale of exactly 1 is the scenario's own object.
        if scale.to_bits() == 1.0f64.to_bits() {
            return Ok(&self.model);
        }
        if scaled
            .as_ref()
            .is_none_or(|(bits, _)| *bits != scale.to_bits())
        {
            let c = self
                .model
                .object_compliance()
                .expect("object_scale needs an object (checked by the grid)")
                .map(|x| variant::scaled_compliance(x, scale));
            let model = self
                .model
                .clone()
                .with_object_compliance(c)
                .map_err(|e| format!("object_scale {scale}: {}", chain(&e)))?;
            *scaled = Some((scale.to_bits(), model));
        }
        Ok(&scaled.as_ref().expect("set above").1)
    }

    /// The solve at a sample: the obstacles moved, the selection's history forgotten,
    /// `control::solve` at its configuration.
    fn solve(&self, sample: &Sample, worker: &mut Worker) -> std::result::Result<Metrics, String> {
        let Worker { data, scaled } = worker;
        let model = self.model(sample.object_scale, scaled)?;
        // Without an obstacle policy the solve does not see the obstacles.
        let poses = if model.obstacles().is_some() {
            &self.poses[..]
        } else {
            &[]
        };
        for (i, (pose, offset)) in poses.iter().zip(&sample.offsets).enumerate() {
            let moved = Isometry3::from_parts(
                Translation3::from(pose.translation.vector + offset),
                pose.rotation,
            );
            data.set_obstacle_pose(&self.space.obstacles[i], &moved)
                .map_err(|e| chain(&e))?;
        }
        data.reset_selection();
        let solution = control::solve(model, data, &sample.q)
            .map_err(|e| format!("{}: {}", self.scenario.name(), chain(&e)))?;
        let e = &solution.evaluation;
        let chosen = data
            .command()
            .chosen_points()
            .iter()
            .map(|p| Chosen {
                obstacle: self.space.obstacles[p.obstacle].clone(),
                link: self
                    .scenario
                    .chain
                    .link(p.link)
                    .map_or_else(|_| format!("{:?}", p.link), |l| l.name.clone()),
                distance: p.distance,
            })
            .collect();
        Ok(Metrics {
            realizable: solution.realizable,
            rank: solution.rank,
            rows: solution.target_stiffness.nrows(),
            compliance_error: e.compliance_error,
            bounded: e.bounded,
            stable: e.stable,
            // The solver's own eigenvalues when its stability test computed them (every
            // sample whose K_theta is not certified positive definite), else computed here.
            min_eigenvalue: e
                .min_eigenvalue
                .unwrap_or_else(|| min_eigenvalue(&e.closed_chain_stiffness)),
            chosen,
        })
    }

    /// The sample's variant of the scenario, simulated.
    fn simulate(&self, sample: &Sample) -> std::result::Result<Simulated, String> {
        let variant = variant::scenario(
            self.scenario,
            &self.text,
            &self.space,
            sample,
            self.options.duration,
        )
        .map_err(|e| chain(&e))?;
        let outcome = variant
            .simulate_with(self.options.method, sample.force_scale, None, |_| {})
            .map_err(|e| chain(&e))?;
        Ok(Simulated {
            settled: outcome.summary.settled,
            peak_contact_force: outcome.summary.peak_contact_force,
            displacement_error: displacement_error(&variant, &outcome, self.options.method),
        })
    }
}

/// Fewest samples in a solve's block. A block no longer builds a [`Worker`] (it takes the
/// boxed one a finished block handed back): what is left is two uncontended locks of the
/// spare list, one `Vec` of records and one rayon split. Measured (callgrind,
/// `per_sample_calls run1`, 256 samples): 32 blocks of 8 cost 166.4 k instructions per
/// sample, against 166.8 k for 8 blocks of 32 with unboxed workers; a sample is about
/// 147 k (one solve) and more.
const MIN_BLOCK: usize = 4;

/// Most blocks per thread for solves. The parallel loop ends when the last block does:
/// the other threads idle for about half a block on average, `1 / (2 BLOCKS_PER_THREAD)`
/// of a thread's share. With 16 that is 1/32, so 2 threads on 256 samples (32 blocks of
/// 8) wait about 4 samples' time, for a speed-up of about 2 x 256 / (256 + 4) = 1.97x on
/// idle cores (4 blocks of 32 a thread: about 1.88x). A thread that falls behind (a
/// slower region of the grid, a core taken by another process) leaves at most 1/16 of
/// its share for the others to steal.
const BLOCKS_PER_THREAD: usize = 16;

/// `range` cut into contiguous blocks, in order, of sizes differing by at most one:
/// - solves: `len / MIN_BLOCK` blocks, but at least `threads` (every thread has work)
///   and at most `threads * BLOCKS_PER_THREAD`;
/// - simulations (`simulate`): one block per sample, since a worker costs one solve
///   against a simulation's thousands, and the samples' run times differ most.
///
/// Never more blocks than samples, and none for an empty range.
fn blocks(range: Range<usize>, threads: usize, simulate: bool) -> Vec<Range<usize>> {
    let len = range.len();
    let threads = threads.max(1);
    let count = if simulate {
        len
    } else {
        (len / MIN_BLOCK)
            .clamp(threads, threads * BLOCKS_PER_THREAD)
            .min(len)
    };
    let mut out = Vec::with_capacity(count);
    let mut start = range.start;
    for b in 0..count {
        let size = len / count + usize::from(b < len % count);
        out.push(start..start + size);
        start += size;
    }
    out
}

/// The smallest eigenvalue of `sym(k)` (`+inf` for an empty matrix).
pub fn min_eigenvalue(k: &DMatrix<f64>) -> f64 {
    let sym = (k + k.transpose()) * 0.5;
    sym.symmetric_eigenvalues()
        .iter()
        .fold(f64::INFINITY, |a, v| a.min(*v))
}

/// The first thing that fails at a sample, if any.
fn reason(m: &Metrics, s: Option<&Simulated>) -> Option<String> {
    if !m.realizable {
        Some(format!(
            "not realizable: rank {} of {} target rows",
            m.rank, m.rows
        ))
    } else if !m.bounded {
        Some("unbounded: a point is not restrained by the closed chain".into())
    } else if !m.stable {
        Some(format!(
            "unstable: sym(K_theta) has the eigenvalue {:.6e}",
            m.min_eigenvalue
        ))
    } else if s.is_some_and(|s| !s.settled) {
        Some("not settled".into())
    } else {
        None
    }
}

/// `||x(T) - C* f|| / ||C* f||` over the targeted rows of the run's points (`None`
/// without forces).
fn displacement_error(
    scenario: &Scenario,
    outcome: &multipoint::Outcome,
    method: Option<Method>,
) -> Option<f64> {
    let model = scenario.model_for(method);
    let chosen = outcome.points.len() - model.points().len() - 1;
    let c_star = model.problem(chosen).target_compliance();
    let f = outcome.stacked_forces()?;
    let last = outcome.trace.displacement.last()?;
    let blocks = outcome.row_blocks();
    let mut x = nalgebra::DVector::zeros(f.len());
    for (i, p) in outcome.points.iter().enumerate() {
        for (k, row) in p.frame.rows.iter().enumerate() {
            x[blocks[i].start + k] = last[i][row];
        }
    }
    let target = c_star * f;
    let norm = target.norm();
    (norm > 0.0).then(|| (x - &target).norm() / norm)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The blocks tile the range in order (so concatenating their records keeps the
    /// index order), sizes differ by at most one, and their count follows the rule:
    /// every thread has a block, a block holds at least MIN_BLOCK solves unless that
    /// would leave a thread idle, at most BLOCKS_PER_THREAD per thread, and no fewer
    /// blocks than those rules allow.
    #[test]
    fn blocks_tile_the_range() {
        for threads in [1, 2, 3, 8] {
            for len in [0, 1, 2, 5, 31, 32, 64, 100, 256, 1000, 100_000] {
                for simulate in [false, true] {
                    let range = 7..7 + len;
                    let b = blocks(range.clone(), threads, simulate);
                    let flat: Vec<usize> = b.iter().cloned().flatten().collect();
                    assert_eq!(flat, range.clone().collect::<Vec<_>>());
                    let sizes: Vec<usize> = b.iter().map(ExactSizeIterator::len).collect();
                    if let (Some(lo), Some(hi)) = (sizes.iter().min(), sizes.iter().max()) {
                        assert!(hi - lo <= 1 && *lo >= 1, "{sizes:?}");
                    }
                    let n = b.len();
                    if simulate {
                        assert_eq!(n, len);
                    } else {
                        assert!(n <= threads * BLOCKS_PER_THREAD);
                        assert!(n >= threads.min(len), "{threads} threads, {len}: {n}");
                        if n > threads {
                            assert!(len / n >= MIN_BLOCK, "{threads} threads, {len}: {n}");
                        }
                        // As many blocks as allowed: one more would be too small.
                        if n < threads * BLOCKS_PER_THREAD && n >= threads && n < len {
                            assert!(len / (n + 1) < MIN_BLOCK, "{threads} threads, {len}: {n}");
                        }
                    }
                }
            }
        }
    }
}
