//! Where a point is and which of its rows are targeted (METHOD.md section 2): what the
//! virtual arms need of a point, nothing of its target.

use nalgebra::{Rotation3, Vector3};

use kinematics::{Chain, LinkPoint, TaskSpace};

use crate::error::Error;

/// Tolerance for "this planar frame rotates only about z" \[-\]: the z axis of the frame
/// may tilt by at most this much (components of unit vectors).
const PLANAR_FRAME_TOLERANCE: f64 = 1e-9;

/// The rows of a point's frame (of the task space's l rows) that carry a target, in the
/// order the target lists them: distinct, at least one, each below l (at most 6). `Copy`,
/// so a control loop can rebuild its point list every tick without allocating.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rows {
    rows: [u8; 6],
    len: u8,
}

impl Rows {
    /// Every row of a task space of dimension `l`, in order.
    pub fn all(space: TaskSpace) -> Rows {
        let l = space.dim();
        let mut rows = [0; 6];
        for (i, r) in rows.iter_mut().enumerate().take(l) {
            *r = i as u8;
        }
        Rows { rows, len: l as u8 }
    }

    /// The rows given, checked against the task space.
    ///
    /// # Errors
    /// [`Error::NoRows`] for none, [`Error::Rows`] for a repeated row or one not below the
    /// task dimension.
    pub fn new(rows: &[usize], space: TaskSpace) -> Result<Rows, Error> {
        let l = space.dim();
        if rows.is_empty() {
            return Err(Error::NoRows);
        }
        let distinct = rows.iter().enumerate().all(|(i, r)| !rows[..i].contains(r));
        if !distinct || rows.iter().any(|&r| r >= l) {
            return Err(Error::Rows {
                rows: rows.to_vec(),
                dim: l,
            });
        }
        let mut out = [0; 6];
        for (o, &r) in out.iter_mut().zip(rows) {
            *o = r as u8;
        }
        Ok(Rows {
            rows: out,
            len: rows.len() as u8,
        })
    }

    /// How many rows.
    pub fn len(&self) -> usize {
        usize::from(self.len)
    }

    /// Always false: a point targets at least one row.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The rows, in order.
    pub fn iter(&self) -> impl Iterator<Item = usize> + '_ {
        self.rows[..self.len()].iter().map(|&r| usize::from(r))
    }

    /// The `k`-th targeted row.
    pub fn get(&self, k: usize) -> usize {
        usize::from(self.rows[..self.len()][k])
    }

    /// The rows as a vector (for reports).
    pub fn to_vec(&self) -> Vec<usize> {
        self.iter().collect()
    }
}

/// A point whose displacement the virtual arms describe: a point fixed on a link of the
/// chain, the orientation of its frame relative to the base (`R_h`; a displacement is
/// expressed in these axes), and the rows of that frame that are targeted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointFrame {
    /// A link of the chain and an offset in the link's frame \[m\].
    pub point: LinkPoint,
    /// `R_h`, relative to the base.
    pub rotation: Rotation3<f64>,
    /// The targeted rows of the point's frame.
    pub rows: Rows,
}

impl PointFrame {
    /// Checks the point against the chain and the task space: the chain carries its link,
    /// and a planar frame rotates only about z.
    ///
    /// # Errors
    /// [`Error::Kinematics`] when the chain does not carry the link,
    /// [`Error::NotPlanarFrame`].
    pub fn validate(&self, chain: &Chain, space: TaskSpace) -> Result<(), Error> {
        chain
            .link(self.point.link)
            .map_err(|source| Error::Kinematics {
                source: Box::new(source),
            })?;
        if self.rows.iter().any(|r| r >= space.dim()) {
            return Err(Error::Rows {
                rows: self.rows.to_vec(),
                dim: space.dim(),
            });
        }
        if space == TaskSpace::Planar {
            let z = self.rotation * Vector3::z();
            if (z.z - 1.0).abs() > PLANAR_FRAME_TOLERANCE {
                return Err(Error::NotPlanarFrame);
            }
        }
        Ok(())
    }
}

/// Row range of each point in the stacked matrices, in stacking order.
pub fn row_blocks(points: &[PointFrame]) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
    let mut start = 0;
    points.iter().map(move |p| {
        let r = start..start + p.rows.len();
        start = r.end;
        r
    })
}

/// Total targeted rows r of `points`.
pub fn target_rows(points: &[PointFrame]) -> usize {
    points.iter().map(|p| p.rows.len()).sum()
}
