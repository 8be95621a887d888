//! Streaming statistics against exact references: quantiles within the histogram resolution.

use stepflex::compare::{Accumulator, LogHistogram, Point, Stages, WorstPlace, WorstPlaces};

/// Deterministic uniform numbers in [0, 1) (64-bit LCG, Knuth's MMIX constants).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn nearest_rank(sorted: &[f64], q: f64) -> f64 {
    let rank = ((q * sorted.len() as f64).ceil() as usize).max(1);
    sorted[rank - 1]
}

#[test]
fn quantiles_match_a_sorted_reference_within_the_resolution() {
    for (seed, n) in [(1u64, 1000usize), (7, 12_345), (42, 200_000)] {
        let mut rng = Lcg(seed);
        let mut acc = Accumulator::new(64);
        let mut values = Vec::with_capacity(n);
        for _ in 0..n {
            // Log-uniform magnitudes over 1e-5 .. 1 mm, random sign.
            let v = 10f64.powf(-5.0 + 5.0 * rng.next());
            let v = if rng.next() < 0.5 { -v } else { v };
            acc.add(v);
            values.push(v);
        }
        let mut mags: Vec<f64> = values.iter().map(|v| v.abs()).collect();
        mags.sort_by(f64::total_cmp);
        let m = acc.metrics();
        let res = acc.quantile_resolution();
        assert!(res < 0.006, "{res}");
        for (q, got) in [(0.95, m.p95.unwrap()), (0.99, m.p99.unwrap())] {
            let want = nearest_rank(&mags, q);
            assert!(
                ((got - want) / want).abs() <= res,
                "n {n} q {q}: {got} vs {want} (res {res})"
            );
        }
        assert_eq!(m.max.unwrap(), *mags.last().unwrap());
        let rms = (values.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        assert!(((m.rms.unwrap() - rms) / rms).abs() < 1e-12);
        assert_eq!(m.count, n as u64);
    }
}

#[test]
fn histogram_edges_zero_and_overflow() {
    let mut h = LogHistogram::new(8);
    assert!(h.quantile(0.5).is_none());
    for _ in 0..10 {
        h.add(0.0);
    }
    assert_eq!(h.quantile(0.99), Some(0.0));
    h.add(5e3);
    assert_eq!(h.quantile(1.0), Some(5e3));
    let empty = Accumulator::new(8).metrics();
    assert_eq!(empty.count, 0);
    assert!(empty.max.is_none() && empty.p99.is_none());
}

#[test]
fn worst_places_keep_one_entry_per_line_worst_first() {
    let mut w = WorstPlaces::new(3);
    let place = |line: u32, e: f64| WorstPlace {
        line,
        layer: 0,
        feature: String::new(),
        t_s: 0.0,
        z_mm: 0.2,
        head: Point::default(),
        commanded: Point::default(),
        head_abs_mm: e,
        contour_error_mm: Stages::default(),
        budget_normal_mm: Default::default(),
        along_path_lag_mm: 0.0,
        along_path_lag_ms: None,
        speed_mm_s: 0.0,
    };
    for (line, e) in [
        (1, 0.1),
        (1, 0.3),
        (2, 0.2),
        (3, 0.05),
        (4, 0.25),
        (1, 0.2),
        (5, 0.01),
    ] {
        w.offer(line, e, || place(line, e));
    }
    let got: Vec<(u32, f64)> = w
        .into_sorted()
        .iter()
        .map(|p| (p.line, p.head_abs_mm))
        .collect();
    assert_eq!(got, vec![(1, 0.3), (4, 0.25), (2, 0.2)]);
}
