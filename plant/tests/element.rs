//! Frame element matrices against the textbook closed forms and against Gauss quadrature of
//! the paper's integrals (eqs. 6 and 8 with the shape functions of eqs. 7 and 9).

use plant::{element::FrameElement, shape, Material, Section};

/// 5-point Gauss-Legendre on [0, l]: exact for polynomials up to degree 9 (ψiψj is degree 6).
fn gauss(l: f64, f: impl Fn(f64) -> f64) -> f64 {
    let x = [
        0.0,
        -0.538_469_310_105_683,
        0.538_469_310_105_683,
        -0.906_179_845_938_664,
        0.906_179_845_938_664,
    ];
    let w = [
        0.568_888_888_888_889,
        0.478_628_670_499_366,
        0.478_628_670_499_366,
        0.236_926_885_056_189,
        0.236_926_885_056_189,
    ];
    (0..5)
        .map(|i| 0.5 * l * w[i] * f(0.5 * l * (1.0 + x[i])))
        .sum()
}

fn element() -> FrameElement {
    FrameElement::new(0.3, Section::round_bar(0.010), Material::STEEL)
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-12 * scale
}

/// Closed forms (Przemieniecki): M_bend = ρAl/420·[156 22l 54 −13l; ...],
/// K_bend = EI/l³·[12 6l −12 6l; ...], M_ax = ρAl/6·[2 1; 1 2], K_ax = EA/l·[1 −1; −1 1].
#[test]
fn element_matrices_match_textbook_closed_forms() {
    let el = element();
    let (l, a, i) = (0.3, el.section.area_m2, el.section.second_moment_m4);
    let (e, rho) = (210e9, 7850.0);
    let mb = [
        [156.0, 22.0 * l, 54.0, -13.0 * l],
        [22.0 * l, 4.0 * l * l, 13.0 * l, -3.0 * l * l],
        [54.0, 13.0 * l, 156.0, -22.0 * l],
        [-13.0 * l, -3.0 * l * l, -22.0 * l, 4.0 * l * l],
    ];
    let kb = [
        [12.0, 6.0 * l, -12.0, 6.0 * l],
        [6.0 * l, 4.0 * l * l, -6.0 * l, 2.0 * l * l],
        [-12.0, -6.0 * l, 12.0, -6.0 * l],
        [6.0 * l, 2.0 * l * l, -6.0 * l, 4.0 * l * l],
    ];
    let (m, k) = (el.mass(), el.stiffness());
    let bend = [1, 2, 4, 5];
    let ms = rho * a * l;
    let ks = e * i / l.powi(3);
    for r in 0..4 {
        for c in 0..4 {
            assert!(close(m[(bend[r], bend[c])], ms / 420.0 * mb[r][c], ms));
            assert!(close(k[(bend[r], bend[c])], ks * kb[r][c], ks));
        }
    }
    let ax = [0, 3];
    for r in 0..2 {
        for c in 0..2 {
            let mref = ms / 6.0 * if r == c { 2.0 } else { 1.0 };
            let kref = e * a / l * if r == c { 1.0 } else { -1.0 };
            assert!(close(m[(ax[r], ax[c])], mref, ms));
            assert!(close(k[(ax[r], ax[c])], kref, e * a / l));
        }
        // axial and bending are uncoupled
        for c in bend {
            assert_eq!(m[(ax[r], c)], 0.0);
            assert_eq!(k[(ax[r], c)], 0.0);
        }
    }
    assert_eq!(m, m.transpose());
    assert_eq!(k, k.transpose());
}

/// m_ij = ∫ρA ψiψj, k_ij = ∫EI ψi''ψj'' (eq. 8) and ∫ρA φiφj, ∫EA φi'φj' (eq. 6).
#[test]
fn element_matrices_match_gauss_quadrature_of_eqs_6_and_8() {
    let el = element();
    let l = el.length_m;
    let (ra, ea, ei) = (
        el.material.density_kg_m3 * el.section.area_m2,
        el.material.youngs_modulus_pa * el.section.area_m2,
        el.material.youngs_modulus_pa * el.section.second_moment_m4,
    );
    let mb = el.bending_mass();
    let kb = el.bending_stiffness();
    for i in 0..4 {
        for j in 0..4 {
            let mq = gauss(l, |s| {
                ra * shape::hermite(s, l)[i] * shape::hermite(s, l)[j]
            });
            let kq = gauss(l, |s| {
                ei * shape::hermite_d2(s, l)[i] * shape::hermite_d2(s, l)[j]
            });
            assert!((mb[i][j] - mq).abs() < 1e-12 * ra * l, "m{i}{j}");
            assert!((kb[i][j] - kq).abs() < 1e-9 * ei / l.powi(3), "k{i}{j}");
        }
    }
    let ma = el.axial_mass();
    let ka = el.axial_stiffness();
    for i in 0..2 {
        for j in 0..2 {
            let mq = gauss(l, |s| ra * shape::axial(s, l)[i] * shape::axial(s, l)[j]);
            let kq = gauss(l, |s| {
                ea * shape::axial_d1(s, l)[i] * shape::axial_d1(s, l)[j]
            });
            assert!((ma[i][j] - mq).abs() < 1e-12 * ra * l);
            assert!((ka[i][j] - kq).abs() < 1e-9 * ea / l);
        }
    }
}

/// Shape function derivatives against central differences; nodal interpolation properties.
#[test]
fn shape_functions_derivatives_and_nodal_values() {
    let l = 0.3;
    let h = 1e-6;
    for k in 1..10 {
        let s = l * k as f64 / 10.0;
        let (p, m) = (shape::hermite(s + h, l), shape::hermite(s - h, l));
        let (dp, dm) = (shape::hermite_d1(s + h, l), shape::hermite_d1(s - h, l));
        for i in 0..4 {
            assert!(((p[i] - m[i]) / (2.0 * h) - shape::hermite_d1(s, l)[i]).abs() < 1e-7);
            assert!(((dp[i] - dm[i]) / (2.0 * h) - shape::hermite_d2(s, l)[i]).abs() < 1e-5);
        }
    }
    assert_eq!(shape::hermite(0.0, l), [1.0, 0.0, 0.0, 0.0]);
    let e = shape::hermite(l, l);
    assert!(e[2] == 1.0 && e[0].abs() < 1e-15 && e[1].abs() < 1e-15 && e[3].abs() < 1e-15);
    assert_eq!(shape::hermite_d1(0.0, l), [0.0, 1.0, 0.0, 0.0]);
}

/// Rigid-body motions store no strain energy: K·(translation) = K·(rotation) = 0.
#[test]
fn rigid_body_modes_are_in_the_stiffness_null_space() {
    let k = element().stiffness();
    let l = 0.3;
    let modes = [
        [1.0, 0.0, 0.0, 1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0, 0.0, l, 1.0],
    ];
    for m in modes {
        let v = nalgebra::SVector::<f64, 6>::from_row_slice(&m);
        assert!((k * v).amax() < 1e-6 * k.amax());
    }
}
