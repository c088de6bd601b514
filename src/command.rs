//! `[command]` of a scenario file into [`control::RobotOptions`] (issue 16; README "On a
//! real robot"): the one place the section's keys are read.

use control::{ContactDetection, RobotOptions, Tank, Transition};

use crate::error::Error;
use crate::file::{CommandSection, Detection, Preset};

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
    let section: CommandSection = toml::from_str(text).map_err(|e| {
        // A value that does not fit its key (a bad word, a wrong type) names the key as a
        // scenario file's `[command]` does: the text is read again under that header, and
        // the line is given back in the caller's text (one header line fewer).
        let wrapped = format!("[command]\n{text}");
        let source = crate::locate::Source {
            name: origin,
            text: &wrapped,
        };
        match source.parse::<CommandText>() {
            Err(Error::Field {
                file,
                line,
                field,
                message,
            }) => Error::Field {
                file,
                line: line.map(|l| l.saturating_sub(1)),
                field,
                message,
            },
            _ => Error::Toml {
                file: origin.to_owned(),
                message: format!("[command]: {e}"),
            },
        }
    })?;
    robot_options(&section).map_err(|(field, message)| Error::Field {
        file: origin.to_owned(),
        line: None,
        field,
        message,
    })
}

/// `[command]` alone, to read [`robot_options_from_toml`]'s text with a scenario's key
/// names.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct CommandText {
    #[allow(dead_code)]
    command: CommandSection,
}

/// The options `[command]` asks for (also the Python `Controller(command={...})`); errors
/// name the key (`"[command] <key>"`) and say what is wrong. Ranges are checked by the
/// control crate's builder.
///
/// # Errors
/// `(key, message)` for a key that needs another (the words were read with the file).
pub fn robot_options(c: &CommandSection) -> Result<RobotOptions, (String, String)> {
    let key = |k: &str| k.to_owned();
    let mut o = match c.preset {
        None | Some(Preset::Default) => RobotOptions::default(),
        Some(Preset::Robot) => RobotOptions::robot(),
        Some(Preset::Off) => RobotOptions::off(),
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
    if let Some(limit) = &c.torque_limit {
        o.torque_limit = limit.clone();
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
    match (c.contact_detection, c.contact_make, c.contact_lose) {
        (None | Some(Detection::Given), None, None) => {}
        (Some(Detection::Wrench), Some(make), Some(lose)) => {
            o.contact = ContactDetection::Wrench { make, lose };
        }
        (Some(Detection::Wrench), ..) => {
            return Err((
                key("contact_detection"),
                "\"wrench\" needs contact_make and contact_lose [N]".into(),
            ));
        }
        (None | Some(Detection::Given), ..) => {
            return Err((
                key("contact_make"),
                "applies only with contact_detection = \"wrench\"".into(),
            ));
        }
    }
    if let Some(f) = c.free_arm_floor {
        o.free_arm_floor = Some(f);
    }
    if let Some(s) = c.self_motion_stiffness {
        o.self_motion = s;
    }
    Ok(o)
}
