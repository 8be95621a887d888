//! Static deflections of single beams against the closed forms of beam theory.

use nalgebra::{DMatrix, DVector};
use plant::{element::beam_matrices, element::FrameElement, Material, Section};

const L: f64 = 0.3;

fn ei() -> f64 {
    210e9 * Section::round_bar(0.010).second_moment_m4
}

/// Solve K u = f with the listed DOFs fixed (zero).
fn solve_fixed(k: &DMatrix<f64>, f: &DVector<f64>, fixed: &[usize]) -> DVector<f64> {
    let free: Vec<usize> = (0..k.nrows()).filter(|i| !fixed.contains(i)).collect();
    let kr = DMatrix::from_fn(free.len(), free.len(), |i, j| k[(free[i], free[j])]);
    let fr = DVector::from_fn(free.len(), |i, _| f[free[i]]);
    let ur = kr.cholesky().expect("SPD").solve(&fr);
    let mut u = DVector::zeros(k.nrows());
    for (r, &i) in free.iter().enumerate() {
        u[i] = ur[r];
    }
    u
}

/// Pinned-pinned beam, mid-span load P: w = PL³/48EI (Hermite elements are nodally exact, so
/// the result is exact whenever a node sits at mid-span; required within 0.5 % for N ≥ 8).
#[test]
fn pinned_pinned_midspan_load_gives_pl3_over_48ei() {
    let p = 1.0;
    let exact = p * L.powi(3) / (48.0 * ei());
    for n in [8, 16] {
        let (_, k) = beam_matrices(n, L, Section::round_bar(0.010), Material::STEEL);
        let mut f = DVector::zeros(k.nrows());
        let mid = n / 2;
        f[3 * mid + 1] = p;
        // pinned: transverse at both ends; axial fixed at node 0 (removes the axial rigid mode)
        let fixed = [1, 3 * n + 1, 0];
        let u = solve_fixed(&k, &f, &fixed);
        let w = u[3 * mid + 1];
        println!(
            "N = {n}: w = {w:.6e} m, PL³/48EI = {exact:.6e} m, ratio {:.6}",
            w / exact
        );
        assert!((w / exact - 1.0).abs() < 0.005);
    }
}

/// One element with only its end slopes free (the paper's lateral and central beams with
/// rigid supports), load P at mid-span through ψ2(L/2) = L/8, ψ4(L/2) = −L/8:
/// w = PL³/64EI exactly, against the exact PL³/48EI (the paper's single element is 25 % stiff).
#[test]
fn slope_only_single_element_gives_exactly_pl3_over_64ei() {
    let p = 1.0;
    let el = FrameElement::new(L, Section::round_bar(0.010), Material::STEEL);
    let kb = el.bending_stiffness();
    let k = nalgebra::Matrix2::new(kb[1][1], kb[1][3], kb[3][1], kb[3][3]);
    let psi = plant::shape::hermite(L / 2.0, L);
    let f = nalgebra::Vector2::new(p * psi[1], p * psi[3]);
    let th = k.lu().solve(&f).expect("regular");
    let w = psi[1] * th[0] + psi[3] * th[1];
    let exact64 = p * L.powi(3) / (64.0 * ei());
    println!("slope-only element: w = {w:.9e}, PL³/64EI = {exact64:.9e}");
    assert!((w / exact64 - 1.0).abs() < 1e-12);
}

/// Cantilever, tip load P: w = PL³/3EI, tip slope PL²/2EI (exact for Hermite elements).
#[test]
fn cantilever_tip_load_gives_pl3_over_3ei() {
    let p = 1.0;
    for n in [1, 4] {
        let (_, k) = beam_matrices(n, L, Section::round_bar(0.010), Material::STEEL);
        let mut f = DVector::zeros(k.nrows());
        f[3 * n + 1] = p;
        let u = solve_fixed(&k, &f, &[0, 1, 2]);
        let w = u[3 * n + 1];
        let exact = p * L.powi(3) / (3.0 * ei());
        assert!((w / exact - 1.0).abs() < 1e-9, "N = {n}: {w} vs {exact}");
        let slope = u[3 * n + 2];
        assert!((slope / (p * L * L / (2.0 * ei())) - 1.0).abs() < 1e-9);
    }
}

/// Axial bar fixed at one end, load P at the other: δ = PL/EA.
#[test]
fn axial_bar_gives_pl_over_ea() {
    let (_, k) = beam_matrices(4, L, Section::round_bar(0.010), Material::STEEL);
    let mut f = DVector::zeros(k.nrows());
    f[12] = 1.0;
    let u = solve_fixed(&k, &f, &[0, 1, 2]);
    let ea = 210e9 * Section::round_bar(0.010).area_m2;
    assert!((u[12] / (L / ea) - 1.0).abs() < 1e-9);
}
