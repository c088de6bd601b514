//! [`Workspace`]: caller-owned scratch for repeated solves.

/// Scratch reused across [`solve_with`](crate::solve_with) calls (STYLE.md: solvers take
/// caller-owned scratch). It may be shared between problems of any size.
///
/// This version holds no buffers yet: every decomposition still allocates its result, so
/// passing the same workspace is correct but not yet cheaper than a fresh one.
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
