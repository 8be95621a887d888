//! Sequential colour scale for contour-error maps (pale yellow = small, dark red = large).

use plotters::style::RGBColor;

/// Control points, evenly spaced over [0, 1], interpolated linearly in sRGB.
const STOPS: [(u8, u8, u8); 6] = [
    (255, 240, 170),
    (253, 190, 90),
    (245, 125, 40),
    (215, 50, 35),
    (150, 10, 45),
    (70, 0, 50),
];

/// Colour of `u` in [0, 1] (clamped).
pub fn colour(u: f64) -> RGBColor {
    let u = if u.is_finite() {
        u.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = u * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    let lerp = |a: u8, b: u8| (f64::from(a) + (f64::from(b) - f64::from(a)) * f).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(lerp(a.0, b.0), lerp(a.1, b.1), lerp(a.2, b.2))
}

/// `u` rounded to one of `levels` steps, so runs of similar colour merge into one polyline.
pub fn quantise(u: f64, levels: u32) -> f64 {
    let n = f64::from(levels.max(2) - 1);
    (u.clamp(0.0, 1.0) * n).round() / n
}
