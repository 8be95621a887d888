//! The paper's two models (rigid support, 11 coordinates, eqs. 5, 10, 11; flexible support,
//! 21 coordinates, eqs. 12, 13) equal the general assembly with one element per beam, term by
//! term: mass, stiffness, damping, load of the prescribed motion, constraint rows.
//!
//! The paper's matrices are written here directly from eqs. 6, 8 (with eqs. 7, 9), 10, 12 in
//! the paper's own coordinates, independently of the library's element code, and compared with
//! the library's matrices mapped through `paper_coordinates` (a signed permutation).

use nalgebra::{DMatrix, DVector};
use plant::{
    assembly::Mechanism, constraints::Constraints, presets::paper_coordinates, MechanismSpec,
};

const L: f64 = 0.3;
const MH: f64 = 0.2;
const IH: f64 = 0.01;
const BETA: f64 = 0.1;

struct Beam {
    ra: f64,
    ea: f64,
    ei: f64,
}

fn beam(d: f64) -> Beam {
    let a = std::f64::consts::PI * d * d / 4.0;
    let i = std::f64::consts::PI * d.powi(4) / 64.0;
    Beam {
        ra: 7850.0 * a,
        ea: 210e9 * a,
        ei: 210e9 * i,
    }
}

/// Bending consistent mass and stiffness on (v1, θ1, v2, θ2), eq. 8.
fn bending(b: &Beam) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
    let c = b.ra * L / 420.0;
    let k = b.ei / L.powi(3);
    let m = [
        [156.0 * c, 22.0 * L * c, 54.0 * c, -13.0 * L * c],
        [
            22.0 * L * c,
            4.0 * L * L * c,
            13.0 * L * c,
            -3.0 * L * L * c,
        ],
        [54.0 * c, 13.0 * L * c, 156.0 * c, -22.0 * L * c],
        [
            -13.0 * L * c,
            -3.0 * L * L * c,
            -22.0 * L * c,
            4.0 * L * L * c,
        ],
    ];
    let kk = [
        [12.0 * k, 6.0 * L * k, -12.0 * k, 6.0 * L * k],
        [6.0 * L * k, 4.0 * L * L * k, -6.0 * L * k, 2.0 * L * L * k],
        [-12.0 * k, -6.0 * L * k, 12.0 * k, -6.0 * L * k],
        [6.0 * L * k, 2.0 * L * L * k, -6.0 * L * k, 4.0 * L * L * k],
    ];
    (m, kk)
}

/// Eq. 9 and its derivative, written out.
fn psi(s: f64) -> [f64; 4] {
    let r = s / L;
    [
        1.0 - 3.0 * r * r + 2.0 * r.powi(3),
        s - 2.0 * L * r * r + L * r.powi(3),
        3.0 * r * r - 2.0 * r.powi(3),
        -L * r * r + L * r.powi(3),
    ]
}
fn dpsi(s: f64) -> [f64; 4] {
    let r = s / L;
    [
        -6.0 * r / L + 6.0 * r * r / L,
        1.0 - 4.0 * r + 3.0 * r * r,
        6.0 * r / L - 6.0 * r * r / L,
        -2.0 * r + 3.0 * r * r,
    ]
}

/// Add `block` on the 1-based paper coordinates `q`, with optional signs.
fn add(a: &mut DMatrix<f64>, q: &[usize], sign: &[f64], block: &[&[f64]]) {
    for (i, &qi) in q.iter().enumerate() {
        for (j, &qj) in q.iter().enumerate() {
            a[(qi - 1, qj - 1)] += sign[i] * sign[j] * block[i][j];
        }
    }
}

/// Library matrices and vectors mapped to paper coordinates: A_p[k][l] = s_k s_l A[i_k][i_l].
fn to_paper(mech: &Mechanism) -> (Vec<usize>, Vec<f64>) {
    let pc = paper_coordinates(mech).expect("paper model");
    assert_eq!(
        pc.len(),
        mech.n_dofs(),
        "every model coordinate is a paper coordinate"
    );
    (
        pc.iter().map(|c| c.index).collect(),
        pc.iter().map(|c| c.sign).collect(),
    )
}

fn mat_p(a: &DMatrix<f64>, idx: &[usize], s: &[f64]) -> DMatrix<f64> {
    DMatrix::from_fn(idx.len(), idx.len(), |i, j| {
        s[i] * s[j] * a[(idx[i], idx[j])]
    })
}
fn vec_p(v: &DVector<f64>, idx: &[usize], s: &[f64]) -> DVector<f64> {
    DVector::from_fn(idx.len(), |i, _| s[i] * v[idx[i]])
}

fn assert_mat_eq(a: &DMatrix<f64>, b: &DMatrix<f64>, what: &str) {
    let scale = b.amax();
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            assert!(
                (a[(i, j)] - b[(i, j)]).abs() <= 1e-12 * scale,
                "{what}[q{}, q{}]: library {} vs paper {}",
                i + 1,
                j + 1,
                a[(i, j)],
                b[(i, j)]
            );
        }
    }
}

/// Library constraint rows (paper coordinates) equal the paper's rows up to order and sign.
fn assert_rows_eq(g_lib: &DMatrix<f64>, g_paper: &DMatrix<f64>) {
    assert_eq!(g_lib.nrows(), g_paper.nrows());
    for r in 0..g_paper.nrows() {
        let pr = g_paper.row(r);
        let found = (0..g_lib.nrows()).any(|k| {
            let lr = g_lib.row(k);
            (lr - pr).amax() < 1e-12 || (lr + pr).amax() < 1e-12
        });
        assert!(
            found,
            "paper row g{} not among the library's rows:\n{g_lib}\n{pr}",
            r + 1
        );
    }
}

fn library_rows(mech: &Mechanism, x: f64, y: f64, idx: &[usize], s: &[f64]) -> DMatrix<f64> {
    let mut c = Constraints::new(mech);
    c.update(mech, x, y);
    let g = c.to_dense(mech.n_dofs());
    DMatrix::from_fn(g.nrows(), idx.len(), |r, k| s[k] * g[(r, idx[k])])
}

/// Rigid support, Fig. 2: q1..q4 lateral slopes, q5/q7 central slopes, q6/q8 central axial,
/// q9..q11 head; rows g1..g7 of eq. 11 with the sign slips of g6/g7 corrected (q10, q11
/// enter with −1) and y_i, x_i dropped (deformation coordinates).
#[test]
fn rigid_preset_equals_paper_eqs_5_10_11() {
    for d in [0.005, 0.010, 0.020] {
        let mech = Mechanism::new(&MechanismSpec::paper_rigid(d)).unwrap();
        assert_eq!(mech.n_dofs(), 11);
        let (idx, s) = to_paper(&mech);
        let b = beam(d);
        let (mb, kb) = bending(&b);
        let slope_m: [&[f64]; 2] = [&[mb[1][1], mb[1][3]], &[mb[3][1], mb[3][3]]];
        let slope_k: [&[f64]; 2] = [&[kb[1][1], kb[1][3]], &[kb[3][1], kb[3][3]]];
        let ax_m: [&[f64]; 2] = [
            &[b.ra * L / 3.0, b.ra * L / 6.0],
            &[b.ra * L / 6.0, b.ra * L / 3.0],
        ];
        let ax_k: [&[f64]; 2] = [&[b.ea / L, -b.ea / L], &[-b.ea / L, b.ea / L]];
        let mut m = DMatrix::zeros(11, 11);
        let mut k = DMatrix::zeros(11, 11);
        let one = [1.0, 1.0];
        for q in [[1, 2], [3, 4], [5, 7]] {
            add(&mut m, &q, &one, &slope_m);
            add(&mut k, &q, &one, &slope_k);
        }
        add(&mut m, &[6, 8], &one, &ax_m);
        add(&mut k, &[6, 8], &one, &ax_k);
        m[(8, 8)] = MH;
        m[(9, 9)] = MH;
        m[(10, 10)] = IH;
        let c = &k * BETA;
        assert_mat_eq(&mat_p(mech.mass(), &idx, &s), &m, "M");
        assert_mat_eq(&mat_p(mech.stiffness(), &idx, &s), &k, "K");
        assert_mat_eq(&mat_p(mech.damping(), &idx, &s), &c, "C");

        // Prescribed motion: the central beam's transverse nodes move with y_i, coupling into
        // q5, q7 through the consistent mass (rows θ1, θ2: (22L + 13L), (−13L − 22L) × ρAL/420);
        // the head's X and Y (eq. 10) carry m_h ẍ_i, m_h ÿ_i.
        let (ax, ay) = (0.7, -1.3);
        let mut f = DVector::zeros(11);
        mech.inertia_load(ax, 0.2, ay, 0.4, &mut f);
        let fp = vec_p(&f, &idx, &s);
        let mut fref = DVector::zeros(11);
        fref[4] = -(mb[1][0] + mb[1][2]) * ay;
        fref[6] = -(mb[3][0] + mb[3][2]) * ay;
        fref[8] = -MH * ax;
        fref[9] = -MH * ay;
        assert!((&fp - &fref).amax() < 1e-14, "{fp} vs {fref}");

        for (x, y) in [(0.15, 0.15), (0.04, 0.27), (0.3, 0.0)] {
            let (py, dy, px, dx) = (psi(y), dpsi(y), psi(x), dpsi(x));
            let mut g = DMatrix::zeros(7, 11);
            let mut set = |r: usize, terms: &[(usize, f64)]| {
                for &(q, v) in terms {
                    g[(r, q - 1)] += v;
                }
            };
            set(0, &[(6, -1.0), (1, py[1]), (2, py[3])]);
            set(1, &[(5, 1.0), (1, dy[1]), (2, dy[3])]);
            set(2, &[(8, -1.0), (3, py[1]), (4, py[3])]);
            set(3, &[(7, 1.0), (3, dy[1]), (4, dy[3])]);
            set(4, &[(9, -1.0), (6, 1.0)]);
            set(5, &[(10, -1.0), (5, px[1]), (7, px[3])]);
            set(6, &[(11, -1.0), (5, dx[1]), (7, dx[3])]);
            assert_rows_eq(&library_rows(&mech, x, y, &idx, &s), &g);
        }
    }
}

/// Flexible support, Fig. 3: all six nodal DOFs of the lateral beams with K_s and β_s K_s on
/// the eight end translations (eq. 12), central beam rotations measured clockwise (eq. 13's
/// −ψ2, −ψ4 in g7, g8: S = diag(1, −1, 1, −1) on the central bending block), rows g1..g9.
#[test]
fn flexible_preset_equals_paper_eqs_12_13() {
    for (d, ks) in [(0.005, 297e3), (0.010, 29.7e3), (0.015, 2970e3)] {
        let mech = Mechanism::new(&MechanismSpec::paper_flexible(d, ks)).unwrap();
        assert_eq!(mech.n_dofs(), 21);
        let (idx, s) = to_paper(&mech);
        let b = beam(d);
        let (mb, kb) = bending(&b);
        let rows = |a: &[[f64; 4]; 4]| -> Vec<Vec<f64>> { a.iter().map(|r| r.to_vec()).collect() };
        let (mbv, kbv) = (rows(&mb), rows(&kb));
        let mref: Vec<&[f64]> = mbv.iter().map(|r| r.as_slice()).collect();
        let kref: Vec<&[f64]> = kbv.iter().map(|r| r.as_slice()).collect();
        let ax_m: [&[f64]; 2] = [
            &[b.ra * L / 3.0, b.ra * L / 6.0],
            &[b.ra * L / 6.0, b.ra * L / 3.0],
        ];
        let ax_k: [&[f64]; 2] = [&[b.ea / L, -b.ea / L], &[-b.ea / L, b.ea / L]];
        let mut m = DMatrix::zeros(21, 21);
        let mut kbeam = DMatrix::zeros(21, 21);
        let one4 = [1.0; 4];
        let cw = [1.0, -1.0, 1.0, -1.0];
        // lateral 1: q1 axial, q2 transverse, q3 slope (node 1), q4..q6 (node 2); lateral 2 +6
        for o in [0, 6] {
            add(&mut m, &[o + 2, o + 3, o + 5, o + 6], &one4, &mref);
            add(&mut kbeam, &[o + 2, o + 3, o + 5, o + 6], &one4, &kref);
            add(&mut m, &[o + 1, o + 4], &[1.0, 1.0], &ax_m);
            add(&mut kbeam, &[o + 1, o + 4], &[1.0, 1.0], &ax_k);
        }
        // central: q13 transverse, q14 axial, q15 rotation (clockwise), q16..q18
        add(&mut m, &[13, 15, 16, 18], &cw, &mref);
        add(&mut kbeam, &[13, 15, 16, 18], &cw, &kref);
        add(&mut m, &[14, 17], &[1.0, 1.0], &ax_m);
        add(&mut kbeam, &[14, 17], &[1.0, 1.0], &ax_k);
        m[(18, 18)] = MH; // q19 head Y
        m[(19, 19)] = MH; // q20 head X
        m[(20, 20)] = IH;
        let mut k_s = DMatrix::zeros(21, 21);
        for q in [1, 2, 4, 5, 7, 8, 10, 11] {
            k_s[(q - 1, q - 1)] = ks;
        }
        let k = &kbeam + &k_s;
        let c = &kbeam * BETA + &k_s * 0.1;
        assert_mat_eq(&mat_p(mech.mass(), &idx, &s), &m, "M");
        assert_mat_eq(&mat_p(mech.stiffness(), &idx, &s), &k, "K");
        assert_mat_eq(&mat_p(mech.damping(), &idx, &s), &c, "C");

        // Prescribed motion: q13, q16 (eq. 13 g5, g6: + y_i) and the head's q19 move with y_i,
        // q20 with x_i (g9).
        let (ax, ay) = (0.7, -1.3);
        let mut ex = DVector::zeros(21);
        let mut ey = DVector::zeros(21);
        ex[19] = 1.0;
        for q in [13, 16, 19] {
            ey[q - 1] = 1.0;
        }
        let fref = -(&m * &ex) * ax - (&m * &ey) * ay - (&c * &ex) * 0.2 - (&c * &ey) * 0.4;
        let mut f = DVector::zeros(21);
        mech.inertia_load(ax, 0.2, ay, 0.4, &mut f);
        assert!((vec_p(&f, &idx, &s) - &fref).amax() < 1e-12 * fref.amax());

        for (x, y) in [(0.15, 0.15), (0.04, 0.27), (0.3, 0.0)] {
            let (py, dy, px, dx) = (psi(y), dpsi(y), psi(x), dpsi(x));
            let mut g = DMatrix::zeros(9, 21);
            let mut set = |r: usize, terms: &[(usize, f64)]| {
                for &(q, v) in terms {
                    g[(r, q - 1)] += v;
                }
            };
            set(
                0,
                &[(14, -1.0), (2, py[0]), (3, py[1]), (5, py[2]), (6, py[3])],
            );
            set(
                1,
                &[(15, -1.0), (2, dy[0]), (3, dy[1]), (5, dy[2]), (6, dy[3])],
            );
            set(
                2,
                &[(17, -1.0), (8, py[0]), (9, py[1]), (11, py[2]), (12, py[3])],
            );
            set(
                3,
                &[(18, -1.0), (8, dy[0]), (9, dy[1]), (11, dy[2]), (12, dy[3])],
            );
            set(4, &[(13, -1.0), (1, 1.0)]);
            set(5, &[(16, -1.0), (7, 1.0)]);
            set(
                6,
                &[
                    (19, -1.0),
                    (13, px[0]),
                    (15, -px[1]),
                    (16, px[2]),
                    (18, -px[3]),
                ],
            );
            set(
                7,
                &[
                    (21, -1.0),
                    (13, dx[0]),
                    (15, -dx[1]),
                    (16, dx[2]),
                    (18, -dx[3]),
                ],
            );
            set(8, &[(20, -1.0), (14, 1.0)]);
            assert_rows_eq(&library_rows(&mech, x, y, &idx, &s), &g);
        }
    }
}

/// The refined assembly is not a paper model and has no paper coordinates.
#[test]
fn refined_model_has_no_paper_coordinates() {
    let mech = Mechanism::new(&MechanismSpec::paper_rigid(0.01).with_elements_per_beam(2)).unwrap();
    assert!(paper_coordinates(&mech).is_none());
}
