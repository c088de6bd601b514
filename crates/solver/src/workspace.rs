//! [`Workspace`]: caller-owned scratch for repeated solves.

/// Scratch reused across [`solve_with`](crate::solve_with) calls (STYLE.md: solvers take
/// caller-owned scratch). It may be shared between problems of any size; it grows to the
/// largest seen.
#[derive(Debug, Clone, Default)]
pub struct Workspace {
    _private: (),
}

impl Workspace {
    /// An empty workspace.
    pub fn new() -> Self {
        Self::default()
    }
}
