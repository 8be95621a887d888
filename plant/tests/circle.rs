//! The circle experiment: quasi-static check against the static compliance, peaks per
//! revolution, and mesh convergence of the deviation.

use plant::{assembly::Mechanism, circle_experiment, statics, CircleSpec, MechanismSpec, StartUp};

fn slow_circle(mech: MechanismSpec, speed: f64) -> CircleSpec {
    let mut c = CircleSpec::paper(mech, speed);
    c.start_up = StartUp::Ramp;
    c.turns = 2.0;
    c
}

/// Quasi-static circle: at 1 mm/s (2βΩ = 0.02, all modes far above Ω) the maximum deviation
/// after the first turn equals the static response to the centripetal inertia load,
/// max_θ |c(θ)·m·v²/R| where c(θ) is the assembled structure's static compliance at the head's
/// position in the radial direction for the inertia of what each leadscrew drives (head along
/// X; head and central beam along Y), within 5 %. The head-only estimate m_h·v²/R·c_head is
/// printed alongside.
#[test]
fn quasi_static_circle_matches_static_compliance() {
    let v = 0.001;
    let r = 0.01;
    for mech in [
        MechanismSpec::paper_rigid(0.010),
        MechanismSpec::paper_rigid(0.005).with_elements_per_beam(8),
        MechanismSpec::paper_flexible(0.010, 297e3),
        MechanismSpec::paper_flexible(0.015, 29.7e3).with_elements_per_beam(4),
    ] {
        let res = circle_experiment(&slow_circle(mech, v)).unwrap();
        let qs = statics::quasi_static_circle_deviation(&mech, (0.15, 0.15), r, v, 720).unwrap();
        let qs_max = qs.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let m = Mechanism::new(&mech).unwrap();
        let c = statics::head_compliance(&m, 0.15, 0.15).unwrap();
        let head_only = mech.head.mass_kg * v * v / r * c[0][0].max(c[1][1]);
        let dyn_max = res.max_abs_deviation_after_first_turn_m;
        println!(
            "N = {}, {:?}: dynamic {dyn_max:.4e} m, quasi-static {qs_max:.4e} m (ratio {:.4}), head-only m·v²/R·c {head_only:.4e} m",
            mech.elements_per_beam,
            mech.support.kind,
            dyn_max / qs_max
        );
        assert!((dyn_max / qs_max - 1.0).abs() < 0.05);
    }
}

/// Two deviation peaks per revolution (paper section 3.1: twenty peaks in ten turns): the X
/// and Y compliances differ, so the radial deviation varies as cos 2θ.
#[test]
fn rigid_model_has_two_peaks_per_revolution() {
    for d in [0.005, 0.010] {
        let c = CircleSpec::paper(MechanismSpec::paper_rigid(d), 0.010);
        let res = circle_experiment(&c).unwrap();
        println!(
            "Ø{} mm: {} peaks per revolution",
            d * 1e3,
            res.peaks_per_revolution
        );
        assert!((res.peaks_per_revolution - 2.0).abs() < 0.15);
    }
}

/// Mesh convergence of the circle deviation, N = 1, 2, 4, 8, 16 (Ø10 mm, 10 mm/s, ramped
/// start, max after the first turn). The central beam's end moment enters each lateral beam as
/// a point moment at y_i, where the exact slope has a kink; the Hermite interpolant of the
/// slope inside an element then converges only as O(h), so the changes halve roughly with
/// each refinement: asserted are shrinking changes from N = 4 on and |d16 − d8| < 3 % of d16.
/// The single element (the paper's model) is reported against N = 16.
#[test]
fn circle_deviation_converges_with_mesh() {
    for mech in [
        MechanismSpec::paper_rigid(0.010),
        MechanismSpec::paper_flexible(0.010, 297e3),
    ] {
        let d: Vec<f64> = [1, 2, 4, 8, 16]
            .iter()
            .map(|&n| {
                let c = slow_circle(mech.with_elements_per_beam(n), 0.010);
                circle_experiment(&c)
                    .unwrap()
                    .max_abs_deviation_after_first_turn_m
            })
            .collect();
        println!(
            "{:?}: max deviation N = 1, 2, 4, 8, 16: {:.5?} µm; N = 1 / N = 16 = {:.3}",
            mech.support.kind,
            d.iter().map(|x| x * 1e6).collect::<Vec<_>>(),
            d[0] / d[4]
        );
        let steps: Vec<f64> = d.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
        assert!(steps[3] < steps[2] && steps[2] < steps[0]);
        assert!((d[3] / d[4] - 1.0).abs() < 0.03);
    }
}
