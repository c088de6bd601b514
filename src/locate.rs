//! The file context of a scenario's errors, attached once at the boundary: the file's
//! name, and the line of the field at fault, found from the TOML document's spans (a
//! [`Key`] to its line, and a deserialisation error's span back to its [`Key`]).

use std::ops::Range;

use serde::de::DeserializeOwned;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::error::Error;
use crate::spec::{Fault, Key, Section};

/// A scenario's text and name, the context every error of the file gets.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Source<'a> {
    /// The file's name, as given.
    pub name: &'a str,
    /// Its text.
    pub text: &'a str,
}

/// A step of a path into the document.
#[derive(Debug, Clone)]
enum Step {
    Key(String),
    Index(usize),
}

impl<'a> Source<'a> {
    /// Reads the text as a `T`: a value that does not fit its key (a bad word, a wrong
    /// type, a number where a list goes) is [`Error::Field`] naming the key and its line;
    /// TOML syntax and the document's shape (an unknown or missing key) are
    /// [`Error::Toml`], whose message gives the line, column and key.
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, Error> {
        toml::from_str(self.text).map_err(|e| {
            let key = e.span().and_then(|span| self.key_at(span));
            match key {
                Some(key) => Error::Field {
                    file: self.name.to_owned(),
                    line: self.line(&key),
                    field: key.toml(),
                    message: e.message().trim_end().to_owned(),
                },
                None => Error::Toml {
                    file: self.name.to_owned(),
                    message: e.to_string(),
                },
            }
        })
    }

    /// `fault` with the file context: the file's name and, for a field, its line.
    pub fn error(&self, fault: Fault) -> Error {
        let file = self.name.to_owned();
        match fault {
            Fault::Field(key, message) => Error::Field {
                file,
                line: self.line(&key),
                field: key.toml(),
                message,
            },
            Fault::Kinematics(source, key) => Error::Kinematics {
                file,
                line: key.and_then(|k| self.line(&k)),
                source,
            },
            Fault::Geometry(source, key) => Error::Geometry {
                file,
                line: key.and_then(|k| self.line(&k)),
                source,
            },
            Fault::Control(source) => Error::Control {
                file,
                source: Box::new(source),
            },
        }
    }

    /// The 1-based line of `key` in the text: its value's, else its section's (`None`
    /// when the text does not parse or the section is not written).
    pub fn line(&self, key: &Key) -> Option<usize> {
        let root = DeTable::parse(self.text).ok()?;
        let mut path = match &key.section {
            Section::Robot => vec![Step::Key("robot".into())],
            Section::State => vec![Step::Key("state".into())],
            Section::Task => vec![Step::Key("task".into())],
            Section::Object => vec![Step::Key("object".into())],
            Section::Contact => vec![Step::Key("contact".into())],
            Section::Point { index, .. } => vec![Step::Key("point".into()), Step::Index(*index)],
            Section::Obstacle { index, .. } => {
                vec![Step::Key("obstacle".into()), Step::Index(*index)]
            }
            Section::ObstaclePolicy => vec![Step::Key("obstacle_policy".into())],
            Section::Solver => vec![Step::Key("solver".into())],
            Section::Simulation => vec![Step::Key("simulation".into())],
            Section::Force { index, .. } => vec![
                Step::Key("simulation".into()),
                Step::Key("force".into()),
                Step::Index(*index),
            ],
            Section::Command => vec![Step::Key("command".into())],
        };
        if let Some(k) = &key.key {
            path.extend(k.split('.').map(|part| Step::Key(part.to_owned())));
        }
        let top = DeValue::Table(root.into_inner());
        let mut value: &DeValue<'_> = &top;
        let mut best: Option<Range<usize>> = None;
        for step in &path {
            let next = match (step, value) {
                (Step::Key(k), DeValue::Table(t)) => t
                    .iter()
                    .find(|(name, _)| name.get_ref().as_ref() == k.as_str())
                    .map(|(name, v)| (name.span(), v)),
                (Step::Index(i), DeValue::Array(a)) => a.get(*i).map(|v| (v.span(), v)),
                _ => None,
            };
            let Some((key_span, v)) = next else { break };
            best = Some(start_of(key_span, v));
            value = v.get_ref();
        }
        best.map(|span| self.line_of(span.start))
    }

    /// The 1-based line of byte `at`.
    fn line_of(&self, at: usize) -> usize {
        let bytes = self.text.as_bytes();
        1 + bytes[..at.min(bytes.len())]
            .iter()
            .filter(|b| **b == b'\n')
            .count()
    }

    /// The key whose value (not a table) holds `span`, if any.
    fn key_at(&self, span: Range<usize>) -> Option<Key> {
        let root = DeTable::parse(self.text).ok()?;
        let table = root.get_ref();
        let mut path = Vec::new();
        if !find(table, &span, &mut path) {
            return None;
        }
        key_of_path(table, &path)
    }
}

/// Where a key's entry starts: the key's own span, or its first entry's for an array of
/// tables or a table whose key span is empty.
fn start_of(key_span: Range<usize>, v: &Spanned<DeValue<'_>>) -> Range<usize> {
    if !key_span.is_empty() {
        return key_span;
    }
    match v.get_ref() {
        DeValue::Table(t) => t
            .iter()
            .map(|(k, _)| k.span())
            .min_by_key(|s| s.start)
            .unwrap_or(v.span()),
        _ => v.span(),
    }
}

/// Extends `path` to the non-table value of `table` that holds `span`.
fn find(table: &DeTable<'_>, span: &Range<usize>, path: &mut Vec<Step>) -> bool {
    for (k, v) in table.iter() {
        path.push(Step::Key(k.get_ref().to_string()));
        if find_value(v, span, path) {
            return true;
        }
        path.pop();
    }
    false
}

fn find_value(v: &Spanned<DeValue<'_>>, span: &Range<usize>, path: &mut Vec<Step>) -> bool {
    let holds = v.span().start <= span.start && span.end <= v.span().end && !v.span().is_empty();
    match v.get_ref() {
        DeValue::Table(t) => find(t, span, path),
        DeValue::Array(a) => {
            for (i, e) in a.iter().enumerate() {
                if let DeValue::Table(t) = e.get_ref() {
                    path.push(Step::Index(i));
                    if find(t, span, path) {
                        return true;
                    }
                    path.pop();
                }
            }
            // An array of values holds the error as a whole (its key is the field).
            holds && !a.iter().any(|e| matches!(e.get_ref(), DeValue::Table(_)))
        }
        _ => holds,
    }
}

/// A string entry of a table.
fn string<'t>(table: &'t DeTable<'_>, key: &str) -> Option<&'t str> {
    table
        .iter()
        .find(|(k, _)| k.get_ref().as_ref() == key)
        .and_then(|(_, v)| match v.get_ref() {
            DeValue::String(s) => Some(s.as_ref()),
            _ => None,
        })
}

/// The element `index` of the array of tables `key` of `table`.
fn element<'t>(table: &'t DeTable<'_>, key: &str, index: usize) -> Option<&'t DeTable<'t>> {
    let (_, v) = table.iter().find(|(k, _)| k.get_ref().as_ref() == key)?;
    match v.get_ref() {
        DeValue::Array(a) => match a.get(index)?.get_ref() {
            DeValue::Table(t) => Some(t),
            _ => None,
        },
        _ => None,
    }
}

/// A document path as a [`Key`] (sections by their TOML names).
fn key_of_path(root: &DeTable<'_>, path: &[Step]) -> Option<Key> {
    let names = |steps: &[Step]| -> Option<String> {
        let words: Vec<&str> = steps
            .iter()
            .filter_map(|s| match s {
                Step::Key(k) => Some(k.as_str()),
                Step::Index(_) => None,
            })
            .collect();
        (!words.is_empty()).then(|| words.join("."))
    };
    let Some(Step::Key(first)) = path.first() else {
        return None;
    };
    let (section, rest) = match (first.as_str(), &path[1..]) {
        ("point", [Step::Index(index), rest @ ..]) => {
            let name = element(root, "point", *index)
                .and_then(|t| string(t, "name"))
                .map_or_else(|| format!("#{}", index + 1), str::to_owned);
            (
                Section::Point {
                    index: *index,
                    name,
                },
                rest,
            )
        }
        ("obstacle", [Step::Index(index), rest @ ..]) => {
            let name = element(root, "obstacle", *index)
                .and_then(|t| string(t, "name"))
                .map_or_else(|| format!("obstacle{}", index + 1), str::to_owned);
            (
                Section::Obstacle {
                    index: *index,
                    name,
                },
                rest,
            )
        }
        ("simulation", [Step::Key(force), Step::Index(index), rest @ ..]) if force == "force" => {
            let at = root
                .iter()
                .find(|(k, _)| k.get_ref().as_ref() == "simulation")
                .and_then(|(_, v)| match v.get_ref() {
                    DeValue::Table(t) => element(t, "force", *index),
                    _ => None,
                })
                .and_then(|t| string(t, "at"))
                .unwrap_or("?")
                .to_owned();
            (Section::Force { index: *index, at }, rest)
        }
        ("robot", rest) => (Section::Robot, rest),
        ("state", rest) => (Section::State, rest),
        ("task", rest) => (Section::Task, rest),
        ("object", rest) => (Section::Object, rest),
        ("contact", rest) => (Section::Contact, rest),
        ("obstacle_policy", rest) => (Section::ObstaclePolicy, rest),
        ("solver", rest) => (Section::Solver, rest),
        ("simulation", rest) => (Section::Simulation, rest),
        ("command", rest) => (Section::Command, rest),
        _ => return None,
    };
    Some(Key {
        section,
        key: names(rest),
    })
}
