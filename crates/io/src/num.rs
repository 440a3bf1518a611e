//! Shortest round-trip text formatting of floats, shared by the text writers.

use std::fmt::Write;

/// Appends `x` to `out` in the shortest form that parses back to the same `f64`.
///
/// Plain decimal for magnitudes in [1e-5, 1e16) (`0.25`, `3`, `-1.5`), scientific
/// otherwise (`1e-7`, `2.5e20`); `NaN`, `inf` and `-inf` for non-finite values.
pub(crate) fn push_f64(out: &mut String, x: f64) {
    let a = x.abs();
    // Writing into a String cannot fail.
    let _ = if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&a) {
        write!(out, "{x}")
    } else {
        write!(out, "{x:e}")
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmt(x: f64) -> String {
        let mut s = String::new();
        push_f64(&mut s, x);
        s
    }

    #[test]
    fn shortest_forms() {
        assert_eq!(fmt(0.0), "0");
        assert_eq!(fmt(0.002), "0.002");
        assert_eq!(fmt(3.0), "3");
        assert_eq!(fmt(-1.5), "-1.5");
        assert_eq!(fmt(1e-7), "1e-7");
        assert_eq!(fmt(2.5e20), "2.5e20");
        assert_eq!(fmt(f64::NAN), "NaN");
        assert_eq!(fmt(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn round_trips() {
        let values = [
            0.1,
            1.0 / 3.0,
            std::f64::consts::PI * 1e-300,
            -2.0_f64.powi(60),
            f64::MIN_POSITIVE,
            f64::MAX,
            5e-324,
            0.0022265790884003554,
        ];
        for x in values {
            assert_eq!(fmt(x).parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x}");
        }
    }
}
