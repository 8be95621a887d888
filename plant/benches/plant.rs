//! Benchmarks of the plant over one circle of the paper's experiment (20 mm, 10 mm/s, abrupt
//! start): the paper's rigid (11 coordinates) and flexible (21) models and a refined model
//! (N = 8), each at the suggested time step. Reports time per step (criterion throughput in
//! steps) and, printed before each group, simulated seconds per wall second.

use std::time::Instant;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use plant::{suggest_time_step, CirclePath, MechanismSpec, Path, Simulator, StartUp};

fn one_circle() -> CirclePath {
    CirclePath {
        center_x_m: 0.15,
        center_y_m: 0.15,
        radius_m: 0.01,
        speed_m_s: 0.01,
        start_up: StartUp::Abrupt,
        turns: 1.0,
    }
}

fn run(sim: &mut Simulator, path: &CirclePath, steps: usize) -> f64 {
    let dt = sim.dt_s();
    let mut acc = 0.0;
    for k in 1..=steps {
        acc += sim
            .step(&path.state(k as f64 * dt))
            .unwrap()
            .head_deformation_y_m;
    }
    acc
}

fn bench(c: &mut Criterion) {
    let path = one_circle();
    let cases = [
        ("paper_rigid_d10", MechanismSpec::paper_rigid(0.010)),
        (
            "paper_flexible_d10_297kN",
            MechanismSpec::paper_flexible(0.010, 297e3),
        ),
        (
            "refined_rigid_d10_n8",
            MechanismSpec::paper_rigid(0.010).with_elements_per_beam(8),
        ),
        (
            "refined_flexible_d10_297kN_n8",
            MechanismSpec::paper_flexible(0.010, 297e3).with_elements_per_beam(8),
        ),
    ];
    let mut group = c.benchmark_group("one_circle");
    for (name, spec) in cases {
        let dt_target = suggest_time_step(&spec, path.bandwidth_hz()).unwrap();
        let steps = (path.duration_s() / dt_target).ceil() as usize;
        let dt = path.duration_s() / steps as f64;
        let make = || Simulator::new(&spec, dt, &path.state(0.0)).unwrap();
        // Direct measurement of simulated seconds per wall second (best of 5).
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let mut sim = make();
            let t0 = Instant::now();
            std::hint::black_box(run(&mut sim, &path, steps));
            best = best.min(t0.elapsed().as_secs_f64());
        }
        println!(
            "{name}: {} DOFs, dt {:.3e} s, {steps} steps over {:.3} s simulated: {:.3} ms wall, {:.3} µs/step, {:.0} simulated s per wall s",
            make().mechanism().n_dofs(),
            dt,
            path.duration_s(),
            best * 1e3,
            best / steps as f64 * 1e6,
            path.duration_s() / best
        );
        group.throughput(Throughput::Elements(steps as u64));
        group.bench_function(name, |b| {
            b.iter_batched(
                make,
                |mut sim| run(&mut sim, &path, steps),
                BatchSize::SmallInput,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
