//! The transforms' arithmetic: column-major 4 × 4 products and unit vectors.

/// `a · b` for column-major 4 × 4 matrices.
pub(super) fn mul(a: &[f64; 16], b: &[f64; 16]) -> [f64; 16] {
    let mut c = [0.0; 16];
    for col in 0..4 {
        for row in 0..4 {
            let mut s = 0.0;
            for k in 0..4 {
                s += a[4 * k + row] * b[4 * col + k];
            }
            c[4 * col + row] = s;
        }
    }
    c
}

pub(super) fn normalise(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n > 0.0 && n.is_finite() {
        [v[0] / n, v[1] / n, v[2] / n]
    } else {
        [0.0; 3]
    }
}
