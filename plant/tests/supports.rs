//! Support variants against closed forms: spring supports add their compliance in series,
//! clamping stiffens, and a very stiff spring tends to the rigid support.

use plant::{
    assembly::Mechanism, statics::head_compliance, MechanismSpec, SupportKind, SupportSpec,
};

fn compliance(spec: &MechanismSpec) -> [[f64; 2]; 2] {
    head_compliance(&Mechanism::new(spec).unwrap(), 0.15, 0.15).unwrap()
}

fn springs(k_x: f64, k_y: f64) -> SupportSpec {
    SupportSpec {
        kind: SupportKind::Spring {
            k_x_n_per_m: k_x,
            k_y_n_per_m: k_y,
            beta_s_s: 0.1,
        },
        clamped: false,
    }
}

/// Head X force P at the centre: the X leadscrew loads central end 1, the stiff central bar
/// shares it equally between the lateral beams (P/2 each at mid-span), and each lateral beam's
/// two end springs carry P/4, translating it by P/(4 k_x). So c_xx = c_xx(rigid) + 1/(4 k_x).
/// Along Y the soft X springs also let each lateral beam rotate rigidly under the central
/// beam's end moment, so c_yy can only grow.
#[test]
fn anisotropic_springs_add_quarter_compliance_along_x() {
    for n in [1, 4] {
        let rigid = compliance(&MechanismSpec::paper_rigid(0.010).with_elements_per_beam(n));
        for k_x in [3e4, 3e5, 3e6] {
            let spec = MechanismSpec::paper_rigid(0.010)
                .with_elements_per_beam(n)
                .with_support(springs(k_x, 1e13));
            let c = compliance(&spec);
            let expect = rigid[0][0] + 1.0 / (4.0 * k_x);
            println!(
                "N = {n}, k_x = {k_x:.0e}: c_xx {:.6e} vs {expect:.6e}",
                c[0][0]
            );
            assert!((c[0][0] / expect - 1.0).abs() < 1e-4);
            assert!(c[1][1] > rigid[1][1]);
        }
    }
}

/// Very stiff isotropic springs reproduce the rigid support.
#[test]
fn stiff_springs_tend_to_rigid_support() {
    let rigid = compliance(&MechanismSpec::paper_rigid(0.010).with_elements_per_beam(2));
    let stiff = compliance(&MechanismSpec::paper_flexible(0.010, 1e13).with_elements_per_beam(2));
    for i in 0..2 {
        assert!((stiff[i][i] / rigid[i][i] - 1.0).abs() < 1e-5);
    }
}

/// Clamping the lateral ends (rotations fixed) stiffens the head in both directions. Head X at
/// the centre: lateral 1 (stiffness k_l) takes the X leadscrew's force directly, lateral 2
/// through the central bar (EA/L) in series: c_xx = 1/(k_l + 1/(1/k_l + L/EA)), with
/// k_l = 48EI/L³ pinned, 192EI/L³ clamped (exact with a node at mid-span).
#[test]
fn clamped_supports_stiffen_and_match_clamped_beam() {
    let pinned = compliance(&MechanismSpec::paper_rigid(0.010).with_elements_per_beam(2));
    let mut spec = MechanismSpec::paper_rigid(0.010).with_elements_per_beam(2);
    spec.support.clamped = true;
    let clamped = compliance(&spec);
    assert!(clamped[0][0] < pinned[0][0] && clamped[1][1] < pinned[1][1]);
    let sec = plant::Section::round_bar(0.010);
    let ei = 210e9 * sec.second_moment_m4;
    let l = 0.3f64;
    let k_a = 210e9 * sec.area_m2 / l;
    let closed = |k_l: f64| 1.0 / (k_l + 1.0 / (1.0 / k_l + 1.0 / k_a));
    let (c_pinned, c_clamped) = (
        closed(48.0 * ei / l.powi(3)),
        closed(192.0 * ei / l.powi(3)),
    );
    println!(
        "c_xx pinned {:.6e} (closed {c_pinned:.6e}), clamped {:.6e} (closed {c_clamped:.6e})",
        pinned[0][0], clamped[0][0]
    );
    assert!((pinned[0][0] / c_pinned - 1.0).abs() < 1e-4);
    assert!((clamped[0][0] / c_clamped - 1.0).abs() < 1e-4);
}
