//! `multipoint step`: what the controller (`control::step`) commands at given states of a
//! scenario: the torques of eq. (32), `K_j`, the chosen points, the solve's status.

use std::path::PathBuf;

use multipoint::Scenario;
use multipoint::control::{self, ControlData, ControlModel};
use multipoint::report::{matrix_text, rows};
use multipoint::solver::{Evaluation, Method};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The scenario file (TOML).
    scenario: PathBuf,
    /// paper | active-stiffness | free-end | exact (default: the scenario's `[solver]` method).
    #[arg(long)]
    method: Option<String>,
    /// Joint positions, comma-separated (default: the scenario's q) [rad or m].
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    q: Option<Vec<f64>>,
    /// Joint velocities (default zero) [rad/s or m/s].
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    qdot: Option<Vec<f64>>,
    /// Desired joint positions (default: the scenario's q) [rad or m].
    #[arg(long = "q-d", value_delimiter = ',', allow_negative_numbers = true)]
    q_d: Option<Vec<f64>>,
    /// A JSON file with a list of states `{"q": [...], "qdot": [...], "q_d": [...],
    /// "contact": bool, "force": [...]}` (all but q optional, defaults as above; contact:
    /// the caller's contact state, force: the measured contact force \[N\] for
    /// `[command] contact_detection = "wrench"`) run through one controller in order, one
    /// tick of `[command] period` each: the selection's hysteresis, the stiffness
    /// transition, the start ramp and the tank carry from tick to tick; prints a list.
    /// A single state (without --states) is the law's value there: no start ramp.
    #[arg(long, conflicts_with_all = ["q", "qdot", "q_d"])]
    states: Option<PathBuf>,
    /// Also evaluate the closed chain at every tick (`C_true`, stability).
    #[arg(long)]
    evaluate: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// One state of `--states`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct State {
    q: Vec<f64>,
    qdot: Option<Vec<f64>>,
    q_d: Option<Vec<f64>>,
    contact: Option<bool>,
    force: Option<Vec<f64>>,
}

#[derive(Debug, Serialize)]
struct Chosen {
    name: String,
    obstacle: String,
    link: String,
    point: [f64; 3],
    distance: f64,
    normal: [f64; 3],
    rotation: Vec<Vec<f64>>,
}

/// `evaluation` of a tick: the closed-chain stiffness `K_theta`, then the
/// [`Evaluation`] as it serialises (`solve --json`'s keys).
#[derive(Debug, Serialize)]
struct TickEvaluation {
    #[serde(serialize_with = "multipoint::numeric::ser::rows")]
    closed_chain_stiffness: DMatrix<f64>,
    #[serde(flatten)]
    evaluation: Evaluation,
}

/// One tick's output.
#[derive(Debug, Serialize)]
struct Tick {
    method: String,
    joints: Vec<String>,
    tau: Vec<f64>,
    joint_stiffness: Vec<Vec<f64>>,
    rank: usize,
    realizable: bool,
    bounded: bool,
    chosen_points: Vec<Chosen>,
    evaluation: Option<TickEvaluation>,
    /// `K_g`, the stiffness the applied `joint_stiffness` moves toward.
    target_stiffness: Vec<Vec<f64>>,
    /// `max_i |tau_i - tau_i(previous tick)|` [N m] (null on the first tick).
    tau_step: Option<f64>,
    tank_level: Option<f64>,
    held_back: bool,
    /// Per joint, `tau_law - tau` taken off by the torque and torque-rate limits.
    saturation: Vec<f64>,
    near_position_limit: Vec<bool>,
    in_contact: bool,
    self_motion_directions: usize,
}

fn tick(model: &ControlModel, command: &control::Command, previous: Option<&[f64]>) -> Tick {
    let chain = model.chain();
    let chosen_points = command
        .chosen_points()
        .iter()
        .map(|c| Chosen {
            name: model.obstacle_point_name(c.obstacle).to_owned(),
            obstacle: model
                .obstacles()
                .map(|o| o.scene.obstacle_name(c.obstacle).to_owned())
                .unwrap_or_default(),
            link: chain.link_name(c.link).to_owned(),
            point: [c.offset.x, c.offset.y, c.offset.z],
            distance: c.distance,
            normal: [c.normal.x, c.normal.y, c.normal.z],
            rotation: (0..3)
                .map(|i| (0..3).map(|j| c.rotation[(i, j)]).collect())
                .collect(),
        })
        .collect();
    Tick {
        method: model.method().name().to_owned(),
        joints: chain.joint_names().into_iter().map(str::to_owned).collect(),
        tau: command.tau().iter().copied().collect(),
        joint_stiffness: rows(command.joint_stiffness()),
        rank: command.rank(),
        realizable: command.realizable(),
        bounded: command.bounded(),
        chosen_points,
        evaluation: command.evaluation().map(|e| TickEvaluation {
            closed_chain_stiffness: e.closed_chain_stiffness.clone(),
            evaluation: e.clone(),
        }),
        target_stiffness: rows(command.target_stiffness()),
        tau_step: previous.map(|p| {
            p.iter()
                .zip(command.tau().iter())
                .fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()))
        }),
        tank_level: command.tank_level(),
        held_back: command.held_back(),
        saturation: command.saturation().iter().copied().collect(),
        near_position_limit: command.near_position_limit().to_vec(),
        in_contact: command.in_contact(),
        self_motion_directions: command.self_motion_directions(),
    }
}

pub fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let scenario = Scenario::load(&args.scenario)?;
    let method: Option<Method> = args.method.as_deref().map(str::parse).transpose()?;
    let mut model = scenario.model_for(method);
    if args.states.is_none() {
        // One state: the law's value there, not the first tick of a start.
        let mut robot = model.robot().clone();
        if let Some(t) = &mut robot.transition {
            t.ramp = false;
        }
        model = model.with_robot(robot)?;
    }
    let mut data = ControlData::new(&model);
    data.set_evaluation(args.evaluate);
    let zeros = vec![0.0; model.dof()];
    let states: Vec<State> = match &args.states {
        Some(path) => {
            let text =
                std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?
        }
        None => vec![State {
            q: args.q.clone().unwrap_or_else(|| scenario.q.clone()),
            qdot: args.qdot.clone(),
            q_d: args.q_d.clone(),
            contact: None,
            force: None,
        }],
    };
    let mut ticks: Vec<Tick> = Vec::with_capacity(states.len());
    let control_error = |source| multipoint::Error::Control {
        file: scenario.name(),
        source: Box::new(source),
    };
    for state in &states {
        if let Some(c) = state.contact {
            data.set_contact(c);
        }
        if let Some(f) = &state.force {
            data.set_measured_force(f).map_err(control_error)?;
        }
        let command = control::step(
            &model,
            &mut data,
            &state.q,
            state.qdot.as_deref().unwrap_or(&zeros),
            state.q_d.as_deref().unwrap_or(&scenario.q),
        )
        .map_err(control_error)?;
        let previous = ticks.last().map(|t| t.tau.as_slice());
        let t = tick(&model, command, previous);
        ticks.push(t);
    }
    if args.json {
        if args.states.is_some() {
            println!("{}", serde_json::to_string_pretty(&ticks)?);
        } else {
            println!("{}", serde_json::to_string_pretty(&ticks[0])?);
        }
    } else {
        for t in &ticks {
            println!(
                "method {}: rank {} realizable {} bounded {}\ntau = {:?}\njoint stiffness K_j:\n{}",
                t.method,
                t.rank,
                t.realizable,
                t.bounded,
                t.tau,
                matrix_text(&t.joint_stiffness)
            );
            for c in &t.chosen_points {
                println!(
                    "chosen point {} on {}, {:.4} m from {}",
                    c.name, c.link, c.distance, c.obstacle
                );
            }
        }
    }
    Ok(())
}
