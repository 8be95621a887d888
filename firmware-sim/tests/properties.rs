//! Property tests of the planner and step generator over random programs:
//! limits never exceeded, exit = next entry, rest before dwells and at the end,
//! net steps = round(target / step), stepped within half a step (+1 tick of motion) of the
//! plan, step intervals never below 1 / max step rate.

#![allow(clippy::needless_range_loop)] // per-axis loops over several arrays

mod common;

use common::{check_contract, nearest_step, run, Program};
use firmware_sim::{AccelerationMode, CornerModel, MachineConfig, PlannedBlock};
use proptest::prelude::*;

#[derive(Debug, Clone)]
enum Op {
    Move {
        x: f64,
        y: f64,
        z: f64,
        de: f64,
        feed: f64,
    },
    Dwell,
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        10 => (0.0..20.0f64, 0.0..20.0f64, 0.0..2.0f64, -1.0..2.0f64, 0.5..400.0f64)
            .prop_map(|(x, y, z, de, feed)| Op::Move { x, y, z, de, feed }),
        1 => Just(Op::Dwell),
    ]
}

fn config() -> impl Strategy<Value = MachineConfig> {
    (0..3usize, 100.0..5000.0f64, 0.001..0.1f64).prop_map(|(which, accel, jd)| {
        let mut c = match which {
            0 => MachineConfig::modern_cartesian(),
            1 => MachineConfig::fabathome_model1_accelerated(),
            _ => MachineConfig::fabathome_model1(),
        };
        c.print_accel_mm_s2 = accel;
        c.travel_accel_mm_s2 = accel;
        c.retract_accel_mm_s2 = accel;
        c.corner = CornerModel::JunctionDeviation { deviation_mm: jd };
        c
    })
}

fn check_limits(c: &MachineConfig, b: &PlannedBlock, step_rate_velocity: &[f64; 4]) {
    let p = &b.profile;
    let eps = 1e-9;
    assert!(
        p.entry_mm_s <= p.cruise_mm_s * (1.0 + eps) && p.exit_mm_s <= p.cruise_mm_s * (1.0 + eps)
    );
    for i in 0..4 {
        let u = b.unit[i].abs();
        let v = p.cruise_mm_s * u;
        assert!(
            v <= c.axes[i].max_velocity_mm_s * (1.0 + eps),
            "axis {i} velocity {v}"
        );
        assert!(
            v <= step_rate_velocity[i] * (1.0 + eps),
            "axis {i} step rate at {v} mm/s"
        );
        assert!(v / c.axes[i].step_mm <= c.axes[i].max_step_rate_hz * (1.0 + eps));
        if c.acceleration_mode == AccelerationMode::Trapezoid {
            assert!(
                p.accel_mm_s2 * u <= c.axes[i].max_accel_mm_s2 * (1.0 + eps),
                "axis {i} accel"
            );
        }
    }
    if c.acceleration_mode == AccelerationMode::Trapezoid {
        let two_ad = 2.0 * p.accel_mm_s2 * b.distance_mm;
        let (v0, v1) = (p.entry_mm_s.powi(2), p.exit_mm_s.powi(2));
        assert!(
            v1 <= v0 + two_ad + 1e-6 * (1.0 + two_ad),
            "exit unreachable"
        );
        assert!(
            v0 <= v1 + two_ad + 1e-6 * (1.0 + two_ad),
            "cannot slow down to exit"
        );
        assert!((p.distance_mm() - b.distance_mm).abs() <= 1e-9 * (1.0 + b.distance_mm));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn planner_and_steps_keep_their_contract(config in config(), ops in prop::collection::vec(op(), 1..40)) {
        let mut p = Program::new();
        let mut e = 0.0;
        // Dwell boundaries: indices of commands that are dwells.
        for o in &ops {
            match *o {
                Op::Move { x, y, z, de, feed } => {
                    e += de;
                    p.line([x, y, z, e], feed);
                }
                Op::Dwell => {
                    p.dwell(0.1);
                }
            }
        }
        let r = run(config, &p.commands);
        prop_assert!(r.error.is_none());
        let blocks = &r.sink.blocks;
        let fw: firmware_sim::Firmware = firmware_sim::Firmware::new(config);
        let srv = fw.step_rate_velocity_mm_s();
        for b in blocks {
            check_limits(&config, b, &srv);
        }
        if config.acceleration_mode == AccelerationMode::Trapezoid {
            for w in blocks.windows(2) {
                let dwell_between = r.sink.dwells.iter().any(|d| d.start_s >= w[0].start_s && d.start_s < w[1].start_s + 1e-12 && d.start_s + 1e-12 >= w[0].end_s());
                if dwell_between {
                    prop_assert_eq!(w[0].profile.exit_mm_s, 0.0);
                    prop_assert_eq!(w[1].profile.entry_mm_s, 0.0);
                } else {
                    prop_assert_eq!(w[0].profile.exit_mm_s, w[1].profile.entry_mm_s);
                }
                prop_assert!((w[0].end_s() - w[1].start_s).abs() < 1e-9 || dwell_between);
            }
            if let Some(first) = blocks.first() {
                prop_assert_eq!(first.profile.entry_mm_s, 0.0);
            }
            if let Some(last) = blocks.last() {
                prop_assert_eq!(last.profile.exit_mm_s, 0.0);
            }
        }
        let target = [p.pos.x_mm, p.pos.y_mm, p.pos.z_mm, p.pos.e_mm];
        for i in 0..4 {
            prop_assert_eq!(r.steps_per_axis_net[i], nearest_step(target[i], config.axes[i].step_mm), "axis {}", i);
        }
        check_contract(&config, blocks, &r.sink.steps);
    }
}
