//! The one error type of the geometry crate.

use std::path::PathBuf;

/// Everything that can go wrong while building a [`crate::Scene`] or computing distances.
/// Every variant names the link, obstacle or file at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A mesh file could not be read or parsed (missing file, unknown extension, malformed
    /// content).
    #[error("cannot load mesh {path} (for {element}): {source}")]
    MeshRead {
        /// The file.
        path: PathBuf,
        /// `link 'x'` or `obstacle 'y'`.
        element: String,
        /// mesh-loader's or the operating system's reason.
        source: std::io::Error,
    },
    /// A mesh has no usable triangle (empty file, or every triangle degenerate).
    #[error("mesh {path} (for {element}) has no non-degenerate triangle")]
    EmptyMesh {
        /// The file (or `<triangles>` for an in-memory mesh).
        path: PathBuf,
        /// `link 'x'` or `obstacle 'y'`.
        element: String,
    },
    /// A mesh vertex is NaN or infinite.
    #[error("mesh {path} (for {element}) has a non-finite vertex (index {index})")]
    NonFiniteVertex {
        /// The file (or `<triangles>`).
        path: PathBuf,
        /// `link 'x'` or `obstacle 'y'`.
        element: String,
        /// Index of the vertex.
        index: usize,
    },
    /// A triangle refers to a vertex that does not exist.
    #[error("mesh {path} (for {element}): triangle {triangle} refers to a missing vertex")]
    BadTriangle {
        /// The file (or `<triangles>`).
        path: PathBuf,
        /// `link 'x'` or `obstacle 'y'`.
        element: String,
        /// Index of the triangle.
        triangle: usize,
    },
    /// A link's mesh URI did not resolve to a file (no package path matched).
    #[error("link '{link}': mesh '{uri}' does not resolve to a file")]
    UnresolvedMesh {
        /// The link.
        link: String,
        /// The URI as written in the URDF.
        uri: String,
    },
    /// A link mesh is flat or a line, so it has no convex hull with volume.
    #[error("link '{link}': mesh {path} has no 3-D convex hull (flat or degenerate)")]
    DegenerateHull {
        /// The link.
        link: String,
        /// The file.
        path: PathBuf,
    },
    /// A shape size is not finite and positive (box side, radius, length, mesh scale).
    #[error("{element}: {what} must be finite and positive, got {value}")]
    InvalidSize {
        /// `link 'x'` or `obstacle 'y'`.
        element: String,
        /// Which size (`box size`, `radius`, ...).
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// An obstacle's pose (`xyz` / `rpy`, or one set with
    /// [`crate::Distances::set_obstacle_pose`]) holds a NaN or infinite value.
    #[error("obstacle '{obstacle}': pose has a non-finite {what}")]
    NonFinitePose {
        /// The obstacle's name.
        obstacle: String,
        /// `xyz`, `rpy`, `translation` or `rotation`.
        what: &'static str,
    },
    /// An obstacle index past the scene's obstacles.
    #[error("obstacle index {index} out of range (the scene has {count} obstacles)")]
    ObstacleIndex {
        /// The index given.
        index: usize,
        /// Number of obstacles in the scene.
        count: usize,
    },
    /// A buffer or list has the wrong length.
    #[error("{what}: expected length {expected}, got {got}")]
    Dimension {
        /// What was checked.
        what: &'static str,
        /// The required length.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// The chain does not carry a link (the kinematics crate's error).
    #[error(transparent)]
    Kinematics(#[from] kinematics::Error),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
