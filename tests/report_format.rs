//! Number formats and colour scale of the report.

use stepflex::report::colour_scale::{colour, quantise};
use stepflex::report::html::escape;
use stepflex::report::theme::{fmt_sig, fmt_tick, pow10_label};

#[test]
fn numbers_read_well() {
    assert_eq!(fmt_sig(0.070710678, 4), "0.07071");
    assert_eq!(fmt_sig(12.3456, 3), "12.3");
    assert_eq!(fmt_sig(6.946e-4, 4), "6.946e-4");
    assert_eq!(fmt_sig(0.0, 4), "0");
    assert_eq!(fmt_tick(0.100), "0.1");
    assert_eq!(fmt_tick(150.0), "150");
    assert_eq!(fmt_tick(-2e-16), "0");
    assert_eq!(fmt_tick(-2e-12), "-2.00e-12");
    assert_eq!(pow10_label(4), "10⁴");
    assert_eq!(pow10_label(1), "10");
    assert_eq!(pow10_label(0), "1");
    assert_eq!(pow10_label(-6), "10⁻⁶");
}

#[test]
fn colour_scale_runs_pale_to_dark_and_clamps() {
    let lum = |u: f64| {
        let c = colour(u);
        0.299 * f64::from(c.0) + 0.587 * f64::from(c.1) + 0.114 * f64::from(c.2)
    };
    let mut last = f64::INFINITY;
    for i in 0..=20 {
        let l = lum(i as f64 / 20.0);
        assert!(l < last, "lightness must fall monotonically");
        last = l;
    }
    assert_eq!(colour(-1.0), colour(0.0));
    assert_eq!(colour(2.0), colour(1.0));
    assert_eq!(colour(f64::NAN), colour(0.0));
    assert_eq!(quantise(0.49, 3), 0.5);
}

#[test]
fn html_escapes_feature_names() {
    assert_eq!(escape("<b>&\"'"), "&lt;b&gt;&amp;&quot;&#39;");
}
