//! The linearised closed chain `M q̈ + B q̇ + K q = 0` about a configuration: its
//! undamped modes ([`modes()`]), a damping that gives every mode a stated damping ratio
//! ([`modal_damping`]), and how fast its free motion decays ([`decay`]).
//!
//! Its own crate, beside `multipoint-statics`: the statics (stability of an equilibrium),
//! the controller (its modal joint damping) and the facade (the settling time constant)
//! use it. Errors are `multipoint-dynamics`' (`dynamics::Error`).

use nalgebra::{Complex, DMatrix, DVector, Schur, SymmetricEigen};

use dynamics::{Error, Result};

/// Default damping ratio of [`modal_damping`] [-]: 0.7, just below critical (1), the
/// classic choice that settles a second-order mode in about one period with a 5 %
/// overshoot.
pub const DEFAULT_DAMPING_RATIO: f64 = 0.7;

/// A mode whose stiffness eigenvalue `ω²` is at most this fraction of the largest has no
/// stiffness [-]: the solver's default rank tolerance (DESIGN.md `[solver]
/// rank_tolerance`), so a direction the solver calls a null direction of `K_theta` is a
/// free mode here too.
pub const FREE_MODE_TOLERANCE: f64 = 1e-9;

/// An eigenvalue `λ` of the state matrix counts as zero (a neutral mode: free motion
/// that stops but is not restored) when `|λ|` is at most this fraction of the largest
/// `|λ|` [-]. Schur's absolute round-off is about `1e-16 max|λ|` times the matrix
/// size; 1e-9 keeps a margin of five decades above it while still resolving time
/// constants up to 1e9 times the fastest period.
pub const ZERO_EIGENVALUE_TOLERANCE: f64 = 1e-9;

/// The damping and stiffness in modal coordinates count as diagonal (the modes
/// decouple, [`decay`]'s closed forms apply) when every off-diagonal entry is at most
/// this fraction of the largest entry [-]: round-off of the congruence `Φ^T B Φ` is
/// about 1e-15 of it, and a coupling of 1e-12 moves an eigenvalue by less than 1e-12 of
/// the spectrum's scale.
const DECOUPLED: f64 = 1e-12;

/// Iterations allowed to the Schur decomposition of [`decay`] (nalgebra's QR
/// iteration needs a few per eigenvalue).
const SCHUR_ITERATIONS: usize = 10_000;

/// The undamped modes of `M q̈ + K q = 0`: `K φ_i = ω_i² M φ_i`, `Φ^T M Φ = I`,
/// `Φ^T K Φ = diag(ω_i²)` (simultaneous diagonalisation of `M` and `sym(K)`).
#[derive(Debug, Clone)]
pub struct Modes {
    /// `ω_i²` in ascending order [1/s²]; negative for a direction `K` destabilises.
    pub eigenvalues: DVector<f64>,
    /// `Φ` (m × m), column i the mode shape of `ω_i²`, mass-normalised.
    pub shapes: DMatrix<f64>,
    /// Whether mode i has no stiffness: `ω_i² <= FREE_MODE_TOLERANCE · max ω²` (negative
    /// ones included).
    pub free: Vec<bool>,
    /// The lower Cholesky factor `L` of `M = L L^T` (so that `M Φ = L U` with U
    /// orthogonal).
    lower: DMatrix<f64>,
    /// `U`: the eigenvectors of `L^-1 K L^-T`.
    rotation: DMatrix<f64>,
}

impl Modes {
    /// `ω_i` [rad/s] of each mode, 0 for a free one.
    pub fn frequencies(&self) -> Vec<f64> {
        self.eigenvalues
            .iter()
            .zip(&self.free)
            .map(|(l, free)| if *free { 0.0 } else { l.sqrt() })
            .collect()
    }

    /// The lowest frequency of a mode with stiffness [rad/s], if any.
    pub fn lowest_stiff_frequency(&self) -> Option<f64> {
        self.frequencies()
            .into_iter()
            .zip(&self.free)
            .find(|(_, free)| !**free)
            .map(|(w, _)| w)
    }

    /// The number of modes without stiffness.
    pub fn free_count(&self) -> usize {
        self.free.iter().filter(|f| **f).count()
    }

    /// The joint-space damping `B` whose modal form is `Φ^T B Φ = diag(d)`:
    /// `B = M Φ diag(d) Φ^T M` [N m s/rad].
    ///
    /// # Panics
    /// If `d` does not have one entry per mode.
    pub fn damping_with(&self, d: &DVector<f64>) -> DMatrix<f64> {
        assert_eq!(d.len(), self.free.len(), "one modal damping per mode");
        let lu = &self.lower * &self.rotation;
        let b = &lu * DMatrix::from_diagonal(d) * lu.transpose();
        // Symmetric by construction; remove the round-off asymmetry.
        (&b + b.transpose()) * 0.5
    }
}

fn check_square(what: &'static str, a: &DMatrix<f64>, m: usize) -> Result<()> {
    Ok(numeric::check_square(what, a, m)?)
}

/// The undamped modes of the linearised chain with mass matrix `mass` (m × m, symmetric
/// positive definite) [kg m², kg] and stiffness `stiffness` (m × m; its symmetric part is
/// used) [N m/rad, N/m]: with `M = L L^T` (Cholesky) and `L^-1 sym(K) L^-T = U Λ U^T`
/// (symmetric eigen-decomposition), `Φ = L^-T U`. A mode is free when
/// `ω² <= FREE_MODE_TOLERANCE · max(ω²)`.
///
/// # Errors
/// [`Error::Input`]; [`Error::SingularMassMatrix`] if
/// `M` is not positive definite.
///
/// # Examples
/// ```
/// use nalgebra::{dmatrix};
/// // Two unit masses, one spring of 4 N/m to the ground on the first, none on the
/// // second: one mode at 2 rad/s, one free.
/// let m = dmatrix![1.0, 0.0; 0.0, 1.0];
/// let k = dmatrix![4.0, 0.0; 0.0, 0.0];
/// let modes = modes::modes(&m, &k).unwrap();
/// assert_eq!(modes.free, [true, false]);
/// assert!((modes.lowest_stiff_frequency().unwrap() - 2.0).abs() < 1e-12);
/// ```
pub fn modes(mass: &DMatrix<f64>, stiffness: &DMatrix<f64>) -> Result<Modes> {
    let m = mass.nrows();
    check_square("mass matrix", mass, m)?;
    check_square("stiffness", stiffness, m)?;
    let sym_m = (mass + mass.transpose()) * 0.5;
    let lower = match sym_m.clone().cholesky() {
        Some(c) => c.l(),
        None => {
            return Err(Error::SingularMassMatrix {
                joint: "(linearised chain)".into(),
                pivot: sym_m.diagonal().min(),
                tolerance: 0.0,
            });
        }
    };
    let sym_k = (stiffness + stiffness.transpose()) * 0.5;
    // C = L^-1 K L^-T, by two triangular solves.
    let x = lower
        .solve_lower_triangular(&sym_k)
        .expect("a Cholesky factor has a nonzero diagonal");
    let c = lower
        .solve_lower_triangular(&x.transpose())
        .expect("a Cholesky factor has a nonzero diagonal");
    let c = (&c + c.transpose()) * 0.5;
    let eigen = SymmetricEigen::new(c);
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    let eigenvalues = DVector::from_iterator(m, order.iter().map(|&i| eigen.eigenvalues[i]));
    let rotation = DMatrix::from_fn(m, m, |r, c| eigen.eigenvectors[(r, order[c])]);
    let shapes = lower
        .transpose()
        .solve_upper_triangular(&rotation)
        .expect("a Cholesky factor has a nonzero diagonal");
    let largest = eigenvalues.iter().fold(0.0f64, |a, l| a.max(*l));
    let free = eigenvalues
        .iter()
        .map(|l| *l <= FREE_MODE_TOLERANCE * largest)
        .collect();
    Ok(Modes {
        eigenvalues,
        shapes,
        free,
        lower,
        rotation,
    })
}

/// The result of [`modal_damping`]: the damping matrix and how it was chosen.
#[derive(Debug, Clone)]
pub struct ModalDamping {
    /// `B` (m × m, symmetric positive definite) [N m s/rad or N s/m].
    pub damping: DMatrix<f64>,
    /// The modes it damps.
    pub modes: Modes,
    /// The damping ratio ζ of every mode with stiffness [-].
    pub ratio: f64,
    /// The rate `d` at which a free mode's speed decays, `q̈_i = -d q̇_i` [1/s].
    pub free_rate: f64,
}

/// A joint damping `B` for which every mode of the linearised chain `M q̈ + B q̇ + K q = 0`
/// (see [`modes()`]) is damped with ratio `ratio` ζ: in modal coordinates (`q = Φ η`,
/// `Φ^T M Φ = I`, `Φ^T K Φ = diag(ω_i²)`) each mode reads `η̈_i + d_i η̇_i + ω_i² η_i = 0`
/// with `d_i = 2 ζ ω_i`, so `B = M Φ diag(d) Φ^T M`. A free mode (no stiffness, or a
/// negative one) gets `d_i = free_rate` [1/s], its speed decaying as `exp(-free_rate t)`;
/// by default `free_rate = 2 ζ ω_min` with `ω_min` the lowest stiff frequency, the
/// damping the softest stiff mode gets (and 1/s if no mode has stiffness).
///
/// # Errors
/// As [`modes()`]; [`Error::InvalidSetting`] for a ratio or rate that is not positive and
/// finite.
///
/// # Examples
/// ```
/// use nalgebra::dmatrix;
/// // A 2 kg mass on an 8 N/m spring: ω = 2 rad/s; ζ = 0.7 needs B = 2 ζ ω m = 5.6 N s/m.
/// let b = modes::modal_damping(&dmatrix![2.0], &dmatrix![8.0], 0.7, None).unwrap();
/// assert!((b.damping[(0, 0)] - 5.6).abs() < 1e-12);
/// ```
pub fn modal_damping(
    mass: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
    ratio: f64,
    free_rate: Option<f64>,
) -> Result<ModalDamping> {
    if !(ratio.is_finite() && ratio > 0.0) {
        return Err(Error::InvalidSetting {
            what: "damping ratio",
            reason: format!("{ratio} must be positive and finite"),
        });
    }
    let modes = modes(mass, stiffness)?;
    let free_rate = match free_rate {
        Some(r) if r.is_finite() && r > 0.0 => r,
        Some(r) => {
            return Err(Error::InvalidSetting {
                what: "free-mode damping rate",
                reason: format!("{r} 1/s must be positive and finite"),
            });
        }
        None => modes
            .lowest_stiff_frequency()
            .map_or(1.0, |w| 2.0 * ratio * w),
    };
    let d = DVector::from_iterator(
        modes.free.len(),
        modes.eigenvalues.iter().zip(&modes.free).map(|(l, free)| {
            if *free {
                free_rate
            } else {
                2.0 * ratio * l.sqrt()
            }
        }),
    );
    Ok(ModalDamping {
        damping: modes.damping_with(&d),
        modes,
        ratio,
        free_rate,
    })
}

/// How the free motion of `M q̈ + B q̇ + K q = 0` dies out: the eigenvalues `λ` of its
/// state matrix `[[0, I], [-M^-1 K, -M^-1 B]]` (motion `∝ exp(λ t)`).
#[derive(Debug, Clone)]
pub struct Decay {
    /// The time constant `1 / min(-Re λ)` over the decaying modes \[s\]: the slowest
    /// rate at which any motion that dies out does so (`None` if none decays).
    pub slowest: Option<f64>,
    /// Eigenvalues with `|λ| <= ZERO_EIGENVALUE_TOLERANCE · max|λ|`: directions without
    /// stiffness, where a disturbed chain comes to rest (its speed decaying with one of
    /// the other eigenvalues) but is not brought back.
    pub neutral: usize,
    /// Nonzero eigenvalues with `|Re λ| <= ZERO_EIGENVALUE_TOLERANCE · max|λ|`: modes
    /// that oscillate without decaying (no damping on them).
    pub undamped: usize,
    /// Eigenvalues with `Re λ > ZERO_EIGENVALUE_TOLERANCE · max|λ|`: motion that grows.
    pub unstable: usize,
    /// All 2m eigenvalues [1/s].
    pub eigenvalues: Vec<Complex<f64>>,
}

/// The eigenvalues of the linearised chain with mass `mass`, damping `damping` and
/// stiffness `stiffness` (each m × m) [kg m², N m s/rad, N m/rad], sorted into decaying,
/// neutral, undamped and unstable ones ([`Decay`]).
///
/// # Errors
/// As [`modes()`]; [`Error::InvalidSetting`] if the Schur decomposition does not converge.
///
/// # Examples
/// ```
/// use nalgebra::dmatrix;
/// // 1 kg, 4 N/m, 1 N s/m: λ = -0.5 ± i 1.94, time constant 2 s.
/// let d = modes::decay(&dmatrix![1.0], &dmatrix![1.0], &dmatrix![4.0]).unwrap();
/// assert!((d.slowest.unwrap() - 2.0).abs() < 1e-9);
/// // Without the spring the position is not restored: one neutral eigenvalue, and the
/// // speed decays at 1/s.
/// let free = modes::decay(&dmatrix![1.0], &dmatrix![1.0], &dmatrix![0.0]).unwrap();
/// assert_eq!(free.neutral, 1);
/// assert!((free.slowest.unwrap() - 1.0).abs() < 1e-9);
/// ```
pub fn decay(
    mass: &DMatrix<f64>,
    damping: &DMatrix<f64>,
    stiffness: &DMatrix<f64>,
) -> Result<Decay> {
    let m = mass.nrows();
    check_square("mass matrix", mass, m)?;
    check_square("damping", damping, m)?;
    check_square("stiffness", stiffness, m)?;
    // In the mass-normalised modes of (M, sym K), q = Φ y: ÿ + Φ^T B Φ ẏ + Φ^T K Φ y = 0.
    // A damping diagonal there (modal, or proportional) decouples the modes, whose
    // eigenvalues are then closed forms; otherwise the 2m state matrix, which is far
    // better scaled in these coordinates than with M^-1 (its entries are ω² and rates
    // instead of stiffness over inertia), goes to a Schur decomposition.
    let modes = modes(mass, stiffness)?;
    let phi = &modes.shapes;
    let b = phi.transpose() * damping * phi;
    let k = phi.transpose() * stiffness * phi;
    let off_diagonal = |a: &DMatrix<f64>| {
        let scale = a.amax();
        (0..m).all(|i| (0..m).all(|j| i == j || a[(i, j)].abs() <= DECOUPLED * scale))
    };
    let eigenvalues: Vec<Complex<f64>> = if off_diagonal(&b) && off_diagonal(&k) {
        let mut out = Vec::with_capacity(2 * m);
        for i in 0..m {
            // λ² + d λ + w = 0.
            let (d, w) = (b[(i, i)], k[(i, i)]);
            let disc = 0.25 * d * d - w;
            if disc >= 0.0 {
                // The root of larger magnitude first, the other from the product w:
                // no cancellation for a stiff, lightly damped mode or a free one.
                let big = -0.5 * d - disc.sqrt().copysign(d);
                let small = if big == 0.0 { 0.0 } else { w / big };
                out.push(Complex::new(big, 0.0));
                out.push(Complex::new(small, 0.0));
            } else {
                let im = (-disc).sqrt();
                out.push(Complex::new(-0.5 * d, im));
                out.push(Complex::new(-0.5 * d, -im));
            }
        }
        out
    } else {
        let mut a = DMatrix::zeros(2 * m, 2 * m);
        for i in 0..m {
            a[(i, m + i)] = 1.0;
            for j in 0..m {
                a[(m + i, j)] = -k[(i, j)];
                a[(m + i, m + j)] = -b[(i, j)];
            }
        }
        let schur = Schur::try_new(a, f64::EPSILON, SCHUR_ITERATIONS).ok_or_else(|| {
            Error::InvalidSetting {
                what: "linearised chain",
                reason: "the eigenvalues of its state matrix did not converge".into(),
            }
        })?;
        schur.complex_eigenvalues().iter().copied().collect()
    };
    let scale = eigenvalues.iter().fold(0.0f64, |s, l| s.max(l.norm()));
    let zero = ZERO_EIGENVALUE_TOLERANCE * scale;
    let (mut neutral, mut undamped, mut unstable) = (0, 0, 0);
    let mut slowest_rate = f64::INFINITY;
    for l in &eigenvalues {
        if l.norm() <= zero {
            neutral += 1;
        } else if l.re.abs() <= zero {
            undamped += 1;
        } else if l.re > 0.0 {
            unstable += 1;
        } else {
            slowest_rate = slowest_rate.min(-l.re);
        }
    }
    Ok(Decay {
        slowest: slowest_rate.is_finite().then(|| 1.0 / slowest_rate),
        neutral,
        undamped,
        unstable,
        eigenvalues,
    })
}
