//! `sqrt`, `hypot` and `atan2` for the `no_std` build (std's live outside `core`).
//!
//! Accuracy within a few ulp, which is all arc geometry needs:
//! - `sqrt`: exponent-halving initial guess (within ~6 %), then Newton's iteration
//!   `y ← (y + x/y)/2`, which doubles the correct digits per step; six steps reach f64 precision.
//! - `atan`: arguments above 1 use `atan z = ±π/2 − atan(1/z)`; the half-angle identity
//!   `atan t = 2·atan(t / (1 + √(1 + t²)))` then shrinks `|t|` below 0.05, where the Taylor
//!   series `t − t³/3 + t⁵/5 − …` converges to 1e-20 in eight terms.

use core::f64::consts::{FRAC_PI_2, PI};

pub fn sqrt(x: f64) -> f64 {
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x == 0.0 || x.is_infinite() {
        return x;
    }
    let mut y = f64::from_bits((x.to_bits() >> 1) + 0x1FF8_0000_0000_0000);
    for _ in 0..6 {
        y = 0.5 * (y + x / y);
    }
    y
}

pub fn hypot(x: f64, y: f64) -> f64 {
    let (a, b) = (x.abs(), y.abs());
    let (big, small) = if a > b { (a, b) } else { (b, a) };
    if big == 0.0 || big.is_infinite() {
        return big;
    }
    let r = small / big;
    big * sqrt(1.0 + r * r)
}

fn atan(z: f64) -> f64 {
    if z.is_nan() {
        return z;
    }
    if z.abs() > 1.0 {
        let base = if z > 0.0 { FRAC_PI_2 } else { -FRAC_PI_2 };
        return base - atan(1.0 / z);
    }
    let mut t = z;
    let mut scale = 1.0;
    while t.abs() > 0.05 {
        t /= 1.0 + sqrt(1.0 + t * t);
        scale *= 2.0;
    }
    let t2 = t * t;
    let mut sum = 0.0;
    let mut power = t;
    for k in 0..8 {
        let term = power / f64::from(2 * k + 1);
        sum += if k % 2 == 0 { term } else { -term };
        power *= t2;
    }
    scale * sum
}

pub fn atan2(y: f64, x: f64) -> f64 {
    if x > 0.0 {
        atan(y / x)
    } else if x < 0.0 {
        if y >= 0.0 {
            atan(y / x) + PI
        } else {
            atan(y / x) - PI
        }
    } else if y > 0.0 {
        FRAC_PI_2
    } else if y < 0.0 {
        -FRAC_PI_2
    } else {
        0.0
    }
}

#[cfg(all(test, feature = "std"))]
mod tests {
    #[test]
    fn agrees_with_std() {
        for i in -200..200 {
            for j in -200..200 {
                let (y, x) = (f64::from(i) * 0.37, f64::from(j) * 0.53);
                assert!((super::atan2(y, x) - y.atan2(x)).abs() < 1e-14, "{y} {x}");
                let h = x.hypot(y);
                assert!((super::hypot(x, y) - h).abs() <= 4.0 * f64::EPSILON * h);
            }
        }
        for x in [1e-300, 1e-10, 0.5, 2.0, 3.0, 1e10, 1e300] {
            assert!((super::sqrt(x) - x.sqrt()).abs() <= 2.0 * f64::EPSILON * x.sqrt());
        }
    }
}
