//! The index-3 integrator: energy conservation, observed order of convergence, agreement of
//! the schemes, divergence and range errors.

use plant::{
    modal, simulator::SimOptions, CirclePath, LeadscrewState, MechanismSpec, Path, PlantError,
    Scheme, Simulator, StartUp,
};

/// Newmark average acceleration conserves E = ½u̇ᵀMu̇ + ½uᵀKu exactly for a linear undamped
/// system with fixed constraints (the constraint forces do no work: G Δu = 0). Free vibration
/// from a mix of the first three constrained modes, 10⁴ steps: relative drift < 1e-6.
#[test]
fn undamped_energy_is_conserved_over_1e4_steps() {
    for n in [1, 4] {
        let mut spec = MechanismSpec::paper_flexible(0.010, 297e3).with_elements_per_beam(n);
        spec.rayleigh_beta_s = 0.0;
        if let plant::SupportKind::Spring { beta_s_s, .. } = &mut spec.support.kind {
            *beta_s_s = 0.0;
        }
        let (x, y) = (0.12, 0.17);
        let modes = modal(&spec, x, y).unwrap();
        let f1 = modes.frequencies_hz[0];
        let dt = 1.0 / (30.0 * f1);
        let still = LeadscrewState::at_rest(x, y);
        let opts = SimOptions {
            scheme: Scheme::NewmarkAverageAcceleration,
            ..SimOptions::default()
        };
        let mut sim = Simulator::with_options(&spec, dt, &still, opts).unwrap();
        let u0 = (&modes.shapes[0] + &modes.shapes[1] * 0.5 + &modes.shapes[2] * 0.25) * 1e-6;
        let v0 = &modes.shapes[1] * (1e-6 * 2.0 * std::f64::consts::PI * modes.frequencies_hz[1]);
        sim.set_state(&u0, &v0).unwrap();
        let e0 = sim.output().strain_energy_j + sim.output().kinetic_energy_j;
        let mut worst: f64 = 0.0;
        for _ in 0..10_000 {
            let o = sim.step(&still).unwrap();
            worst = worst.max(((o.strain_energy_j + o.kinetic_energy_j) / e0 - 1.0).abs());
        }
        println!("N = {n}: E0 = {e0:.6e} J, max relative drift over 1e4 steps {worst:.3e}");
        assert!(worst < 1e-6);
        assert!(sim.output().strain_energy_j > 0.0);
    }
}

fn circle(speed: f64) -> CirclePath {
    circle_at(speed, 0.15)
}

fn circle_at(speed: f64, center_y_m: f64) -> CirclePath {
    CirclePath {
        center_x_m: 0.15,
        center_y_m,
        radius_m: 0.01,
        speed_m_s: speed,
        start_up: StartUp::Ramp,
        turns: 1.0,
    }
}

/// Head deformation (X, Y) at every multiple of `every_s` up to `t_end_s`.
fn trajectory(
    spec: &MechanismSpec,
    scheme: Scheme,
    dt: f64,
    t_end: f64,
    every: f64,
) -> Vec<[f64; 2]> {
    // centre 1.5 mm below the node at y = 150 mm: y_i crosses it at θ ≈ 8.6°, t ≈ 0.25 s
    let path = circle_at(0.05, 0.1485);
    let opts = SimOptions {
        scheme,
        ..SimOptions::default()
    };
    let mut sim = Simulator::with_options(spec, dt, &path.state(0.0), opts).unwrap();
    let n = (t_end / dt).round() as usize;
    let stride = (every / dt).round() as usize;
    let mut out = Vec::new();
    for k in 1..=n {
        let o = sim.step(&path.state(k as f64 * dt)).unwrap();
        if k % stride == 0 {
            out.push([o.head_deformation_x_m, o.head_deformation_y_m]);
        }
    }
    out
}

fn max_diff(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| (p[0] - q[0]).abs().max((p[1] - q[1]).abs()))
        .fold(0.0, f64::max)
}

/// Observed order log2(e(h)/e(h/2)) ≈ 2 for the head deformation along the ramped circle
/// (Ø5 mm rigid and flexible, 50 mm/s, lightly damped β = 1e-3 s so that the dynamics matter),
/// against a reference at h/32, for Newmark, HHT-α and generalised-α; also for a refined
/// model whose contact points switch elements during the run.
#[test]
fn observed_convergence_order_is_two() {
    let mut rigid = MechanismSpec::paper_rigid(0.005);
    rigid.rayleigh_beta_s = 1e-3;
    let mut flex = MechanismSpec::paper_flexible(0.005, 297e3);
    flex.rayleigh_beta_s = 1e-3;
    // N = 4: y_i crosses the node at 150 mm during the run (element switch in the rows).
    let mut refined = MechanismSpec::paper_rigid(0.005).with_elements_per_beam(4);
    refined.rayleigh_beta_s = 1e-3;
    let (t_end, every) = (0.32, 0.004);
    for (name, spec) in [
        ("rigid", rigid),
        ("flexible", flex),
        ("refined N = 4", refined),
    ] {
        for scheme in [
            Scheme::NewmarkAverageAcceleration,
            Scheme::Hht { alpha: -0.1 },
            Scheme::GeneralizedAlpha { rho_inf: 0.8 },
        ] {
            let h0 = 4e-4;
            let reference = trajectory(&spec, scheme, h0 / 32.0, t_end, every);
            let errs: Vec<f64> = [1.0, 2.0, 4.0]
                .iter()
                .map(|d| max_diff(&trajectory(&spec, scheme, h0 / d, t_end, every), &reference))
                .collect();
            let orders: Vec<f64> = errs.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
            println!("{name} {scheme:?}: errors {errs:?} m, observed orders {orders:.3?}");
            for p in orders {
                assert!((1.8..=2.3).contains(&p), "order {p}");
            }
        }
    }
}

/// Two step sizes agree: the suggested step and a quarter of it give the circle deviation
/// (max over the run, start-up included, and max after the first turn) within 1 %, for the
/// paper's rigid and flexible models and a refined one, abrupt and ramped starts, 10 and
/// 50 mm/s (suggested steps 25 ms and 15.6 ms).
#[test]
fn suggested_step_resolves_the_circle_to_one_percent() {
    for (spec, start_up, speed) in [
        (MechanismSpec::paper_rigid(0.010), StartUp::Ramp, 0.05),
        (MechanismSpec::paper_rigid(0.010), StartUp::Abrupt, 0.01),
        (MechanismSpec::paper_rigid(0.020), StartUp::Abrupt, 0.05),
        (
            MechanismSpec::paper_flexible(0.005, 29.7e3),
            StartUp::Abrupt,
            0.05,
        ),
        (
            MechanismSpec::paper_rigid(0.015).with_elements_per_beam(4),
            StartUp::Abrupt,
            0.05,
        ),
    ] {
        let mut c = plant::CircleSpec::paper(spec, speed);
        c.turns = 2.0;
        c.start_up = start_up;
        let coarse = plant::circle_experiment(&c).unwrap();
        c.dt_s = Some(coarse.dt_s / 4.0);
        let fine = plant::circle_experiment(&c).unwrap();
        let pairs = [
            (coarse.max_abs_deviation_m, fine.max_abs_deviation_m),
            (
                coarse.max_abs_deviation_after_first_turn_m,
                fine.max_abs_deviation_after_first_turn_m,
            ),
        ];
        for (a, b) in pairs {
            println!(
                "{start_up:?} N = {}: dt {:.3e} s: {a:.6e} m; dt/4: {b:.6e} m; rel {:.2e}",
                spec.elements_per_beam,
                coarse.dt_s,
                (a / b - 1.0).abs()
            );
            assert!((a / b - 1.0).abs() < 0.01);
        }
    }
}

/// A NaN input is reported as divergence with the time, never returned as output.
#[test]
fn nan_input_is_reported_as_divergence_with_time_and_state() {
    let spec = MechanismSpec::default();
    let mut sim = Simulator::new(&spec, 1e-3, &LeadscrewState::at_rest(0.15, 0.15)).unwrap();
    sim.step(&LeadscrewState::at_rest(0.15, 0.15)).unwrap();
    let bad = LeadscrewState {
        ax_m_s2: f64::NAN,
        ..LeadscrewState::at_rest(0.15, 0.15)
    };
    match sim.step(&bad) {
        Err(PlantError::Diverged { time_s, state, .. }) => {
            assert!((time_s - 2e-3).abs() < 1e-12);
            assert_eq!(state.len(), 11);
        }
        other => panic!("expected divergence, got {other:?}"),
    }
}

/// An absurd acceleration (deformation beyond the limit) is divergence too.
#[test]
fn huge_deformation_is_reported_as_divergence() {
    let spec = MechanismSpec::paper_rigid(0.005);
    let mut sim = Simulator::new(&spec, 1e-3, &LeadscrewState::at_rest(0.15, 0.15)).unwrap();
    let bad = LeadscrewState {
        ay_m_s2: 1e12,
        ..LeadscrewState::at_rest(0.15, 0.15)
    };
    assert!(matches!(sim.step(&bad), Err(PlantError::Diverged { .. })));
}

/// Leadscrew positions off the beams are a typed error.
#[test]
fn contact_point_off_the_beam_is_an_error() {
    let spec = MechanismSpec::default();
    let mut sim = Simulator::new(&spec, 1e-3, &LeadscrewState::at_rest(0.15, 0.15)).unwrap();
    let r = sim.step(&LeadscrewState::at_rest(0.31, 0.15));
    assert!(
        matches!(r, Err(PlantError::ContactOutOfRange { axis: "x", .. })),
        "{r:?}"
    );
    let r = sim.step(&LeadscrewState::at_rest(0.15, -0.01));
    assert!(
        matches!(r, Err(PlantError::ContactOutOfRange { axis: "y", .. })),
        "{r:?}"
    );
    assert!(Simulator::new(&spec, 0.0, &LeadscrewState::at_rest(0.1, 0.1)).is_err());
}

/// Leadscrew forces balance the inertia of what they drive in slow motion: the X nut pushes
/// the head (F_x ≈ m_h ẍ), the two Y nuts carry head and central beam (F_y1 + F_y2 ≈
/// (m_h + ρAL) ÿ), for both the rigid (support reactions) and flexible (multipliers) models.
#[test]
fn leadscrew_forces_balance_the_driven_inertia() {
    for spec in [
        MechanismSpec::paper_rigid(0.010).with_elements_per_beam(4),
        MechanismSpec::paper_flexible(0.010, 297e3),
    ] {
        let path = circle(0.01);
        let dt = 2e-3;
        let mut sim = Simulator::new(&spec, dt, &path.state(0.0)).unwrap();
        let t_end = path.duration_s();
        let n = (t_end / dt) as usize;
        let mc = spec.central.mass_per_length_kg_m() * spec.central.length_m;
        let mut worst: f64 = 0.0;
        for k in 1..=n {
            let s = path.state(k as f64 * dt);
            let o = sim.step(&s).unwrap();
            if k as f64 * dt > path.ramp_s() + 0.5 {
                let fx = spec.head.mass_kg * s.ax_m_s2;
                let fy = (spec.head.mass_kg + mc) * s.ay_m_s2;
                let scale = (spec.head.mass_kg + mc) * 0.01f64.powi(2) / 0.01;
                worst = worst
                    .max((o.leadscrew_force_x_n - fx).abs() / scale)
                    .max((o.leadscrew_force_y1_n + o.leadscrew_force_y2_n - fy).abs() / scale);
            }
        }
        println!("max relative force imbalance {worst:.2e}");
        assert!(worst < 1e-2);
    }
}

/// Samples pushed step by step along the straight-segment path (trapezoid profile, rest to
/// rest) across many element boundaries: the head ends at the last point and the deformation
/// settles back to zero after the move (the lag decays as e^(−t/β)), for the paper's flexible
/// model, a refined rigid one and a clamped anisotropic refined one.
#[test]
fn segment_path_moves_rest_to_rest() {
    let mut clamped = MechanismSpec::paper_rigid(0.008)
        .with_elements_per_beam(3)
        .with_support(plant::SupportSpec {
            kind: plant::SupportKind::Spring {
                k_x_n_per_m: 1e5,
                k_y_n_per_m: 1e6,
                beta_s_s: 0.05,
            },
            clamped: true,
        });
    clamped.rayleigh_alpha_per_s = 0.5;
    for spec in [
        MechanismSpec::paper_flexible(0.010, 297e3),
        MechanismSpec::paper_rigid(0.010).with_elements_per_beam(4),
        clamped,
    ] {
        let path = plant::SegmentPath::new(&[(0.05, 0.05), (0.2, 0.1), (0.1, 0.25)], 0.05, 0.5);
        let dt = 2e-3;
        let mut sim = Simulator::new(&spec, dt, &path.state(0.0)).unwrap();
        let n = ((path.duration_s() + 1.5) / dt) as usize;
        let mut peak: f64 = 0.0;
        for k in 1..=n {
            let o = sim.step(&path.state(k as f64 * dt)).unwrap();
            peak = peak.max(
                o.head_deformation_x_m
                    .abs()
                    .max(o.head_deformation_y_m.abs()),
            );
        }
        let o = sim.output();
        assert!((o.head_x_m - 0.1).abs() < 1e-9 && (o.head_y_m - 0.25).abs() < 1e-9);
        assert!(peak > 0.0);
        let (u, _) = sim.state();
        println!("peak {peak:.3e} m, residual {:.3e} m", u.amax());
        assert!(
            u.amax() < 1e-3 * peak,
            "residual {} vs peak {peak}",
            u.amax()
        );
    }
}

/// After divergence the error is sticky: later steps return it again instead of garbage.
#[test]
fn divergence_is_sticky() {
    let spec = MechanismSpec::default();
    let still = LeadscrewState::at_rest(0.15, 0.15);
    let mut sim = Simulator::new(&spec, 1e-3, &still).unwrap();
    let bad = LeadscrewState {
        ay_m_s2: f64::INFINITY,
        ..still
    };
    let t_first = match sim.step(&bad) {
        Err(PlantError::Diverged { time_s, .. }) => time_s,
        other => panic!("expected divergence, got {other:?}"),
    };
    // the state holds NaN, so compare the variant and its time, not the whole error
    match sim.step(&still) {
        Err(PlantError::Diverged { time_s, .. }) => assert_eq!(time_s, t_first),
        other => panic!("expected the same divergence, got {other:?}"),
    }
}
