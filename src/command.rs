//! `[command]` of a scenario file into [`control::RobotOptions`] (issue 16; README "On a
//! real robot"): the one place the section's keys are read.

use control::{ContactDetection, RobotOptions, SelfMotion, Tank, TorqueLimit, Transition};

use crate::error::Error;
use crate::file::{CommandSection, ValueOrWord};

/// The options of a `[command]` section written as TOML text on its own (the section's
/// keys, e.g. `preset = "robot"` and `torque_limit = [...]`, without the `[command]`
/// header): what the C API's `mp_options.command` passes. The result replaces the
/// scenario's section as a whole, as Python's `Controller(command={...})` does; the
/// ranges are checked when the options meet a model
/// ([`control::ControlModel::with_robot`]). `origin` names the text in messages.
///
/// # Errors
/// [`Error::Toml`] for text that is not TOML or names an unknown key (the parser's line
/// and column); [`Error::Field`] naming `[command] <key>` for a bad word or a key that
/// needs another.
pub fn robot_options_from_toml(text: &str, origin: &str) -> crate::Result<RobotOptions> {
    let section: CommandSection = toml::from_str(text).map_err(|e| Error::Toml {
        file: origin.to_owned(),
        message: format!("[command]: {e}"),
    })?;
    robot_options(&section).map_err(|(field, message)| Error::Field {
        file: origin.to_owned(),
        field,
        message,
    })
}

/// The options `[command]` asks for (also the Python `Controller(command={...})`); errors
/// name the key (`"[command] <key>"`) and say what is wrong. Ranges are checked by the
/// control crate's builder.
///
/// # Errors
/// `(key, message)` for an unknown preset or word, or a key that needs another.
pub fn robot_options(c: &CommandSection) -> Result<RobotOptions, (String, String)> {
    let key = |k: &str| format!("[command] {k}");
    let mut o = match c.preset.as_deref() {
        None | Some("default") => RobotOptions::default(),
        Some("robot") => RobotOptions::robot(),
        Some("off") => RobotOptions::off(),
        Some(other) => {
            return Err((
                key("preset"),
                format!("must be \"default\", \"robot\" or \"off\", got \"{other}\""),
            ));
        }
    };
    if let Some(p) = c.period {
        o.period = p;
    }
    match c.transition {
        Some(false) => o.transition = None,
        Some(true) if o.transition.is_none() => o.transition = Some(Transition::default()),
        _ => {}
    }
    let transition_keys = [
        ("stiffness_rate", c.stiffness_rate.is_some()),
        ("transition_torque_rate", c.transition_torque_rate.is_some()),
        ("ramp", c.ramp.is_some()),
    ];
    match &mut o.transition {
        Some(t) => {
            if let Some(r) = c.stiffness_rate {
                t.stiffness_rate = r;
            }
            if let Some(r) = c.transition_torque_rate {
                t.torque_rate = r;
            }
            if let Some(r) = c.ramp {
                t.ramp = r;
            }
        }
        None => {
            if let Some((k, _)) = transition_keys.iter().find(|(_, given)| *given) {
                return Err((key(k), "applies only with the transition on".into()));
            }
        }
    }
    match c.tank {
        Some(false) => o.tank = None,
        Some(true) if o.tank.is_none() => o.tank = Some(Tank::default()),
        _ => {}
    }
    let tank_keys = [
        ("tank_initial", c.tank_initial),
        ("tank_max", c.tank_max),
        ("tank_min", c.tank_min),
        ("tank_fill", c.tank_fill),
    ];
    match &mut o.tank {
        Some(t) => {
            for (k, v) in tank_keys {
                if let Some(v) = v {
                    match k {
                        "tank_initial" => t.initial = v,
                        "tank_max" => t.max = v,
                        "tank_min" => t.min = v,
                        _ => t.fill = v,
                    }
                }
            }
        }
        None => {
            if let Some((k, _)) = tank_keys.iter().find(|(_, v)| v.is_some()) {
                return Err((key(k), "applies only with tank = true".into()));
            }
        }
    }
    match &c.torque_limit {
        None => {}
        Some(ValueOrWord::Word(w)) if w == "urdf" => o.torque_limit = TorqueLimit::Urdf,
        Some(ValueOrWord::Word(w)) if w == "none" => o.torque_limit = TorqueLimit::Off,
        Some(ValueOrWord::List(v)) => o.torque_limit = TorqueLimit::Values(v.clone()),
        Some(other) => {
            return Err((
                key("torque_limit"),
                format!("must be \"urdf\", \"none\" or one limit per joint, got {other:?}"),
            ));
        }
    }
    if let Some(r) = c.torque_rate_limit {
        o.torque_rate_limit = Some(r);
    }
    if let Some(m) = c.position_margin {
        o.position_margin = m;
    }
    if let Some(k) = c.position_repulsion {
        o.position_repulsion = Some(k);
    }
    match (
        c.contact_detection.as_deref(),
        c.contact_make,
        c.contact_lose,
    ) {
        (None | Some("given"), None, None) => {}
        (Some("wrench"), Some(make), Some(lose)) => {
            o.contact = ContactDetection::Wrench { make, lose };
        }
        (Some("wrench"), ..) => {
            return Err((
                key("contact_detection"),
                "\"wrench\" needs contact_make and contact_lose [N]".into(),
            ));
        }
        (None | Some("given"), ..) => {
            return Err((
                key("contact_make"),
                "applies only with contact_detection = \"wrench\"".into(),
            ));
        }
        (Some(other), ..) => {
            return Err((
                key("contact_detection"),
                format!("must be \"given\" or \"wrench\", got \"{other}\""),
            ));
        }
    }
    if let Some(f) = c.free_arm_floor {
        o.free_arm_floor = Some(f);
    }
    match &c.self_motion_stiffness {
        None => {}
        Some(ValueOrWord::Word(w)) if w == "default" => o.self_motion = SelfMotion::Default,
        Some(ValueOrWord::Word(w)) if w == "none" => o.self_motion = SelfMotion::Off,
        Some(ValueOrWord::Number(k)) => o.self_motion = SelfMotion::Stiffness(*k),
        Some(other) => {
            return Err((
                key("self_motion_stiffness"),
                format!("must be a number, \"default\" or \"none\", got {other:?}"),
            ));
        }
    }
    Ok(o)
}
