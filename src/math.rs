//! The meaning of the functions whose Rust counterparts differ from ArithExpression's, shared by
//! the reference evaluator and the VM so the two cannot disagree: NaN propagates through every
//! function (`f64::min`/`max` would drop it), so an undefined value is never silently replaced.

#[inline]
pub fn min(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

#[inline]
pub fn max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// `clamp(x, lo, hi)` = `max(min(x, hi), lo)`; a reversed range gives `lo`, never a panic.
#[inline]
pub fn clamp(x: f64, lo: f64, hi: f64) -> f64 {
    max(min(x, hi), lo)
}
