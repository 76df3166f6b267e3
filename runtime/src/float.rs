//! Comparisons that keep NaN.
//!
//! `f64::max` and `f64::min` return the other operand when one is NaN, so a running maximum
//! of errors, or the worst case of an objective, silently forgets a NaN. Every aggregate in
//! ridegen that must not forget one uses these instead.

/// The larger of `a` and `b`, or NaN if either is NaN.
#[inline]
pub fn max_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// The smaller of `a` and `b`, or NaN if either is NaN.
#[inline]
pub fn min_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nan_is_kept_on_either_side() {
        assert!(max_nan(f64::NAN, 1.0).is_nan());
        assert!(max_nan(1.0, f64::NAN).is_nan());
        assert!(min_nan(f64::NAN, 1.0).is_nan());
        assert!(min_nan(1.0, f64::NAN).is_nan());
        assert_eq!(max_nan(1.0, 2.0), 2.0);
        assert_eq!(min_nan(1.0, 2.0), 1.0);
        assert_eq!(max_nan(f64::NEG_INFINITY, -3.0), -3.0);
        // The fold that tests use: a NaN anywhere survives to the end.
        let worst = [0.1, f64::NAN, 0.3].iter().fold(0.0, |m, &x| max_nan(m, x));
        assert!(worst.is_nan());
    }
}
