//! Heat map SVG (Fig. 8 style): one value per (column, row) cell, log colour scale, labelled.

use std::fmt::Write as _;

use crate::html::escape;

/// A heat map of `values[row][col]` (NaN = no data).
#[derive(Debug, Clone)]
pub struct HeatMap {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub columns: Vec<String>,
    pub rows: Vec<String>,
    pub values: Vec<Vec<f64>>,
    /// Unit shown on the colour bar and in cells.
    pub unit: String,
}

/// Colour for t in [0, 1]: light yellow → orange → dark purple.
fn colour(t: f64) -> String {
    let stops = [
        (255.0, 247.0, 188.0),
        (254.0, 153.0, 41.0),
        (204.0, 76.0, 2.0),
        (84.0, 39.0, 136.0),
    ];
    let t = t.clamp(0.0, 1.0) * (stops.len() - 1) as f64;
    let i = (t.floor() as usize).min(stops.len() - 2);
    let f = t - i as f64;
    let (a, b) = (stops[i], stops[i + 1]);
    let mix = |p: f64, q: f64| (p + (q - p) * f).round() as u8;
    format!(
        "#{:02x}{:02x}{:02x}",
        mix(a.0, b.0),
        mix(a.1, b.1),
        mix(a.2, b.2)
    )
}

/// Cell text with three significant digits.
pub fn format_value(v: f64) -> String {
    if !v.is_finite() {
        return "–".to_string();
    }
    if v == 0.0 {
        return "0".to_string();
    }
    let digits = (2 - v.abs().log10().floor() as i32).max(0) as usize;
    format!("{v:.digits$}")
}

impl HeatMap {
    /// Render as a standalone SVG; the colour scale is logarithmic when all values are > 0.
    pub fn to_svg(&self) -> String {
        let finite: Vec<f64> = self
            .values
            .iter()
            .flatten()
            .copied()
            .filter(|v| v.is_finite())
            .collect();
        let log = !finite.is_empty() && finite.iter().all(|v| *v > 0.0);
        let tr = |v: f64| if log { v.log10() } else { v };
        let lo = finite.iter().map(|v| tr(*v)).fold(f64::INFINITY, f64::min);
        let hi = finite
            .iter()
            .map(|v| tr(*v))
            .fold(f64::NEG_INFINITY, f64::max);
        let norm = |v: f64| {
            if hi > lo {
                (tr(v) - lo) / (hi - lo)
            } else {
                0.5
            }
        };
        let (cw, ch) = (110.0, 56.0);
        let (ml, mt) = (110.0, 70.0);
        let nc = self.columns.len() as f64;
        let nr = self.rows.len() as f64;
        let w = ml + nc * cw + 150.0;
        let h = mt + nr * ch + 60.0;
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
        );
        let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
        s.push_str(&crate::svg::title_svg(&self.title, w / 2.0));
        for (r, row) in self.rows.iter().enumerate() {
            // First row at the bottom, as on a y axis.
            let y = mt + (nr - 1.0 - r as f64) * ch;
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" text-anchor="end">{}</text>"#,
                ml - 8.0,
                y + ch / 2.0 + 4.0,
                escape(row)
            );
            for (c, _) in self.columns.iter().enumerate() {
                let v = self
                    .values
                    .get(r)
                    .and_then(|vs| vs.get(c))
                    .copied()
                    .unwrap_or(f64::NAN);
                let x = ml + c as f64 * cw;
                let fill = if v.is_finite() {
                    colour(norm(v))
                } else {
                    "#dddddd".to_string()
                };
                let text_fill = if v.is_finite() && norm(v) > 0.55 {
                    "white"
                } else {
                    "black"
                };
                let _ = writeln!(
                    s,
                    r##"<rect x="{x}" y="{y}" width="{cw}" height="{ch}" fill="{fill}" stroke="#ffffff"/><text x="{}" y="{}" text-anchor="middle" fill="{text_fill}">{}</text>"##,
                    x + cw / 2.0,
                    y + ch / 2.0 + 4.0,
                    format_value(v)
                );
            }
        }
        for (c, col) in self.columns.iter().enumerate() {
            let _ = writeln!(
                s,
                r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
                ml + (c as f64 + 0.5) * cw,
                mt + nr * ch + 18.0,
                escape(col)
            );
        }
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            ml + nc * cw / 2.0,
            mt + nr * ch + 42.0,
            escape(&self.x_label)
        );
        let _ = writeln!(
            s,
            r#"<text transform="translate(20 {}) rotate(-90)" text-anchor="middle">{}</text>"#,
            mt + nr * ch / 2.0,
            escape(&self.y_label)
        );
        // Colour bar.
        let bx = ml + nc * cw + 30.0;
        let bh = nr * ch;
        for k in 0..50 {
            let t = k as f64 / 49.0;
            let _ = writeln!(
                s,
                r#"<rect x="{bx}" y="{:.1}" width="18" height="{:.1}" fill="{}"/>"#,
                mt + bh - (k as f64 + 1.0) * bh / 50.0,
                bh / 50.0 + 0.5,
                colour(t)
            );
        }
        if hi.is_finite() {
            let back = |t: f64| if log { 10f64.powf(t) } else { t };
            for (t, y) in [(lo, mt + bh), (0.5 * (lo + hi), mt + bh / 2.0), (hi, mt)] {
                let _ = writeln!(
                    s,
                    r#"<text x="{}" y="{}">{}</text>"#,
                    bx + 24.0,
                    y + 4.0,
                    format_value(back(t))
                );
            }
        }
        let _ = writeln!(
            s,
            r#"<text x="{}" y="{}">{}{}</text>"#,
            bx - 4.0,
            mt - 10.0,
            escape(&self.unit),
            if log { " (log scale)" } else { "" }
        );
        s.push_str("</svg>\n");
        s
    }
}
