//! The two virtual arms of every point and their stacks (METHOD.md section 2, eqs. 9-13).

use nalgebra::{DMatrix, Matrix3, Matrix6, Matrix6xX, Vector3};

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
    m.fill(0.0);
}

/// `blockdiag(R, R)` for a 3 × 3 rotation.
fn block_rotation(r: &Matrix3<f64>) -> Matrix6<f64> {
    let mut b = Matrix6::zeros();
    b.fixed_view_mut::<3, 3>(0, 0).copy_from(r);
    b.fixed_view_mut::<3, 3>(3, 3).copy_from(r);
    b
}

/// `Ad(c -> p)`: carries a small displacement `[dc; w]` of the contact frame to the
/// point p rigidly attached to it, `dp = dc + w × (p − c)`, i.e.
/// `[[I, −[p − c]×], [0, I]]` (METHOD.md section 2).
fn displacement_transport(p_minus_c: &Vector3<f64>) -> Matrix6<f64> {
    let mut ad = Matrix6::identity();
    ad.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(-p_minus_c.cross_matrix()));
    ad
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
    let r_c = block_rotation(contact.rotation.matrix());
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

    let mut start = 0;
    for p in points {
        let link = chain.link(p.point.link).map_err(kin)?;
        let point_world = poses.point(&p.point);
        let rt = p.rotation.matrix().transpose();
        let rt6 = block_rotation(&rt);

        // A's rows and J_Vh0: the point's own Jacobian in its frame.
        jacobian_into(
            chain,
            poses,
            &p.point,
            Frame::Oriented(p.rotation),
            &mut out.scratch,
        )
        .map_err(kin)?;
        // Object part of J_Vh1: R_h^T Ad(c -> p) R_c.
        let object = rt6 * displacement_transport(&(point_world - pose_c)) * r_c;

        for (k, frame_row) in p.rows.iter().enumerate() {
            let row = start + k;
            let six_row = task_rows[frame_row];
            for c in 0..m {
                let v = out.scratch[(six_row, c)];
                out.a[(row, c)] = v;
                out.j0[(row, c)] = v;
            }
            for (oc, &task_col) in task_rows.iter().enumerate() {
                out.j1[(row, m + oc)] = object[(six_row, task_col)];
            }
        }

        // Manipulator part of J_Vh1: coefficient [moves h] − [moves tip] per segment.
        for (s, seg) in chain.segments().iter().enumerate() {
            let moves_h = link.segment.is_some_and(|h| chain.segment_supports(s, h));
            let moves_tip = tip_segment.is_some_and(|t| chain.segment_supports(s, t));
            let sign = i8::from(moves_h) - i8::from(moves_tip);
            if sign == 0 {
                continue;
            }
            let sign = f64::from(sign);
            let twist = rt6 * segment_twist(chain, poses, s, &point_world);
            for (k, frame_row) in p.rows.iter().enumerate() {
                out.j1[(start + k, seg.variable)] +=
                    sign * seg.multiplier * twist[task_rows[frame_row]];
            }
        }
        start += p.rows.len();
    }
    Ok(())
}
