//! Property tests: invariants of the constraints, compliances and input paths over random
//! positions and parameters.

use plant::{
    assembly::Mechanism, constraints::Constraints, statics, CirclePath, MechanismSpec, Path,
    SegmentPath, StartUp,
};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// The constraint rows are continuous (Hermite C¹) as a contact point crosses an element
    /// boundary: rows at node ± 1e-9 m differ by O(1e-9 · 6/h²), not O(1).
    #[test]
    fn constraint_rows_continuous_across_nodes(n in 2usize..9, node in 1usize..8, other in 0.01f64..0.29) {
        let node = node.min(n - 1);
        let spec = MechanismSpec::paper_flexible(0.01, 297e3).with_elements_per_beam(n);
        let mech = Mechanism::new(&spec).unwrap();
        let p = 0.3 * node as f64 / n as f64;
        let mut a = Constraints::new(&mech);
        let mut b = Constraints::new(&mech);
        for (xa, ya, xb, yb) in [(p - 1e-9, other, p + 1e-9, other), (other, p - 1e-9, other, p + 1e-9)] {
            a.update(&mech, xa, ya);
            b.update(&mech, xb, yb);
            let d = a.to_dense(mech.n_dofs()) - b.to_dense(mech.n_dofs());
            // smooth variation is ψ''·Δ ≤ (6/h²)·2e-9 ≈ 1e-6; a jump would be O(1)
            prop_assert!(d.amax() < 1e-4, "jump {}", d.amax());
        }
    }

    /// Maxwell-Betti reciprocity: the head compliance matrix is symmetric and positive
    /// definite at any position, for any support and mesh.
    #[test]
    fn head_compliance_is_symmetric_positive(x in 0.0f64..0.3, y in 0.0f64..0.3, n in 1usize..5, flexible in any::<bool>()) {
        let spec = if flexible { MechanismSpec::paper_flexible(0.01, 297e3) } else { MechanismSpec::paper_rigid(0.01) }
            .with_elements_per_beam(n);
        let mech = Mechanism::new(&spec).unwrap();
        let c = statics::head_compliance(&mech, x, y).unwrap();
        let scale = c[0][0].abs().max(c[1][1].abs());
        prop_assert!((c[0][1] - c[1][0]).abs() <= 1e-7 * scale);
        prop_assert!(c[0][0] > 0.0 && c[1][1] > 0.0 && c[0][0] * c[1][1] >= c[0][1] * c[1][0]);
    }

    /// The analytic paths are self-consistent: velocity and acceleration are the derivatives
    /// of position (central differences), including across the end of the circle's ramp.
    #[test]
    fn path_derivatives_are_consistent(t in 0.0f64..8.0, ramp in any::<bool>()) {
        let circle = CirclePath {
            center_x_m: 0.15, center_y_m: 0.15, radius_m: 0.01, speed_m_s: 0.01,
            start_up: if ramp { StartUp::Ramp } else { StartUp::Abrupt }, turns: 1.0,
        };
        let seg = SegmentPath::new(&[(0.05, 0.05), (0.2, 0.1), (0.1, 0.25)], 0.05, 0.5);
        let paths: [&dyn Path; 2] = [&circle, &seg];
        let h = 1e-6;
        for p in paths {
            let (a, b, c) = (p.state(t - h), p.state(t), p.state(t + h));
            let tol_v = 1e-6;
            prop_assert!(((c.x_m - a.x_m) / (2.0 * h) - b.vx_m_s).abs() < tol_v);
            prop_assert!(((c.y_m - a.y_m) / (2.0 * h) - b.vy_m_s).abs() < tol_v);
            // accelerations are discontinuous at trapezoid corners: skip those instants
            let dax = ((c.vx_m_s - a.vx_m_s) / (2.0 * h) - b.ax_m_s2).abs();
            let day = ((c.vy_m_s - a.vy_m_s) / (2.0 * h) - b.ay_m_s2).abs();
            let jump = (c.ax_m_s2 - a.ax_m_s2).abs() + (c.ay_m_s2 - a.ay_m_s2).abs();
            if jump < 1e-3 {
                prop_assert!(dax < 1e-4 && day < 1e-4, "{dax} {day}");
            }
        }
    }
}

/// The ramp reaches full angular speed v/R with zero angular acceleration after half a
/// period, having covered ω·t_r/2 (∫ smooth step = ½), and starts at (x0 + R, y0) at rest.
#[test]
fn circle_ramp_reaches_full_speed_smoothly() {
    let c = CirclePath {
        center_x_m: 0.15,
        center_y_m: 0.15,
        radius_m: 0.01,
        speed_m_s: 0.01,
        start_up: StartUp::Ramp,
        turns: 10.0,
    };
    let tr = c.ramp_s();
    assert!((tr - std::f64::consts::PI).abs() < 1e-12);
    let (th, w, dw) = c.angle(tr);
    assert!((th - 0.5 * tr).abs() < 1e-12 && (w - 1.0).abs() < 1e-12 && dw.abs() < 1e-12);
    let (th, w, dw) = c.angle(tr * (1.0 - 1e-9));
    assert!((th - 0.5 * tr).abs() < 1e-6 && (w - 1.0).abs() < 1e-6 && dw.abs() < 1e-6);
    let s0 = c.state(0.0);
    assert_eq!(
        (s0.x_m, s0.y_m, s0.vx_m_s, s0.vy_m_s),
        (0.16, 0.15, 0.0, 0.0)
    );
    assert!((c.duration_s() - (tr + 10.0 * 2.0 * std::f64::consts::PI)).abs() < 1e-9);
    let abrupt = CirclePath {
        start_up: StartUp::Abrupt,
        ..c
    };
    let s = abrupt.state(0.0);
    assert_eq!((s.x_m, s.y_m, s.vx_m_s), (0.16, 0.15, -0.0));
    assert!((s.vy_m_s - 0.01).abs() < 1e-15 && (s.ax_m_s2 + 0.01).abs() < 1e-15);
}
