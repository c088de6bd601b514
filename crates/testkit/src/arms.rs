//! Virtual arms (`J_0`, `J_1`, `A`, `J_m`) of random planar and spatial serial chains,
//! built exactly as METHOD.md sec. 2 says, and random targets: the problems the solver's
//! tests, its benchmarks and its profiling example draw (feature `solver`).

use std::ops::Range;

use nalgebra::{DMatrix, DVector, Matrix3, Rotation3, Unit, Vector3};
use solver::{Options, Problem, Target};

/// A small deterministic generator (`crate::SplitMix64`), so a proptest seed fixes a
/// whole problem, with the draws these tests need.
#[derive(Debug, Clone)]
pub struct Rng(crate::SplitMix64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(crate::SplitMix64::new(seed))
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0.uniform(lo, hi)
    }
    /// Uniform in lo..hi.
    pub fn index(&mut self, lo: usize, hi: usize) -> usize {
        self.0.index(lo, hi)
    }
    /// A random unit vector (rejection sampling in the cube's shell `0.1 <= |v| <= 1`).
    pub fn unit_vector(&mut self) -> Vector3<f64> {
        loop {
            let v = Vector3::new(
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            );
            let n = v.norm();
            if (0.1..=1.0).contains(&n) {
                return v / n;
            }
        }
    }
    /// A random rotation: a random axis, an angle in `[-3, 3)` rad.
    pub fn rotation(&mut self) -> Rotation3<f64> {
        let axis = Unit::new_normalize(self.unit_vector());
        Rotation3::from_axis_angle(&axis, self.uniform(-3.0, 3.0))
    }
    /// A random nonempty subset of 0..n, increasing.
    pub fn rows(&mut self, n: usize) -> Vec<usize> {
        loop {
            let rows: Vec<usize> = (0..n).filter(|_| self.uniform(0.0, 1.0) < 0.7).collect();
            if !rows.is_empty() {
                return rows;
            }
        }
    }
    /// A random symmetric positive definite n x n matrix with eigenvalues in about
    /// [lo, hi].
    pub fn spd(&mut self, n: usize, lo: f64, hi: f64) -> DMatrix<f64> {
        let q = DMatrix::from_fn(n, n, |_, _| self.uniform(-1.0, 1.0))
            .qr()
            .q();
        let d = DMatrix::from_diagonal(&DVector::from_fn(n, |_, _| self.uniform(lo, hi)));
        let m = &q * d * q.transpose();
        (&m + m.transpose()) * 0.5
    }
}

/// One point as seen from the world: where it is, which joints are proximal, its frame.
#[derive(Debug, Clone)]
pub struct PointGeometry {
    /// Twist contribution of every joint at the point, world-aligned (l x m).
    pub columns: DMatrix<f64>,
    /// Joints 0..proximal move the point (its own link's joint counts as proximal).
    pub proximal: usize,
    /// Block rotation of the point's frame, `R_h` (l x l).
    pub frame: DMatrix<f64>,
    /// `Ad(c -> p)` (l x l).
    pub transport_from_contact: DMatrix<f64>,
    /// Targeted rows of the point's frame.
    pub rows: Vec<usize>,
}

/// The virtual arms of all points, contact last.
#[derive(Debug, Clone)]
pub struct Arms {
    /// Number of joints.
    pub m: usize,
    /// Task-space dimension (3 planar, 6 spatial).
    pub l: usize,
    /// `J_0`, the stacked virtual arms' proximal Jacobians (r x (m + l)).
    pub j0: DMatrix<f64>,
    /// `J_1`, the stacked virtual arms' distal Jacobians (r x (m + l)).
    pub j1: DMatrix<f64>,
    /// `A`, the points' Jacobians through the proximal joints (r x m).
    pub a: DMatrix<f64>,
    /// `J_m`, the contact Jacobian in the task frame (l x m).
    pub jm: DMatrix<f64>,
    /// Rows of each point among the r rows, contact last.
    pub point_rows: Vec<Range<usize>>,
    /// The contact's targeted rows of the task frame.
    pub contact_task_rows: Vec<usize>,
}

impl Arms {
    /// The solver's borrowed view.
    pub fn view(&self) -> solver::Arms<'_> {
        solver::Arms {
            j0: &self.j0,
            j1: &self.j1,
            a: &self.a,
            jm: &self.jm,
        }
    }
    /// `r`, the number of targeted rows of all points.
    pub fn r(&self) -> usize {
        self.a.nrows()
    }
    /// The contact's rows among the r rows (the last point's).
    pub fn contact_rows(&self) -> Range<usize> {
        self.point_rows.last().unwrap().clone()
    }
}

/// Stacks METHOD.md sec. 2: for each point h
/// `J_Vh0 = [R_h^T X_prox | 0]`, `J_Vh1 = [-R_h^T X_dist | R_h^T Ad(c->p) R_c]`,
/// `A_h = R_h^T X_prox`; for the contact `J_Vn0 = [J_m | 0]`, `J_Vn1 = [0 | I]`,
/// `J_m = R_c^T X(c)`; each restricted to the point's targeted rows.
pub fn assemble(
    points: &[PointGeometry],
    contact_columns: &DMatrix<f64>,
    task_frame: &DMatrix<f64>,
    contact_rows: &[usize],
) -> Arms {
    let (l, m) = contact_columns.shape();
    let jm = task_frame.transpose() * contact_columns;
    let mut j0_rows = Vec::new();
    let mut j1_rows = Vec::new();
    let mut a_rows = Vec::new();
    let mut point_rows = Vec::new();
    let mut start = 0;
    for p in points {
        let rt = p.frame.transpose();
        let mut prox = p.columns.clone();
        prox.columns_mut(p.proximal, m - p.proximal).fill(0.0);
        let mut dist = p.columns.clone();
        dist.columns_mut(0, p.proximal).fill(0.0);
        let mut v0 = DMatrix::zeros(l, m + l);
        v0.columns_mut(0, m).copy_from(&(&rt * &prox));
        let mut v1 = DMatrix::zeros(l, m + l);
        v1.columns_mut(0, m).copy_from(&(-(&rt * &dist)));
        v1.columns_mut(m, l)
            .copy_from(&(&rt * &p.transport_from_contact * task_frame));
        let a = &rt * &prox;
        for &row in &p.rows {
            j0_rows.push(v0.row(row).into_owned());
            j1_rows.push(v1.row(row).into_owned());
            a_rows.push(a.row(row).into_owned());
        }
        point_rows.push(start..start + p.rows.len());
        start += p.rows.len();
    }
    let mut v0 = DMatrix::zeros(l, m + l);
    v0.columns_mut(0, m).copy_from(&jm);
    let mut v1 = DMatrix::zeros(l, m + l);
    v1.columns_mut(m, l).fill_with_identity();
    for &row in contact_rows {
        j0_rows.push(v0.row(row).into_owned());
        j1_rows.push(v1.row(row).into_owned());
        a_rows.push(jm.row(row).into_owned());
    }
    point_rows.push(start..start + contact_rows.len());
    Arms {
        m,
        l,
        j0: DMatrix::from_rows(&j0_rows),
        j1: DMatrix::from_rows(&j1_rows),
        a: DMatrix::from_rows(&a_rows),
        jm,
        point_rows,
        contact_task_rows: contact_rows.to_vec(),
    }
}

/// Planar block rotation about z (rows x, y, rot z).
pub fn planar_rotation(angle: f64) -> DMatrix<f64> {
    let (s, c) = angle.sin_cos();
    DMatrix::from_row_slice(3, 3, &[c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0])
}

/// A point on a planar chain: on link `link` (0-based; link i is moved by joints 0..=i) at
/// `fraction` of its length, frame rotated by `frame_angle` about z, targeting `rows`.
#[derive(Debug, Clone)]
pub struct PlanarPoint {
    /// The link (0-based).
    pub link: usize,
    /// Where along the link, as a fraction of its length.
    pub fraction: f64,
    /// The point frame's rotation about z \[rad\].
    pub frame_angle: f64,
    /// The targeted rows of the point frame.
    pub rows: Vec<usize>,
}

/// Forward kinematics of a planar chain of revolute z joints: joint i sits at the start
/// of link i; returns joint origins and the tip.
pub fn planar_fk(lengths: &[f64], q: &[f64]) -> (Vec<[f64; 2]>, Vec<f64>, [f64; 2]) {
    let mut origins = Vec::new();
    let mut headings = Vec::new();
    let (mut x, mut y, mut phi) = (0.0, 0.0, 0.0);
    for (len, qi) in lengths.iter().zip(q) {
        origins.push([x, y]);
        phi += qi;
        headings.push(phi);
        x += len * phi.cos();
        y += len * phi.sin();
    }
    (origins, headings, [x, y])
}

/// Columns `[-(p - o)_y, (p - o)_x, 1]` of every joint at planar point `p`.
fn planar_columns(origins: &[[f64; 2]], p: [f64; 2]) -> DMatrix<f64> {
    DMatrix::from_fn(3, origins.len(), |row, j| match row {
        0 => -(p[1] - origins[j][1]),
        1 => p[0] - origins[j][0],
        _ => 1.0,
    })
}

/// Virtual arms of a planar chain (joint i at the start of link i, all about z).
pub fn planar_arms(
    lengths: &[f64],
    q: &[f64],
    points: &[PlanarPoint],
    task_angle: f64,
    contact_rows: &[usize],
) -> Arms {
    let (origins, headings, c) = planar_fk(lengths, q);
    let geometry: Vec<PointGeometry> = points
        .iter()
        .map(|pt| {
            let o = origins[pt.link];
            let h = headings[pt.link];
            let d = pt.fraction * lengths[pt.link];
            let p = [o[0] + d * h.cos(), o[1] + d * h.sin()];
            let transport = DMatrix::from_row_slice(
                3,
                3,
                &[
                    1.0,
                    0.0,
                    -(p[1] - c[1]),
                    0.0,
                    1.0,
                    p[0] - c[0],
                    0.0,
                    0.0,
                    1.0,
                ],
            );
            PointGeometry {
                columns: planar_columns(&origins, p),
                proximal: pt.link + 1,
                frame: planar_rotation(pt.frame_angle),
                transport_from_contact: transport,
                rows: pt.rows.clone(),
            }
        })
        .collect();
    assemble(
        &geometry,
        &planar_columns(&origins, c),
        &planar_rotation(task_angle),
        contact_rows,
    )
}

/// A random planar chain of `n` joints with `extra` points on intermediate links.
pub fn random_planar(rng: &mut Rng, n: usize, extra: usize, subsets: bool) -> Arms {
    let lengths: Vec<f64> = (0..n).map(|_| rng.uniform(0.1, 0.5)).collect();
    let q: Vec<f64> = (0..n).map(|_| rng.uniform(-1.5, 1.5)).collect();
    let points: Vec<PlanarPoint> = (0..extra)
        .map(|_| PlanarPoint {
            link: rng.index(0, n - 1),
            fraction: rng.uniform(0.1, 0.9),
            frame_angle: rng.uniform(-3.0, 3.0),
            rows: if subsets { rng.rows(3) } else { vec![0, 1, 2] },
        })
        .collect();
    let contact = if subsets { rng.rows(3) } else { vec![0, 1, 2] };
    planar_arms(&lengths, &q, &points, rng.uniform(-3.0, 3.0), &contact)
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    v.cross_matrix()
}

fn block_rotation(r: &Rotation3<f64>) -> DMatrix<f64> {
    let mut b = DMatrix::zeros(6, 6);
    b.view_mut((0, 0), (3, 3)).copy_from(r.matrix());
    b.view_mut((3, 3), (3, 3)).copy_from(r.matrix());
    b
}

/// A random spatial chain of `n` joints (random origins and axes, one in five prismatic)
/// with `extra` points on intermediate links. Jacobian columns depend only on the current
/// joint axes and origins, so any such set is a consistent configuration of some chain.
pub fn random_spatial(rng: &mut Rng, n: usize, extra: usize, subsets: bool) -> Arms {
    let mut origins = Vec::new();
    let mut axes = Vec::new();
    let mut prismatic = Vec::new();
    let mut o = Vector3::zeros();
    for _ in 0..n {
        origins.push(o);
        axes.push(rng.unit_vector());
        prismatic.push(rng.uniform(0.0, 1.0) < 0.2);
        o += rng.unit_vector() * rng.uniform(0.1, 0.4);
    }
    let c = o;
    let columns = |p: &Vector3<f64>| {
        let mut x = DMatrix::zeros(6, n);
        for j in 0..n {
            let (lin, ang) = if prismatic[j] {
                (axes[j], Vector3::zeros())
            } else {
                (axes[j].cross(&(p - origins[j])), axes[j])
            };
            x.view_mut((0, j), (3, 1)).copy_from(&lin);
            x.view_mut((3, j), (3, 1)).copy_from(&ang);
        }
        x
    };
    let geometry: Vec<PointGeometry> = (0..extra)
        .map(|_| {
            let link = rng.index(0, n - 1);
            let t = rng.uniform(0.1, 0.9);
            let p = origins[link] + (origins[link + 1] - origins[link]) * t;
            let mut transport = DMatrix::identity(6, 6);
            transport
                .view_mut((0, 3), (3, 3))
                .copy_from(&(-skew(&(p - c))));
            PointGeometry {
                columns: columns(&p),
                proximal: link + 1,
                frame: block_rotation(&rng.rotation()),
                transport_from_contact: transport,
                rows: if subsets {
                    rng.rows(6)
                } else {
                    (0..6).collect()
                },
            }
        })
        .collect();
    let contact = if subsets {
        rng.rows(6)
    } else {
        (0..6).collect()
    };
    assemble(
        &geometry,
        &columns(&c),
        &block_rotation(&rng.rotation()),
        &contact,
    )
}

/// Targets and object for some arms.
#[derive(Debug, Clone)]
pub struct Targets {
    /// `C*`, block-diagonal over the points (r x r).
    pub target_compliance: DMatrix<f64>,
    /// `K_o`, the object's stiffness (l x l), if there is one.
    pub object_stiffness: Option<DMatrix<f64>>,
    /// The weight of each targeted row (r).
    pub weights: DVector<f64>,
}

/// Random block-diagonal SPD target compliance (0.001..0.01 per row), an object of
/// 100..1000 (or none), weights in 0.5..2.
pub fn random_targets(rng: &mut Rng, arms: &Arms, object: bool) -> Targets {
    let r = arms.r();
    let mut c = DMatrix::zeros(r, r);
    for rows in &arms.point_rows {
        let b = rng.spd(rows.len(), 0.001, 0.01);
        c.view_mut((rows.start, rows.start), (rows.len(), rows.len()))
            .copy_from(&b);
    }
    Targets {
        target_compliance: c,
        object_stiffness: object.then(|| rng.spd(arms.l, 100.0, 1000.0)),
        weights: DVector::from_fn(r, |_, _| rng.uniform(0.5, 2.0)),
    }
}

/// [`problem_with`] with the default [`Options`].
pub fn problem(arms: &Arms, targets: &Targets) -> Problem {
    problem_with(arms, targets, Options::default())
}

/// The problem of `targets` for `arms` (C* split into the points' blocks).
pub fn problem_with(arms: &Arms, targets: &Targets, options: Options) -> Problem {
    let points: Vec<Target> = arms
        .point_rows
        .iter()
        .map(|rows| {
            let k = rows.len();
            Target::new(
                targets
                    .target_compliance
                    .view((rows.start, rows.start), (k, k))
                    .into_owned(),
                targets.weights.rows(rows.start, k).into_owned(),
            )
            .expect("the helper builds valid targets")
        })
        .collect();
    Problem::new(
        arms.m,
        arms.l,
        &points,
        &arms.contact_task_rows,
        targets.object_stiffness.as_ref(),
        options,
    )
    .expect("the helper builds valid problems")
}

const MINUS_20_DEG: f64 = -std::f64::consts::PI / 9.0;

/// The paper's arm (METHOD.md sec. 4): 8 links of 0.2 m; the configuration (60 deg, then
/// -20 deg at every joint) is non-singular, the figure's angles are not printed.
pub const PAPER_Q: [f64; 8] = [
    std::f64::consts::FRAC_PI_3,
    MINUS_20_DEG,
    MINUS_20_DEG,
    MINUS_20_DEG,
    MINUS_20_DEG,
    MINUS_20_DEG,
    MINUS_20_DEG,
    MINUS_20_DEG,
];

/// The paper's arm at [`PAPER_Q`] with these points, contact targeting all three rows.
pub fn paper_arm(points: &[PlanarPoint]) -> Arms {
    planar_arms(&[0.2; 8], &PAPER_Q, points, 0.0, &[0, 1, 2])
}

/// `|M|_F |M^+|_F`, an upper bound on the condition number of M on its range (rank
/// decided at 1e-9).
pub fn condition(m: &DMatrix<f64>) -> f64 {
    m.norm() * solver::pseudo_inverse(m, 1e-9).0.norm()
}

/// Random configurations can sit close to a singularity, where a pseudo-inverse is only
/// accurate to `eps * condition` and tests comparing two routes to it would test rounding:
/// keep those with `A`, `J_1` and `J_m` conditioned better than 1e4.
pub fn well_conditioned(arms: &Arms) -> bool {
    [&arms.a, &arms.j1, &arms.jm]
        .iter()
        .all(|m| condition(m) < 1e4)
}
