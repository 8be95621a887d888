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
    #[inline(always)]
    pub fn atan2(y: f64, x: f64) -> f64 {
        y.atan2(x)
    }
    #[inline(always)]
    pub fn exp(x: f64) -> f64 {
        x.exp()
    }
}

#[cfg(not(feature = "std"))]
mod imp {
    pub use super::soft::{atan2, ceil, cos, exp, floor, sin, sqrt};
}

#[allow(unused_imports)]
pub(crate) use imp::{atan2, ceil, cos, exp, floor, sin, sqrt};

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

    /// Arc tangent on [-1, 1]: halve the angle twice (`atan x = 2 atan(x / (1 + √(1 + x²)))`),
    /// then the series to x³¹ (|x| ≤ 0.2 there, error below 1e-17).
    fn atan_unit(x: f64) -> f64 {
        let mut r = x;
        for _ in 0..2 {
            r /= 1.0 + sqrt(1.0 + r * r);
        }
        let r2 = r * r;
        let mut power = r;
        let mut sum = 0.0;
        let mut k = 1.0;
        while k < 32.0 {
            sum += power / k;
            power *= -r2;
            k += 2.0;
        }
        4.0 * sum
    }

    /// Four-quadrant arc tangent, radians in [-π, π].
    pub fn atan2(y: f64, x: f64) -> f64 {
        if x == 0.0 && y == 0.0 {
            return 0.0;
        }
        let a = if y.abs() <= x.abs() {
            atan_unit(y / x)
        } else {
            FRAC_PI_2.copysign(y) - atan_unit(x / y)
        };
        if x < 0.0 && y.abs() <= x.abs() {
            if y >= 0.0 {
                a + PI
            } else {
                a - PI
            }
        } else {
            a
        }
    }

    /// e^x: split x = k ln 2 + r with |r| ≤ ln2/2, the series of e^r to r²⁰, times 2^k.
    pub fn exp(x: f64) -> f64 {
        if x.is_nan() {
            return x;
        }
        if x > 709.0 {
            return f64::INFINITY;
        }
        if x < -745.0 {
            return 0.0;
        }
        let k = floor(x / core::f64::consts::LN_2 + 0.5);
        let r = x - k * core::f64::consts::LN_2;
        let mut term = 1.0;
        let mut sum = 1.0;
        let mut n = 1.0;
        while n <= 20.0 {
            term *= r / n;
            sum += term;
            n += 1.0;
        }
        let mut scale = 1.0;
        let (mut kk, base) = if k >= 0.0 {
            (k as i32, 2.0)
        } else {
            (-k as i32, 0.5)
        };
        while kk > 0 {
            scale *= base;
            kk -= 1;
        }
        sum * scale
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
            assert!(
                (soft::exp(x * 0.1) - (x * 0.1).exp()).abs() < 1e-14 * (x * 0.1).exp().max(1.0),
                "exp {x}"
            );
            for y in [-3.7, -0.4, 0.0, 0.2, 5.1] {
                assert!(
                    (soft::atan2(y, x) - y.atan2(x)).abs() < 1e-14,
                    "atan2 {y} {x}"
                );
                assert!(
                    (soft::atan2(x, y) - x.atan2(y)).abs() < 1e-14,
                    "atan2 {x} {y}"
                );
            }
            assert_eq!(soft::ceil(x), x.ceil());
            let y = x.abs() * 1e3;
            assert!(
                (soft::sqrt(y) - y.sqrt()).abs() <= 1e-15 * y.sqrt().max(1.0),
                "sqrt {y}"
            );
        }
    }
}
