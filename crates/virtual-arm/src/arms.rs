//! The two virtual arms of every point and their stacks (METHOD.md section 2, eqs. 9-13).

use nalgebra::{DMatrix, Matrix3, Matrix6xX};

use kinematics::{Chain, Frame, Poses, TaskSpace, jacobian_into, segment_twist};

use crate::error::Error;
use crate::point::{PointFrame, target_rows};

/// The stacked virtual-arm Jacobians of one configuration, refilled by
/// [`compute_virtual_arms`]; their storage is kept, so once they have held the largest
/// point set of a control loop ([`VirtualArms::with_capacity`]) no call allocates, however
/// the number of points changes.
///
/// With r the targeted rows over all points, m joints and l the task dimension:
/// `j0`, `j1` are r × (m + l) (eq. 13), `a` is r × m (the points' own Jacobians in their
/// frames, METHOD.md section 5), `jm` is l × m (the contact Jacobian in the task frame,
/// eq. 9).
#[derive(Debug, Clone)]
pub struct VirtualArms {
    /// `J_0`: stacked `J_Vh0` (eq. 13).
    pub j0: DMatrix<f64>,
    /// `J_1`: stacked `J_Vh1` (eq. 13).
    pub j1: DMatrix<f64>,
    /// `A`: stacked point Jacobians in their own frames.
    pub a: DMatrix<f64>,
    /// `J_m`: the full contact Jacobian in the task frame.
    pub jm: DMatrix<f64>,
    /// Scratch: one point's 6 × m Jacobian.
    scratch: Matrix6xX<f64>,
}

impl VirtualArms {
    /// Matrices for `chain` in `space` with room for up to `rows` target rows.
    pub fn with_capacity(chain: &Chain, space: TaskSpace, rows: usize) -> Self {
        let (m, l) = (chain.nq(), space.dim());
        let room = |cols: usize| DMatrix::from_vec(0, 0, Vec::with_capacity(rows * cols));
        VirtualArms {
            j0: room(m + l),
            j1: room(m + l),
            a: room(m),
            jm: DMatrix::zeros(l, m),
            scratch: Matrix6xX::zeros(m),
        }
    }
}

/// Gives `m` the shape `rows x cols` filled with zeros, reusing its storage.
fn zeros(m: &mut DMatrix<f64>, rows: usize, cols: usize) {
    if m.shape() != (rows, cols) {
        let mut storage: Vec<f64> = std::mem::take(m).data.into();
        storage.resize(rows * cols, 0.0);
        *m = DMatrix::from_vec(rows, cols, storage);
    }
    m.as_mut_slice().fill(0.0);
}

/// Fills the virtual arms of `points` (in stacking order, the contact last) at the
/// configuration of `poses` (METHOD.md section 2), for the task space `space`:
///
/// - `J_Vh0 = [R_h^T (x_j for the joints that move h's link) | 0]`,
/// - `J_Vh1 = [R_h^T (−x_j for the joints between h's link and the tip) | R_h^T Ad(c→p) R_c]`,
///
/// in the point's own frame, keeping the point's targeted rows; for the contact this is
/// `[J_m | 0]` (eq. 9) and `[0 | I_l]` (eq. 10). `x_j` is joint j's twist at the point
/// ([`segment_twist`]); a mimic joint adds into its leader's column with its multiplier.
/// A joint of h's own link counts as proximal. For a point on a branch off the path to
/// the tip, the joints moving it but not the tip enter `J_Vh1` with a plus sign, which
/// keeps `J_Vh0 dθ_o = J_Vh1 dθ_o` exactly when the closed chain stays closed.
/// Also fills `A` (the points' Jacobians in their frames) and `J_m`, and shapes the outputs
/// to the points' r target rows.
///
/// # Errors
/// [`Error::NoPoints`] for an empty list, [`Error::Kinematics`] when a point's link is not
/// on the chain or `poses` come from another chain.
pub fn compute_virtual_arms(
    chain: &Chain,
    poses: &Poses,
    space: TaskSpace,
    points: &[PointFrame],
    out: &mut VirtualArms,
) -> Result<(), Error> {
    let m = chain.nq();
    let l = space.dim();
    let task_rows = space.rows();
    let contact = points.last().ok_or(Error::NoPoints)?;
    let kin = |source| Error::Kinematics {
        source: Box::new(source),
    };
    let pose_c = poses.point(&contact.point);
    let tip_segment = chain.link(contact.point.link).map_err(kin)?.segment;
    let r = target_rows(points);
    zeros(&mut out.j0, r, m + l);
    zeros(&mut out.j1, r, m + l);
    zeros(&mut out.a, r, m);
    if out.jm.shape() != (l, m) {
        out.jm = DMatrix::zeros(l, m);
    }
    if out.scratch.ncols() != m {
        out.scratch = Matrix6xX::zeros(m);
    }

    // The full contact Jacobian in the task frame.
    jacobian_into(
        chain,
        poses,
        &contact.point,
        Frame::Oriented(contact.rotation),
        &mut out.scratch,
    )
    .map_err(kin)?;
    for (i, &row) in task_rows.iter().enumerate() {
        for c in 0..m {
            out.jm[(i, c)] = out.scratch[(row, c)];
        }
    }

    let r_c = contact.rotation.matrix();
    let last = points.len() - 1;
    let mut start = 0;
    for (index, p) in points.iter().enumerate() {
        let link = chain.link(p.point.link).map_err(kin)?;
        let point_world = poses.point(&p.point);
        let rt = p.rotation.matrix().transpose();
        // A's rows and J_Vh0: the point's own Jacobian in its frame (for the contact, J_m's
        // rows).
        if index != last {
            jacobian_into(
                chain,
                poses,
                &p.point,
                Frame::Oriented(p.rotation),
                &mut out.scratch,
            )
            .map_err(kin)?;
        }
        // Object part of J_Vh1: R_h^T Ad(c -> p) R_c = [[R_h^T R_c, -R_h^T [p - c]x R_c],
        // [0, R_h^T R_c]]; for the contact exactly I_l (eq. 10).
        let (turn, arm) = if index == last {
            (Matrix3::identity(), Matrix3::zeros())
        } else {
            let d = point_world - pose_c;
            (rt * r_c, -(rt * d.cross_matrix() * r_c))
        };
        let object = |row: usize, col: usize| match (row < 3, col < 3) {
            (true, true) => turn[(row, col)],
            (true, false) => arm[(row, col - 3)],
            (false, true) => 0.0,
            (false, false) => turn[(row - 3, col - 3)],
        };
        for (k, frame_row) in p.rows.iter().enumerate() {
            let row = start + k;
            let six_row = task_rows[frame_row];
            for c in 0..m {
                let v = if index == last {
                    out.jm[(frame_row, c)]
                } else {
                    out.scratch[(six_row, c)]
                };
                out.a[(row, c)] = v;
                out.j0[(row, c)] = v;
            }
            for (oc, &task_col) in task_rows.iter().enumerate() {
                out.j1[(row, m + oc)] = object(six_row, task_col);
            }
        }
        if index == last {
            // Every joint moves the contact as it moves the tip: no manipulator part.
            break;
        }

        // Manipulator part of J_Vh1: coefficient [moves h] − [moves tip] per segment, the
        // twist turned into the point's frame.
        for (s, seg) in chain.segments().iter().enumerate() {
            let moves_h = link.segment.is_some_and(|h| chain.segment_supports(s, h));
            let moves_tip = tip_segment.is_some_and(|t| chain.segment_supports(s, t));
            let sign = i8::from(moves_h) - i8::from(moves_tip);
            if sign == 0 {
                continue;
            }
            let coefficient = f64::from(sign) * seg.multiplier;
            let twist = segment_twist(chain, poses, s, &point_world);
            let lin = rt * twist.fixed_rows::<3>(0);
            let ang = rt * twist.fixed_rows::<3>(3);
            for (k, frame_row) in p.rows.iter().enumerate() {
                let six_row = task_rows[frame_row];
                let value = if six_row < 3 {
                    lin[six_row]
                } else {
                    ang[six_row - 3]
                };
                out.j1[(start + k, seg.variable)] += coefficient * value;
            }
        }
        start += p.rows.len();
    }
    Ok(())
}
