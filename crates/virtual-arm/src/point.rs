//! Virtual end-points and the contact point (METHOD.md section 2).

use nalgebra::{DMatrix, DVector, Rotation3, Vector3};

use kinematics::{Chain, LinkPoint, TaskSpace};

use crate::error::Error;

/// Tolerance for "this planar frame rotates only about z" \[-\]: the z axis of the frame
/// may tilt by at most this much (components of unit vectors).
const PLANAR_FRAME_TOLERANCE: f64 = 1e-9;

/// A point on a link that should show a target compliance in its own frame.
#[derive(Debug, Clone)]
pub struct VirtualPoint {
    /// Name (the contact is named `contact`).
    pub name: String,
    /// Where it is: a link of the chain and an offset in the link's frame \[m\].
    pub point: LinkPoint,
    /// Orientation of the point's frame relative to the base (`R_h`).
    pub rotation: Rotation3<f64>,
    /// Which rows of the point frame (of the task dimension l) are targeted.
    pub rows: Vec<usize>,
    /// Target compliance over those rows (`C*_h`, rows × rows) \[m/N, rad/(N m)\].
    pub compliance: DMatrix<f64>,
    /// Weights over those rows (the diagonal of `W`) \[-\].
    pub weight: DVector<f64>,
}

impl VirtualPoint {
    /// A point on `link` (by name) at `offset` in the link frame, with the frame
    /// orientation `rotation`, targeting all l rows with `compliance` (diagonal given as
    /// l values) and unit weights.
    ///
    /// # Errors
    /// [`Error::Kinematics`] when the chain does not carry the link.
    pub fn on_link(
        chain: &Chain,
        name: &str,
        link: &str,
        offset: Vector3<f64>,
        rotation: Rotation3<f64>,
        compliance_diagonal: &[f64],
    ) -> Result<Self, Error> {
        let link = chain.link_id(link).map_err(|source| Error::Kinematics {
            point: name.to_owned(),
            source: Box::new(source),
        })?;
        let n = compliance_diagonal.len();
        Ok(VirtualPoint {
            name: name.to_owned(),
            point: LinkPoint::new(link, offset),
            rotation,
            rows: (0..n).collect(),
            compliance: DMatrix::from_diagonal(&DVector::from_column_slice(compliance_diagonal)),
            weight: DVector::from_element(n, 1.0),
        })
    }
}

/// The points of one problem: the virtual end-points in file order, then the contact.
#[derive(Debug, Clone)]
pub struct Points {
    /// Planar (l = 3) or spatial (l = 6).
    pub space: TaskSpace,
    /// Virtual end-points h = 1 .. n-1.
    pub virtual_points: Vec<VirtualPoint>,
    /// The contact point (h = n): the chain's tip point, its frame is the task frame.
    pub contact: VirtualPoint,
}

impl Points {
    /// Checks the points against the chain: links carried, rows distinct and below l,
    /// compliance and weight sized to the rows, planar frames rotating only about z,
    /// distinct names.
    ///
    /// # Errors
    /// The first rule broken, naming the point.
    pub fn validate(&self, chain: &Chain) -> Result<(), Error> {
        let l = self.space.dim();
        let mut names: Vec<&str> = Vec::new();
        for p in self.iter() {
            if names.contains(&p.name.as_str()) {
                return Err(Error::DuplicateName {
                    point: p.name.clone(),
                });
            }
            names.push(&p.name);
            chain
                .link(p.point.link)
                .map_err(|source| Error::Kinematics {
                    point: p.name.clone(),
                    source: Box::new(source),
                })?;
            if p.rows.is_empty() {
                return Err(Error::NoRows {
                    point: p.name.clone(),
                });
            }
            let distinct = p
                .rows
                .iter()
                .enumerate()
                .all(|(i, r)| !p.rows[..i].contains(r));
            if !distinct || p.rows.iter().any(|&r| r >= l) {
                return Err(Error::Rows {
                    point: p.name.clone(),
                    rows: p.rows.clone(),
                    dim: l,
                });
            }
            let k = p.rows.len();
            if p.compliance.shape() != (k, k) {
                return Err(Error::Dimension {
                    point: p.name.clone(),
                    what: "compliance",
                    expected: k,
                    got: p.compliance.nrows(),
                });
            }
            if p.weight.len() != k {
                return Err(Error::Dimension {
                    point: p.name.clone(),
                    what: "weight",
                    expected: k,
                    got: p.weight.len(),
                });
            }
            if self.space == TaskSpace::Planar {
                let z = p.rotation * Vector3::z();
                if (z.z - 1.0).abs() > PLANAR_FRAME_TOLERANCE {
                    return Err(Error::NotPlanarFrame {
                        point: p.name.clone(),
                    });
                }
            }
        }
        Ok(())
    }

    /// All points in stacking order: the virtual end-points, then the contact.
    pub fn iter(&self) -> impl Iterator<Item = &VirtualPoint> {
        self.virtual_points
            .iter()
            .chain(std::iter::once(&self.contact))
    }

    /// Number of points n (contact included).
    pub fn len(&self) -> usize {
        self.virtual_points.len() + 1
    }

    /// Always false: there is at least the contact.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Total targeted rows r.
    pub fn target_rows(&self) -> usize {
        self.iter().map(|p| p.rows.len()).sum()
    }

    /// Row range of each point in the stacked matrices, in stacking order.
    pub fn row_blocks(&self) -> Vec<std::ops::Range<usize>> {
        let mut start = 0;
        self.iter()
            .map(|p| {
                let r = start..start + p.rows.len();
                start = r.end;
                r
            })
            .collect()
    }

    /// The block-diagonal target compliance `C*` (r × r) and the weights (r).
    pub fn targets(&self) -> (DMatrix<f64>, DVector<f64>) {
        let r = self.target_rows();
        let mut c = DMatrix::zeros(r, r);
        let mut w = DVector::zeros(r);
        for (p, block) in self.iter().zip(self.row_blocks()) {
            c.view_mut((block.start, block.start), (block.len(), block.len()))
                .copy_from(&p.compliance);
            w.rows_mut(block.start, block.len()).copy_from(&p.weight);
        }
        (c, w)
    }
}
