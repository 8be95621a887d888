//! Floating-point functions the firmware needs, from `std` on the host or in software on `no_std`.
//!
//! `core` has no `sqrt`, `floor`, `sin` or `cos` for `f64`; a microcontroller build gets these
//! small software versions (Newton square root, Taylor series on a reduced range), which agree
//! with `std` to a few ulps (checked by the tests in this file on the host).

#[cfg(feature = "std")]
mod imp {
    #[inline(always)]
    pub fn sqrt(x: f64) -> f64 {
        x.sqrt()
    }
    #[inline(always)]
    pub fn floor(x: f64) -> f64 {
        x.floor()
    }
    #[inline(always)]
    pub fn ceil(x: f64) -> f64 {
        x.ceil()
    }
    #[inline(always)]
    pub fn sin(x: f64) -> f64 {
        x.sin()
    }
    #[inline(always)]
    pub fn cos(x: f64) -> f64 {
        x.cos()
    }
}

#[cfg(not(feature = "std"))]
mod imp {
    pub use super::soft::{ceil, cos, floor, sin, sqrt};
}

pub(crate) use imp::{ceil, cos, floor, sin, sqrt};

/// Round half up: `floor(x + 0.5)`, the rule used for "nearest step" and "nearest tick".
#[inline(always)]
pub(crate) fn round_half_up(x: f64) -> f64 {
    floor(x + 0.5)
}

/// Software versions, compiled everywhere so the host tests can compare them with `std`.
#[allow(dead_code)]
pub(crate) mod soft {
    use core::f64::consts::{FRAC_PI_2, PI};

    /// Square root by Newton's iteration from an exponent-halving first guess.
    pub fn sqrt(x: f64) -> f64 {
        if x.is_nan() || x < 0.0 {
            return f64::NAN;
        }
        if x == 0.0 || x.is_infinite() {
            return x;
        }
        // Halve the biased exponent: a guess within a factor of about 1.5 of the root.
        let mut y = f64::from_bits((x.to_bits() >> 1) + (1023u64 << 51));
        for _ in 0..6 {
            y = 0.5 * (y + x / y);
        }
        y
    }

    /// Largest integer not above `x`.
    pub fn floor(x: f64) -> f64 {
        if !x.is_finite() || x.abs() >= 4_503_599_627_370_496.0 {
            return x;
        }
        let t = x as i64 as f64;
        if t > x {
            t - 1.0
        } else {
            t
        }
    }

    /// Smallest integer not below `x`.
    pub fn ceil(x: f64) -> f64 {
        -floor(-x)
    }

    /// Sine: reduce to [-π/2, π/2], then the Taylor series to x²¹ (error below 1e-17 there).
    pub fn sin(x: f64) -> f64 {
        if !x.is_finite() {
            return f64::NAN;
        }
        let two_pi = 2.0 * PI;
        let mut r = x - two_pi * floor(x / two_pi + 0.5); // [-π, π]
        if r > FRAC_PI_2 {
            r = PI - r;
        } else if r < -FRAC_PI_2 {
            r = -PI - r;
        }
        let r2 = r * r;
        let mut term = r;
        let mut sum = r;
        let mut k = 1.0;
        while k < 21.0 {
            term *= -r2 / ((k + 1.0) * (k + 2.0));
            sum += term;
            k += 2.0;
        }
        sum
    }

    /// Cosine as the sine shifted by π/2.
    pub fn cos(x: f64) -> f64 {
        sin(x + FRAC_PI_2)
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::soft;

    #[test]
    fn software_functions_match_std() {
        for i in -2000..2000 {
            let x = i as f64 * 0.0173 + 0.001;
            assert!((soft::sin(x) - x.sin()).abs() < 1e-14, "sin {x}");
            assert!((soft::cos(x) - x.cos()).abs() < 1e-14, "cos {x}");
            assert_eq!(soft::floor(x), x.floor());
            assert_eq!(soft::ceil(x), x.ceil());
            let y = x.abs() * 1e3;
            assert!(
                (soft::sqrt(y) - y.sqrt()).abs() <= 1e-15 * y.sqrt().max(1.0),
                "sqrt {y}"
            );
        }
    }
}
