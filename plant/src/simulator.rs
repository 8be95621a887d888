//! Time-stepping simulator of the mechanism driven by leadscrew states, one fixed step at a time.
//!
//! Each call to [`Simulator::step`] takes the leadscrew state at the new time t + h (pushed by
//! the caller, from an analytic [`crate::input::Path`] or from an actuator model), updates the
//! moving constraint rows at (x_i, y_i), advances the integrator and reports the head's
//! deformation, absolute position, leadscrew forces and energies.

use nalgebra::DVector;

use crate::{
    assembly::{node_dof, Beam, Dof, Mechanism, NodeDof},
    constraints::{ConstraintKind, Constraints},
    error::PlantError,
    input::LeadscrewState,
    integrator::{ConstrainedAlpha, Scheme, StepFailure},
    spec::MechanismSpec,
};

/// Options of the simulator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimOptions {
    /// Integration scheme.
    pub scheme: Scheme,
    /// A deformation larger than this (or any non-finite value) is reported as divergence, m.
    pub divergence_limit_m: f64,
    /// Compute the strain and kinetic energies of every step (a few quadratic forms; a caller
    /// that needs only positions and forces turns it off, and the energies read NaN).
    pub energies: bool,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            scheme: Scheme::default(),
            divergence_limit_m: 0.05,
            energies: true,
        }
    }
}

/// What the simulator reports after each step. Positions in the machine frame: x from lateral
/// beam 1 along the central beam, y from node 1 of the lateral beams.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepOutput {
    /// Simulated time, s.
    pub time_s: f64,
    /// Head deformation along X (deviation from the nut's x_i), m.
    pub head_deformation_x_m: f64,
    /// Head deformation along Y (deviation from y_i), m.
    pub head_deformation_y_m: f64,
    /// Head rotation, rad (counter-clockwise).
    pub head_rotation_rad: f64,
    /// Absolute head position x_i + X deformation, m.
    pub head_x_m: f64,
    /// Absolute head position y_i + Y deformation, m.
    pub head_y_m: f64,
    /// Force of the X nut on the head along +X, N.
    pub leadscrew_force_x_n: f64,
    /// Force of the Y nut at end 1 (lateral beam 1) on the central beam along +Y, N.
    pub leadscrew_force_y1_n: f64,
    /// Force of the Y nut at end 2 on the central beam along +Y, N.
    pub leadscrew_force_y2_n: f64,
    /// Strain energy ½uᵀKu (beams and support springs), J (NaN if `SimOptions::energies` is off).
    pub strain_energy_j: f64,
    /// Kinetic energy of the absolute motion ½q̇ᵀMq̇, J (NaN if `SimOptions::energies` is off).
    pub kinetic_energy_j: f64,
}

/// Reaction at a DOF fixed by a rigid support: the row of M q̈ + C q̇ + K q in absolute motion.
#[derive(Debug, Clone)]
struct Reaction {
    rows: [DVector<f64>; 3],
    nominal: [f64; 4],
}

/// Where each Y-leadscrew force comes from.
#[derive(Debug, Clone)]
enum YForce {
    Multiplier(usize),
    Reaction(Box<Reaction>),
}

/// The mechanism integrated in time.
#[derive(Debug, Clone)]
pub struct Simulator {
    mech: Mechanism,
    cons: Constraints,
    integ: ConstrainedAlpha,
    opts: SimOptions,
    time_s: f64,
    input: LeadscrewState,
    f: DVector<f64>,
    head: [usize; 3],
    head_x_row: usize,
    y_force: [YForce; 2],
    kin: [f64; 3],
    output: StepOutput,
    failed: Option<PlantError>,
}

impl Simulator {
    /// A simulator of `spec` with time step `dt_s`, starting at rest (zero deformation and
    /// deformation rate) with the leadscrews in state `initial`, default options.
    pub fn new(
        spec: &MechanismSpec,
        dt_s: f64,
        initial: &LeadscrewState,
    ) -> Result<Self, PlantError> {
        Self::with_options(spec, dt_s, initial, SimOptions::default())
    }

    /// As [`Simulator::new`] with explicit options.
    pub fn with_options(
        spec: &MechanismSpec,
        dt_s: f64,
        initial: &LeadscrewState,
        opts: SimOptions,
    ) -> Result<Self, PlantError> {
        if !(dt_s > 0.0 && dt_s.is_finite()) {
            return Err(PlantError::InvalidParameter {
                name: "dt_s",
                value: dt_s,
                reason: "must be > 0",
            });
        }
        if !opts.scheme.is_valid() {
            return Err(PlantError::InvalidParameter {
                name: "scheme",
                value: f64::NAN,
                reason: "parameter out of the stable range",
            });
        }
        let mech = Mechanism::new(spec)?;
        let cons = Constraints::new(&mech);
        let integ = ConstrainedAlpha::new(
            mech.mass(),
            mech.damping(),
            mech.stiffness(),
            dt_s,
            opts.scheme,
        )
        .ok_or(PlantError::NotPositiveDefinite {
            what: "effective stiffness S",
        })?;
        let n = mech.n_dofs();
        let head = [Dof::HeadX, Dof::HeadY, Dof::HeadRotation]
            .map(|d| mech.index(d).expect("head DOFs are never fixed"));
        let kinds = cons.kinds();
        let head_x_row = kinds
            .iter()
            .position(|k| *k == ConstraintKind::HeadX)
            .expect("head X row");
        let n_el = spec.elements_per_beam;
        let y_force = [0usize, 1].map(|end| {
            if let Some(r) = kinds
                .iter()
                .position(|k| *k == ConstraintKind::YLeadscrew(end))
            {
                YForce::Multiplier(r)
            } else {
                let i = mech.full_index(Dof::Node(NodeDof {
                    beam: Beam::Central,
                    node: end * n_el,
                    dof: node_dof::TRANSVERSE,
                }));
                YForce::Reaction(Box::new(reaction(&mech, i)))
            }
        });
        let (mf, _, _) = mech.full_matrices();
        let (ex, ey) = mech.nominal_motion_full();
        let kin = [ex.dot(&(mf * ex)), ex.dot(&(mf * ey)), ey.dot(&(mf * ey))];
        let mut sim = Simulator {
            cons,
            integ,
            opts,
            time_s: 0.0,
            input: *initial,
            f: DVector::zeros(n),
            head,
            head_x_row,
            y_force,
            kin,
            output: StepOutput::default(),
            failed: None,
            mech,
        };
        let zero = DVector::zeros(n);
        sim.set_state(&zero, &zero)?;
        Ok(sim)
    }

    /// Replace the deformation state (u, u̇) at the current time and leadscrew state. `u`
    /// should satisfy the constraints G u = 0.
    ///
    /// Start-up acceleration. The initial acceleration is that of the structure's own forces,
    /// `M ü + Gᵀλ = −C u̇ − K u`, `G ü = 0` (zero from rest): the inertia load of the nominal
    /// motion is taken as switched on just after t = 0. Reason: with β = 0.1 s every beam mode
    /// is overdamped, and a load applied at t = 0 (the abrupt start) drives a boundary layer of
    /// duration ~m/(βk), microseconds, in the fast roots −βω² that no practical step resolves.
    /// Seeding the scheme with the instantaneous acceleration M⁻¹f of that layer leaves a
    /// spurious sawtooth in the fast modes decaying only as ρ∞ⁿ (measured: a start-up peak
    /// 5× too large at h = 10 ms for Ø20 mm, shrinking with h); starting from the structure's
    /// own acceleration removes it, and the deviation then agrees between h and h/4 to 1e-3.
    /// For free vibration (no load) the start is the exactly consistent one.
    pub fn set_state(&mut self, u: &DVector<f64>, v: &DVector<f64>) -> Result<(), PlantError> {
        let inp = self.input;
        self.check_range(&inp)?;
        self.cons.update(&self.mech, inp.x_m, inp.y_m);
        self.f.fill(0.0);
        self.failed = None;
        let t = self.time_s;
        self.integ
            .initialize(u, v, &self.f, self.cons.rows())
            .map_err(|_| PlantError::SingularConstraints { time_s: t })?;
        self.output = self.make_output();
        Ok(())
    }

    fn check_range(&self, inp: &LeadscrewState) -> Result<(), PlantError> {
        let spec = self.mech.spec();
        let lx = spec.central.length_m;
        let ly = spec.lateral_1.length_m.min(spec.lateral_2.length_m);
        let t = self.time_s;
        if !(0.0..=lx).contains(&inp.x_m) {
            return Err(PlantError::ContactOutOfRange {
                axis: "x",
                position_m: inp.x_m,
                length_m: lx,
                time_s: t,
            });
        }
        if !(0.0..=ly).contains(&inp.y_m) {
            return Err(PlantError::ContactOutOfRange {
                axis: "y",
                position_m: inp.y_m,
                length_m: ly,
                time_s: t,
            });
        }
        Ok(())
    }

    /// Advance by one time step to the leadscrew state `input` at the new time.
    ///
    /// A contact point off a beam is rejected before anything changes. Divergence and singular
    /// constraints leave the state unusable: the error is returned again on every later call
    /// (until [`Simulator::set_state`] restarts from a given state), so no garbage escapes.
    pub fn step(&mut self, input: &LeadscrewState) -> Result<StepOutput, PlantError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let r = self.advance(input);
        if let Err(e @ (PlantError::Diverged { .. } | PlantError::SingularConstraints { .. })) = &r
        {
            self.failed = Some(e.clone());
        }
        r
    }

    fn advance(&mut self, input: &LeadscrewState) -> Result<StepOutput, PlantError> {
        let t1 = self.time_s + self.integ.step_size();
        self.check_range(input).map_err(|e| match e {
            PlantError::ContactOutOfRange {
                axis,
                position_m,
                length_m,
                ..
            } => PlantError::ContactOutOfRange {
                axis,
                position_m,
                length_m,
                time_s: t1,
            },
            other => other,
        })?;
        self.cons.update(&self.mech, input.x_m, input.y_m);
        self.mech.inertia_load(
            input.ax_m_s2,
            input.vx_m_s,
            input.ay_m_s2,
            input.vy_m_s,
            &mut self.f,
        );
        self.integ.step(&self.f, self.cons.rows()).map_err(
            |StepFailure::SingularConstraints| PlantError::SingularConstraints { time_s: t1 },
        )?;
        self.time_s = t1;
        self.input = *input;
        let max_u = self.integ.u.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let max_v = self.integ.v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let finite = self
            .integ
            .u
            .iter()
            .chain(self.integ.v.iter())
            .all(|x| x.is_finite());
        if !finite || max_u > self.opts.divergence_limit_m {
            return Err(PlantError::Diverged {
                time_s: t1,
                max_abs_deformation_m: if finite { max_u } else { f64::NAN },
                max_abs_rate_m_s: if finite { max_v } else { f64::NAN },
                state: self.integ.u.iter().copied().collect(),
            });
        }
        self.output = self.make_output();
        Ok(self.output)
    }

    fn make_output(&mut self) -> StepOutput {
        let energies = self.opts.energies;
        let strain_energy_j = if energies {
            self.integ.strain_energy()
        } else {
            f64::NAN
        };
        let inp = self.input;
        let u = &self.integ.u;
        let v = &self.integ.v;
        let [ix, iy, ir] = self.head;
        let lam = &self.integ.lambda;
        let y_force = |yf: &YForce| match yf {
            YForce::Multiplier(r) => lam[*r],
            YForce::Reaction(re) => {
                re.rows[0].dot(&self.integ.udd)
                    + re.rows[1].dot(v)
                    + re.rows[2].dot(u)
                    + re.nominal[0] * inp.ax_m_s2
                    + re.nominal[1] * inp.ay_m_s2
                    + re.nominal[2] * inp.vx_m_s
                    + re.nominal[3] * inp.vy_m_s
            }
        };
        let fy1 = y_force(&self.y_force[0]);
        let fy2 = y_force(&self.y_force[1]);
        let (mex, _) = self.mech.load_x();
        let (mey, _) = self.mech.load_y();
        let (vx, vy) = (inp.vx_m_s, inp.vy_m_s);
        let kinetic = if energies {
            self.integ.deformation_kinetic_energy()
                + v.dot(mex) * vx
                + v.dot(mey) * vy
                + 0.5
                    * (self.kin[0] * vx * vx + 2.0 * self.kin[1] * vx * vy + self.kin[2] * vy * vy)
        } else {
            f64::NAN
        };
        StepOutput {
            time_s: self.time_s,
            head_deformation_x_m: u[ix],
            head_deformation_y_m: u[iy],
            head_rotation_rad: u[ir],
            head_x_m: inp.x_m + u[ix],
            head_y_m: inp.y_m + u[iy],
            leadscrew_force_x_n: lam.get(self.head_x_row).copied().unwrap_or(0.0),
            leadscrew_force_y1_n: fy1,
            leadscrew_force_y2_n: fy2,
            strain_energy_j,
            kinetic_energy_j: kinetic,
        }
    }

    /// The latest output.
    pub fn output(&self) -> StepOutput {
        self.output
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Time step, s.
    pub fn dt_s(&self) -> f64 {
        self.integ.step_size()
    }

    /// The assembled mechanism.
    pub fn mechanism(&self) -> &Mechanism {
        &self.mech
    }

    /// The constraint rows at the current contact points.
    pub fn constraints(&self) -> &Constraints {
        &self.cons
    }

    /// Lagrange multipliers at the current time, in the order of [`Constraints::kinds`], N (or
    /// N·m on rotation rows).
    pub fn constraint_forces(&self) -> &[f64] {
        &self.integ.lambda
    }

    /// Deformation u and its rate u̇ in model coordinates.
    pub fn state(&self) -> (&DVector<f64>, &DVector<f64>) {
        (&self.integ.u, &self.integ.v)
    }
}

fn reaction(mech: &Mechanism, i_full: usize) -> Reaction {
    let (mf, cf, kf) = mech.full_matrices();
    let free = mech.free_dofs();
    let row =
        |a: &nalgebra::DMatrix<f64>| DVector::from_fn(free.len(), |r, _| a[(i_full, free[r])]);
    let (ex, ey) = mech.nominal_motion_full();
    let dot = |a: &nalgebra::DMatrix<f64>, e: &DVector<f64>| a.row(i_full).transpose().dot(e);
    Reaction {
        rows: [row(mf), row(cf), row(kf)],
        nominal: [dot(mf, ex), dot(mf, ey), dot(cf, ex), dot(cf, ey)],
    }
}
