//! The two level-1 loops under the Cholesky (and the solver's products).

/// `y += alpha x` over the common length of the two slices.
#[inline]
pub fn axpy(y: &mut [f64], alpha: f64, x: &[f64]) {
    let n = y.len().min(x.len());
    let (y, x) = (&mut y[..n], &x[..n]);
    for i in 0..n {
        y[i] += alpha * x[i];
    }
}

/// `x . y` over the common length of the two slices.
#[inline]
pub fn dot(x: &[f64], y: &[f64]) -> f64 {
    // Two partial sums: at the solver's lengths (3 to 30) the dependency chain of one
    // sum, not the loop, sets the time.
    let n = x.len().min(y.len());
    let (x, y) = (&x[..n], &y[..n]);
    let (mut s0, mut s1) = (0.0, 0.0);
    let mut i = 0;
    while i + 1 < n {
        s0 += x[i] * y[i];
        s1 += x[i + 1] * y[i + 1];
        i += 2;
    }
    if i < n {
        s0 += x[i] * y[i];
    }
    s0 + s1
}
