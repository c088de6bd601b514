//! [`Warning`]: something odd met while building a scene that still builds. A leaf
//! module: the builders (`shape.rs`, `obstacle.rs`) and the scene depend on it, it on
//! nothing of the crate.

use std::fmt;

/// Something odd met while building a scene that still builds (degenerate triangles
/// dropped from a mesh, a closed mesh whose inside is not modelled).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning {
    /// `link 'x'` or `obstacle 'y'`.
    pub element: String,
    /// What happened.
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.element, self.message)
    }
}
