//! The circle and rectangle programs of `examples/gcode/`, built as commands, checked against
//! hand calculations of duration, step counts and corner speeds.

mod common;

use common::{axis_steps, check_contract, nearest_step, run, Program};
use core::f64::consts::PI;
use firmware_sim::{Axis, MachineConfig};

/// Ø20 mm circle at (150, 150), 10 full turns G2 at 10 mm/s on the Fab@home (constant speed).
///
/// Hand calculation: chord angle φ = 2·sqrt(2·0.002 / 10) = 0.04 rad → n = ceil(2π/0.04) = 158
/// chords per turn, each 2·10·sin(π/158) mm long; one turn takes 158·20·sin(π/158)/10 s.
/// Steps (0.150 mm): x spans 140 … 160 → steps 933 … 1067 (the vertex at θ = π exists since
/// n is even); y spans 140.002 … 159.998 (vertices nearest ±π/2) → 933 … 1067. Each turn
/// moves each axis 2·134 = 268 steps. The approach from (0, 0) to (160, 150) takes
/// hypot(160, 150)/10 s and 1067 X, 1000 Y steps.
#[test]
fn circle_ten_turns_matches_hand_calculation() {
    let mut p = Program::new();
    p.xy(160.0, 150.0, 10.0);
    for _ in 0..10 {
        p.arc([160.0, 150.0, 0.0, 0.0], [150.0, 150.0], -2.0 * PI, 10.0);
    }
    let config = MachineConfig::fabathome_model1();
    let r = run(config, &p.commands);
    assert!(r.error.is_none());
    assert_eq!(r.stats.arcs, 10);
    assert_eq!(r.stats.chords, 1580);
    assert_eq!(r.stats.blocks, 1581);
    assert_eq!(r.stats.clamped_blocks, 0);
    let approach_s = 160f64.hypot(150.0) / 10.0;
    let turn_s = 158.0 * 20.0 * (PI / 158.0).sin() / 10.0;
    let expected = approach_s + 10.0 * turn_s;
    assert!(
        (r.stats.print_time_s - expected).abs() < 1e-9,
        "{} vs {expected}",
        r.stats.print_time_s
    );
    assert_eq!(axis_steps(&r.sink.steps, Axis::X), 1067 + 10 * 268);
    assert_eq!(axis_steps(&r.sink.steps, Axis::Y), 1000 + 10 * 268);
    assert_eq!(r.steps_per_axis_net, [1067, 1000, 0, 0]);
    // Constant speed: every chord at 10 mm/s, no axis above its 10 mm/s.
    for b in &r.sink.blocks[1..] {
        assert!((b.profile.cruise_mm_s - 10.0).abs() < 1e-12);
    }
    check_contract(&config, &r.sink.blocks, &r.sink.steps);
    // Last step no later than the end of the plan (rounded to the tick).
    let end_tick = (expected * 1e6).round() as u64;
    assert!(r.sink.steps.last().unwrap().tick.0 <= end_tick);
}

/// The same circle as a 72-chord polygon (circle-chords.gcode): 72 blocks of
/// 20·sin(π/72) mm per turn.
#[test]
fn circle_as_72_chords() {
    let mut p = Program::new();
    p.xy(160.0, 150.0, 10.0);
    for k in 1..=72 {
        let th = -2.0 * PI * k as f64 / 72.0;
        let (x, y) = if k == 72 {
            (160.0, 150.0)
        } else {
            (150.0 + 10.0 * th.cos(), 150.0 + 10.0 * th.sin())
        };
        p.xy(x, y, 10.0);
    }
    let config = MachineConfig::fabathome_model1();
    let r = run(config, &p.commands);
    assert_eq!(r.stats.blocks, 73);
    let expected = 160f64.hypot(150.0) / 10.0 + 72.0 * 20.0 * (PI / 72.0).sin() / 10.0;
    assert!((r.stats.print_time_s - expected).abs() < 1e-9);
    // 72 is divisible by 4: vertices at 0, ±π/2, π, so both axes span 933 … 1067 exactly.
    assert_eq!(axis_steps(&r.sink.steps, Axis::X), 1067 + 268);
    assert_eq!(axis_steps(&r.sink.steps, Axis::Y), 1000 + 268);
    check_contract(&config, &r.sink.blocks, &r.sink.steps);
}

fn rectangle() -> Program {
    // From the origin to (100, 100), stop (G4 P0), then 3 loops of 40 × 20 mm at 10 mm/s.
    let mut p = Program::new();
    p.xy(100.0, 100.0, 10.0).dwell(0.0);
    for _ in 0..3 {
        p.xy(140.0, 100.0, 10.0)
            .xy(140.0, 120.0, 10.0)
            .xy(100.0, 120.0, 10.0)
            .xy(100.0, 100.0, 10.0);
    }
    p
}

/// Constant speed: 3 · 120 mm / 10 mm/s = 36 s after the approach (100√2 / 10 s).
/// Steps: x 100 → 140 is 667 → 933 (266 steps), y 100 → 120 is 667 → 800 (133 steps); per loop
/// 532 X and 266 Y steps.
#[test]
fn rectangle_constant_speed() {
    let config = MachineConfig::fabathome_model1();
    let r = run(config, &rectangle().commands);
    let expected = 100.0 * 2f64.sqrt() / 10.0 + 36.0;
    assert!((r.stats.print_time_s - expected).abs() < 1e-9);
    assert_eq!(axis_steps(&r.sink.steps, Axis::X), 667 + 3 * 532);
    assert_eq!(axis_steps(&r.sink.steps, Axis::Y), 667 + 3 * 266);
    assert_eq!(
        r.steps_per_axis_net,
        [nearest_step(100.0, 0.15), nearest_step(100.0, 0.15), 0, 0]
    );
    check_contract(&config, &r.sink.blocks, &r.sink.steps);
}

/// Accelerated (500 mm/s², δ = 0.01 mm): each 90° corner at
/// v² = a·δ·sin45°/(1 − sin45°) = 12.0711 mm²/s² (3.4743 mm/s); a segment of length d from
/// v0 to v1 cruising at vc = 10 takes d/vc + (vc − v0)²/(2·a·vc) + (vc − v1)²/(2·a·vc).
#[test]
fn rectangle_accelerated_corner_speeds_and_duration() {
    let config = MachineConfig::fabathome_model1_accelerated();
    let r = run(config, &rectangle().commands);
    let (a, vc) = (500.0, 10.0);
    let vj = (500.0 * 0.01 * 0.5f64.sqrt() / (1.0 - 0.5f64.sqrt())).sqrt();
    assert!((vj - 3.474_3).abs() < 1e-4);
    let seg = |d: f64, v0: f64, v1: f64| {
        d / vc + (vc - v0).powi(2) / (2.0 * a * vc) + (vc - v1).powi(2) / (2.0 * a * vc)
    };
    // Approach: diagonal, each axis at 10/√2·… the feed 10 mm/s is below both axis limits.
    let mut expected = seg(100.0 * 2f64.sqrt(), 0.0, 0.0);
    let sides = [40.0, 20.0, 40.0, 20.0];
    for k in 0..12 {
        let v0 = if k == 0 { 0.0 } else { vj };
        let v1 = if k == 11 { 0.0 } else { vj };
        expected += seg(sides[k % 4], v0, v1);
    }
    assert!(
        (r.stats.print_time_s - expected).abs() < 1e-9,
        "{} vs {expected}",
        r.stats.print_time_s
    );
    let blocks = &r.sink.blocks;
    assert_eq!(blocks.len(), 13);
    for w in blocks[1..].windows(2) {
        assert!((w[0].profile.exit_mm_s - vj).abs() < 1e-9);
        assert_eq!(w[0].profile.exit_mm_s, w[1].profile.entry_mm_s);
    }
    assert_eq!(blocks[1].profile.entry_mm_s, 0.0);
    assert_eq!(blocks[12].profile.exit_mm_s, 0.0);
    assert_eq!(axis_steps(&r.sink.steps, Axis::X), 667 + 3 * 532);
    check_contract(&config, blocks, &r.sink.steps);
}

/// G92 shifts logical coordinates without motion; the machine keeps `logical + offset`.
#[test]
fn set_position_offsets_later_moves() {
    let mut p = Program::new();
    p.xy(30.0, 30.0, 10.0)
        .set_position([0.0, 0.0, 0.0, 0.0])
        .xy(15.0, 0.0, 10.0);
    let r = run(MachineConfig::fabathome_model1(), &p.commands);
    assert_eq!(r.steps_per_axis_net, [nearest_step(45.0, 0.15), 200, 0, 0]);
    assert_eq!(r.sink.blocks[1].offset_mm[0], 30.0);
}

/// Soft limits stop the run naming the line; clamp and off let it continue.
#[test]
fn soft_limit_policies() {
    let mut p = Program::new();
    p.xy(10.0, 10.0, 10.0)
        .xy(250.0, 10.0, 10.0)
        .xy(20.0, 10.0, 10.0);
    let r = run(MachineConfig::fabathome_model1(), &p.commands);
    let err = r.error.expect("soft limit error");
    assert_eq!(err.line(), 2);
    assert!(err.to_string().contains("line 2"), "{err}");
    assert_eq!(r.stats.blocks, 1, "the move before the error still runs");
    let mut clamp = MachineConfig::fabathome_model1();
    clamp.travel_limit_policy = firmware_sim::TravelLimitPolicy::Clamp;
    let r = run(clamp, &p.commands);
    assert!(r.error.is_none());
    assert_eq!(r.stats.soft_limit_clamps, 1);
    let mut off = MachineConfig::fabathome_model1();
    off.travel_limit_policy = firmware_sim::TravelLimitPolicy::Off;
    let r = run(off, &p.commands);
    assert!(r.error.is_none());
    assert_eq!(r.stats.soft_limit_clamps, 0);
}

/// A 50 mm/s request on the Fab@home is clamped to 10 mm/s per axis (the motor rate limit);
/// a diagonal may run at 10·√2 along the path. M220 S50 halves the feed of later moves.
#[test]
fn feed_clamp_and_override() {
    let mut p = Program::new();
    p.xy(30.0, 0.0, 50.0).xy(60.0, 30.0, 50.0);
    p.kind(gcode::CommandKind::FeedOverride { percent: 50.0 });
    p.xy(66.0, 30.0, 8.0);
    let r = run(MachineConfig::fabathome_model1(), &p.commands);
    let b = &r.sink.blocks;
    assert!((b[0].profile.cruise_mm_s - 10.0).abs() < 1e-12);
    assert!((b[1].profile.cruise_mm_s - 10.0 * 2f64.sqrt()).abs() < 1e-9);
    assert!((b[2].profile.cruise_mm_s - 4.0).abs() < 1e-12);
    assert_eq!(r.stats.clamped_blocks, 2);
    let expected = 3.0 + 30.0 * 2f64.sqrt() / (10.0 * 2f64.sqrt()) + 6.0 / 4.0;
    assert!((r.stats.print_time_s - expected).abs() < 1e-9);
}

/// Dwell adds its time with the machine at rest; a helical arc spreads Z over its chords.
#[test]
fn dwell_and_helix() {
    let mut p = Program::new();
    p.line([20.0, 10.0, 1.0, 0.0], 10.0).dwell(2.5);
    p.arc([0.0, 10.0, 2.0, 0.0], [10.0, 10.0], PI, 10.0);
    let config = MachineConfig::modern_cartesian();
    let r = run(config, &p.commands);
    assert_eq!(r.sink.dwells.len(), 1);
    let d = r.sink.dwells[0];
    assert!((d.start_s - r.sink.blocks[0].end_s()).abs() < 1e-12);
    assert!((r.sink.blocks[1].start_s - d.start_s - 2.5).abs() < 1e-12);
    assert_eq!(r.steps_per_axis_net, [0, 800, 800, 0]);
    let last = r.sink.blocks.last().unwrap();
    assert_eq!(last.end_mm, [0.0, 10.0, 2.0, 0.0]);
    assert_eq!(last.profile.exit_mm_s, 0.0);
    check_contract(&config, &r.sink.blocks, &r.sink.steps);
}
