//! The `Controller(...)` keyword arguments, read as the scenario file's sections: each
//! argument is turned into a TOML value and deserialised by the facade's own types
//! (`multipoint::file`), and the model is built by the facade's
//! `multipoint::spec::control_model`, so a scenario and a Python controller accept and
//! refuse the same inputs with the same messages (named here by argument:
//! `contact compliance`, `point 'elbow' link`, `policy within`).

use std::path::Path;
use std::sync::Arc;

use pyo3::exceptions::{PyKeyError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};
use serde::de::DeserializeOwned;

use multipoint::control::ControlModel;
use multipoint::file::{
    CommandSection, ContactArguments, MatrixSpec, ObstacleSection, PointSection, PolicySection,
    SPACES, SolverSection, one_of,
};
use multipoint::solver::Method;
use multipoint::spec::{self, ControllerSpec, Fault};

use crate::error::{Error, to_py};
use crate::robot::Chain;

/// The keyword arguments of `Controller(...)`, as stored for pickling.
pub const ARGUMENTS: [&str; 12] = [
    "space",
    "contact",
    "points",
    "object_compliance",
    "obstacles",
    "policy",
    "method",
    "damping",
    "gravity",
    "rank_tolerance",
    "null_space_stiffness",
    "command",
];

/// A Python value as a TOML value: numbers, strings, booleans, lists and tuples, dicts
/// (a `None` entry is an absent key), numpy arrays and scalars (through `tolist()`),
/// paths (through `os.fspath`).
fn value(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<toml::Value> {
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if obj.cast::<PyInt>().is_ok() {
        let i: i64 = obj
            .extract()
            .map_err(|e| PyValueError::new_err(format!("{what}: {e}")))?;
        return Ok(toml::Value::Integer(i));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(toml::Value::Float(f.value()));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            if v.is_none() {
                continue;
            }
            let k: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("{what}: keys must be strings")))?;
            let entry = value(&v, &format!("{what} {k}"))?;
            table.insert(k, entry);
        }
        return Ok(toml::Value::Table(table));
    }
    if obj.hasattr("__fspath__")? {
        let path = obj.py().import("os")?.call_method1("fspath", (obj,))?;
        return value(&path, what);
    }
    if obj.hasattr("tolist")? {
        return value(&obj.call_method0("tolist")?, what);
    }
    if let Ok(items) = obj.try_iter() {
        let list = items
            .map(|item| value(&item?, what))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(list));
    }
    Err(PyTypeError::new_err(format!(
        "{what}: {} is not a number, a string, a list or a dict",
        obj.get_type().name()?
    )))
}

/// `obj` read as `T`, one of the scenario's section types; `what` names the argument.
/// An unknown or missing key is a `KeyError`, a value of the wrong type a `TypeError`,
/// a bad word or number `multipoint.Error`, each with the deserialiser's message (the one
/// a scenario file gets).
fn section<T: DeserializeOwned>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<T> {
    T::deserialize(value(obj, what)?).map_err(|e: toml::de::Error| {
        let message = format!("{what}: {}", e.message().trim_end());
        let text = e.message();
        if text.starts_with("unknown field") || text.starts_with("missing field") {
            PyKeyError::new_err(message)
        } else if text.starts_with("invalid type") || text.starts_with("invalid length") {
            PyTypeError::new_err(message)
        } else {
            Error::new_err(message)
        }
    })
}

/// `multipoint.Error` for a fault, the field named as the arguments name it.
pub fn fault(f: Fault) -> PyErr {
    match f {
        Fault::Field(key, message) => Error::new_err(format!("{}: {message}", key.python())),
        Fault::Kinematics(e, _) => to_py(*e),
        Fault::Geometry(e, _) => to_py(*e),
        Fault::Control(e) => to_py(e),
    }
}

/// An optional argument.
fn optional<'py>(kwargs: &Bound<'py, PyDict>, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
    Ok(kwargs.get_item(key)?.filter(|v| !v.is_none()))
}

/// A list argument read element by element (`what[i]` names an element).
fn list<T: DeserializeOwned>(obj: Option<Bound<'_, PyAny>>, what: &str) -> PyResult<Vec<T>> {
    let Some(obj) = obj else {
        return Ok(Vec::new());
    };
    obj.try_iter()
        .map_err(|_| PyTypeError::new_err(format!("{what} must be a list")))?
        .enumerate()
        .map(|(i, item)| section(&item?, &format!("{what}[{i}]")))
        .collect()
}

/// Builds the model of `chain` from `kwargs` (the keys of [`ARGUMENTS`]) by the facade's
/// [`spec::control_model`]; mesh paths are relative to the working directory.
pub fn model(chain: &Chain, kwargs: &Bound<'_, PyDict>) -> PyResult<ControlModel> {
    for key in kwargs.keys() {
        let key: String = key.extract()?;
        if !ARGUMENTS.contains(&key.as_str()) {
            return Err(PyKeyError::new_err(format!(
                "Controller: unknown argument '{key}' (expected one of {})",
                ARGUMENTS.join(", ")
            )));
        }
    }
    let get = |key: &str| optional(kwargs, key);
    let space: String = get("space")?
        .ok_or_else(|| PyKeyError::new_err("Controller: 'space' is required"))?
        .extract()?;
    let space = one_of(&space, &SPACES).map_err(|m| Error::new_err(format!("space: {m}")))?;
    let contact: ContactArguments = section(
        &get("contact")?.ok_or_else(|| PyKeyError::new_err("Controller: 'contact' is required"))?,
        "contact",
    )?;
    let target = contact.target();
    let points: Vec<PointSection> = list(get("points")?, "points")?;
    let obstacles: Vec<ObstacleSection> = list(get("obstacles")?, "obstacles")?;
    let read = |key: &str| -> PyResult<Option<Bound<'_, PyAny>>> { get(key) };
    let object: Option<MatrixSpec> = read("object_compliance")?
        .map(|o| section(&o, "object_compliance"))
        .transpose()?;
    let policy: Option<PolicySection> =
        read("policy")?.map(|p| section(&p, "policy")).transpose()?;
    let damping: Option<MatrixSpec> = read("damping")?
        .map(|d| section(&d, "damping"))
        .transpose()?;
    let gravity: Option<[f64; 3]> = read("gravity")?
        .map(|g| section(&g, "gravity"))
        .transpose()?;
    let command: CommandSection = read("command")?
        .map(|c| section(&c, "command"))
        .transpose()?
        .unwrap_or_default();
    let method: Option<Method> = read("method")?
        .map(|m| -> PyResult<Method> {
            let name: String = m.extract()?;
            name.parse().map_err(to_py)
        })
        .transpose()?;
    let solver = SolverSection {
        method,
        rank_tolerance: read("rank_tolerance")?
            .map(|t| section(&t, "rank_tolerance"))
            .transpose()?,
        null_space_stiffness: read("null_space_stiffness")?
            .map(|k| section(&k, "null_space_stiffness"))
            .transpose()?,
    };
    let spec = ControllerSpec {
        space,
        tip_point: contact.offset,
        rpy: contact.rpy,
        rotation: contact.rotation,
        contact: &target,
        points: &points,
        object: object.as_ref(),
        obstacles: &obstacles,
        policy: policy.as_ref(),
        solver: &solver,
        damping: damping.as_ref(),
        gravity_compensation: gravity,
        command: &command,
        obstacles_without_policy: false,
    };
    let built = spec::control_model(
        &chain.source().robot,
        Arc::clone(&chain.chain),
        &spec,
        &|p: &Path| p.to_owned(),
    )
    .map_err(fault)?;
    Ok(built.model)
}
