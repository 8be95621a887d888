//! Natural frequencies against the closed forms of beam and bar theory, and the constrained
//! modal analysis of the mechanism.

use std::f64::consts::PI;

use nalgebra::DMatrix;
use plant::{
    element::beam_matrices, modal, modal::generalized_eigen, Material, MechanismSpec, Section,
};

const L: f64 = 0.3;

fn reduced(a: &DMatrix<f64>, keep: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(keep.len(), keep.len(), |i, j| a[(keep[i], keep[j])])
}

/// Pinned-pinned bending: ω_n = (nπ/L)² √(EI/ρA) (βL = nπ); N = 8 within 1 % on modes 1..3.
#[test]
fn pinned_pinned_bending_frequencies() {
    let n = 8;
    let sec = Section::round_bar(0.010);
    let (m, k) = beam_matrices(n, L, sec, Material::STEEL);
    // bending DOFs only (transverse and slope), transverse fixed at both ends
    let keep: Vec<usize> = (0..=n)
        .flat_map(|j| [3 * j + 1, 3 * j + 2])
        .filter(|&i| i != 1 && i != 3 * n + 1)
        .collect();
    let (w2, _) = generalized_eigen(&reduced(&k, &keep), &reduced(&m, &keep)).unwrap();
    let c = (210e9 * sec.second_moment_m4 / (7850.0 * sec.area_m2)).sqrt();
    for mode in 1..=3 {
        let exact = (mode as f64 * PI / L).powi(2) * c;
        let fe = w2[mode - 1].sqrt();
        println!(
            "mode {mode}: FE {fe:.3} rad/s, exact {exact:.3} rad/s, error {:.4} %",
            (fe / exact - 1.0) * 100.0
        );
        assert!((fe / exact - 1.0).abs() < 0.01);
    }
}

/// Free-fixed bar: ω_n = (2n − 1)π/(2L) √(E/ρ). N = 8 linear consistent-mass elements: mode 1
/// within 1 %; mode 2 within 2 % (the consistent-mass error grows as (kh)²/24, 1.4 % here).
#[test]
fn free_fixed_axial_frequencies() {
    let n = 8;
    let (m, k) = beam_matrices(n, L, Section::round_bar(0.010), Material::STEEL);
    let keep: Vec<usize> = (1..=n).map(|j| 3 * j).collect(); // node 0 axial fixed
    let (w2, _) = generalized_eigen(&reduced(&k, &keep), &reduced(&m, &keep)).unwrap();
    let c = (210e9f64 / 7850.0).sqrt();
    for mode in 1..=2 {
        let exact = (2.0 * mode as f64 - 1.0) * PI / (2.0 * L) * c;
        let fe = w2[mode - 1].sqrt();
        println!("axial mode {mode}: FE {fe:.2}, exact {exact:.2}");
        let tol = if mode == 1 { 0.01 } else { 0.02 };
        assert!((fe / exact - 1.0).abs() < tol);
    }
}

/// The constrained mechanism has n − m modes (n coordinates, m independent constraints),
/// all with positive frequency, M-orthonormal shapes that satisfy the constraints.
#[test]
fn mechanism_modes_live_on_the_constraint_null_space() {
    for (spec, n, m) in [
        (MechanismSpec::paper_rigid(0.010), 11, 7),
        (MechanismSpec::paper_flexible(0.010, 297e3), 21, 9),
    ] {
        let modes = modal(&spec, 0.15, 0.15).unwrap();
        assert_eq!(modes.frequencies_hz.len(), n - m);
        assert!(modes.frequencies_hz.iter().all(|&f| f > 0.0));
        let mech = plant::assembly::Mechanism::new(&spec).unwrap();
        let mut cons = plant::constraints::Constraints::new(&mech);
        cons.update(&mech, 0.15, 0.15);
        let g = cons.to_dense(n);
        for s in &modes.shapes {
            assert!((&g * s).amax() < 1e-9 * s.amax());
            assert!((s.dot(&(mech.mass() * s)) - 1.0).abs() < 1e-9);
        }
        println!("{n} coordinates: f = {:?} Hz", modes.frequencies_hz);
    }
}

/// Refining the mesh lowers the mechanism's frequencies (FE stiffness converges from above),
/// and the lowest converges: |f(16) − f(8)| < |f(2) − f(1)|.
#[test]
fn mechanism_fundamental_frequency_converges_with_mesh() {
    let f: Vec<f64> = [1, 2, 4, 8, 16]
        .iter()
        .map(|&n| {
            let spec = MechanismSpec::paper_rigid(0.010).with_elements_per_beam(n);
            modal(&spec, 0.15, 0.15).unwrap().frequencies_hz[0]
        })
        .collect();
    println!("fundamental vs N = 1, 2, 4, 8, 16: {f:?} Hz");
    for w in f.windows(2) {
        assert!(w[1] <= w[0] * (1.0 + 1e-9));
    }
    assert!((f[4] - f[3]).abs() < (f[1] - f[0]).abs());
}
