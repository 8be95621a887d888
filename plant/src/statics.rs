//! Static response of the constrained mechanism: compliances at the head and the quasi-static
//! circle deviation used to check the integrator.
//!
//! The static problem `K u + Gᵀλ = f`, `G u = 0` is solved on the null space of G
//! (u = T (TᵀKT)⁻¹ Tᵀ f); K alone is singular (the head and the central beam's axial motion
//! are held only by the constraints).

use std::f64::consts::PI;

use nalgebra::DVector;

use crate::{
    assembly::{Dof, Mechanism},
    constraints::Constraints,
    error::PlantError,
    linalg::null_space,
    spec::MechanismSpec,
};

/// Static deformation under load `f` with the contact points at (x_m, y_m).
pub fn static_response(
    mech: &Mechanism,
    x_m: f64,
    y_m: f64,
    f: &DVector<f64>,
) -> Result<DVector<f64>, PlantError> {
    let mut cons = Constraints::new(mech);
    cons.update(mech, x_m, y_m);
    let g = cons.to_dense(mech.n_dofs());
    let t = null_space(&g, 1e-10);
    let kr = t.transpose() * mech.stiffness() * &t;
    let z = kr
        .cholesky()
        .ok_or(PlantError::NotPositiveDefinite {
            what: "constrained stiffness",
        })?
        .solve(&(t.transpose() * f));
    Ok(&t * z)
}

/// Head compliance at (x_m, y_m): head (X, Y) deformation per unit force on the head along
/// X (column 0) and Y (column 1), m/N.
pub fn head_compliance(mech: &Mechanism, x_m: f64, y_m: f64) -> Result<[[f64; 2]; 2], PlantError> {
    let (ix, iy) = head_xy(mech);
    let mut out = [[0.0; 2]; 2];
    for (col, i) in [ix, iy].into_iter().enumerate() {
        let mut f = DVector::zeros(mech.n_dofs());
        f[i] = 1.0;
        let u = static_response(mech, x_m, y_m, &f)?;
        out[0][col] = u[ix];
        out[1][col] = u[iy];
    }
    Ok(out)
}

/// Head (X, Y) deformation per unit leadscrew acceleration ẍ_i (column 0) and ÿ_i (column 1),
/// m per m/s²: the static response to the full inertia load −M e a of the nominal motion (the
/// head's and, along Y, the central beam's own inertia).
pub fn head_acceleration_compliance(
    mech: &Mechanism,
    x_m: f64,
    y_m: f64,
) -> Result<[[f64; 2]; 2], PlantError> {
    let (ix, iy) = head_xy(mech);
    let mut out = [[0.0; 2]; 2];
    let mut f = DVector::zeros(mech.n_dofs());
    for (col, (ax, ay)) in [(1.0, 0.0), (0.0, 1.0)].into_iter().enumerate() {
        mech.inertia_load(ax, 0.0, ay, 0.0, &mut f);
        let u = static_response(mech, x_m, y_m, &f)?;
        out[0][col] = u[ix];
        out[1][col] = u[iy];
    }
    Ok(out)
}

fn head_xy(mech: &Mechanism) -> (usize, usize) {
    (
        mech.index(Dof::HeadX).expect("head X"),
        mech.index(Dof::HeadY).expect("head Y"),
    )
}

/// Quasi-static radial deviation (eq. 14, linearised) of a circle of radius `radius_m` centred
/// at (x0, y0) traversed at constant speed `speed_m_s`, as a function of the angle: the
/// structure follows the centripetal inertia load −M e a statically. Returns `samples` values
/// at θ = 2πk/samples.
pub fn quasi_static_circle_deviation(
    spec: &MechanismSpec,
    center_m: (f64, f64),
    radius_m: f64,
    speed_m_s: f64,
    samples: usize,
) -> Result<Vec<f64>, PlantError> {
    let mech = Mechanism::new(spec)?;
    let a = speed_m_s * speed_m_s / radius_m;
    (0..samples)
        .map(|k| {
            let th = 2.0 * PI * k as f64 / samples as f64;
            let (c, s) = (th.cos(), th.sin());
            let x = center_m.0 + radius_m * c;
            let y = center_m.1 + radius_m * s;
            let comp = head_acceleration_compliance(&mech, x, y)?;
            let (ax, ay) = (-a * c, -a * s);
            let dx = comp[0][0] * ax + comp[0][1] * ay;
            let dy = comp[1][0] * ax + comp[1][1] * ay;
            Ok(dx * c + dy * s)
        })
        .collect()
}
