//! The paper's reported numbers (section 3, Figs. 4, 6, 8) against what its equations give.
//!
//! Run with `--nocapture` to see the table. The paper's values and ours (abrupt start, one
//! element per beam, max |deviation| over ten turns at 20 mm diameter, centre (150, 150) mm;
//! measured with this code, generalised-α ρ∞ = 0.8 at the suggested step):
//!
//! | case                            | paper    | paper's equations (N = 1) | refined N = 16 |
//! |---------------------------------|----------|---------------------------|----------------|
//! | rigid, Ø5, 10 mm/s              | 0.17 µm  | 0.065 µm                  | 0.087 µm       |
//! | rigid, Ø10, 50 mm/s             | < 3.6 µm | 0.086 µm (bound holds)    | 0.118 µm       |
//! | flexible 297 kN/m, Ø5, 10 mm/s  | 0.019 µm | 0.067 µm                  | 0.088 µm       |
//! | flexible 297 kN/m, Ø10, 50 mm/s | < 0.4 µm | 0.117 µm (bound holds)    | 0.197 µm       |
//!
//! (N = 16 values from `cargo run --release -p plant --example paper_grid abrupt 16`.)
//!
//! Not reproduced: the absolute values 0.17 µm (2.6× above what the equations give) and
//! 0.019 µm (3.5× below), and with them the paper's claim that the flexible support *lowers*
//! the deviation: its equations, solved here, give a slightly higher deviation with 297 kN/m
//! springs in series with the beams, as the static compliance demands (the quasi-static test in
//! `circle.rs` confirms the integrator against that compliance to 0.01 %). The response is
//! overdamped (β = 0.1 s) and follows m·v²/R × compliance with a lag ~β, so neither the time
//! step nor the start-up (abrupt and ramped agree here to 0.1 %) explains the gap; the unstated
//! α, the DASSL start from an inconsistent initial velocity, or plotting units are possible
//! causes that cannot be checked from the paper.
//! Reproduced: two peaks per revolution; rigid deviation rises with speed and falls with
//! diameter; with 297 kN/m a larger diameter raises the deviation (Ø10 → Ø15 → Ø20); 29.7 kN/m
//! raises it in every condition, Ø10 staying lowest; with 2970 kN/m a smaller diameter costs
//! less than with rigid supports.

// Index loops over the (support, diameter, speed) grid read as the paper's figure axes.
#![allow(clippy::needless_range_loop)]

use plant::{circle_experiment, CircleSpec, MechanismSpec};

const D_M: [f64; 4] = [0.005, 0.010, 0.015, 0.020];
const V_M_S: [f64; 4] = [0.005, 0.010, 0.020, 0.050];
const SUPPORTS: [Option<f64>; 4] = [None, Some(2970e3), Some(297e3), Some(29.7e3)];

fn max_dev(support: Option<f64>, d: f64, v: f64) -> f64 {
    let mech = match support {
        None => MechanismSpec::paper_rigid(d),
        Some(k) => MechanismSpec::paper_flexible(d, k),
    };
    circle_experiment(&CircleSpec::paper(mech, v))
        .unwrap()
        .max_abs_deviation_m
}

#[test]
fn paper_grid_trends_and_quoted_values() {
    // grid[s][d][v]
    let grid: Vec<Vec<Vec<f64>>> = SUPPORTS
        .iter()
        .map(|&s| {
            D_M.iter()
                .map(|&d| V_M_S.iter().map(|&v| max_dev(s, d, v)).collect())
                .collect()
        })
        .collect();
    for (s, name) in ["rigid", "2970 kN/m", "297 kN/m", "29.7 kN/m"]
        .iter()
        .enumerate()
    {
        println!("{name}: rows Ø5..Ø20 mm, columns 5..50 mm/s, max |deviation| µm");
        for (d, row) in grid[s].iter().enumerate() {
            let r: Vec<String> = row.iter().map(|x| format!("{:9.5}", x * 1e6)).collect();
            println!("  Ø{:>2}: {}", D_M[d] * 1e3, r.join(" "));
        }
    }
    let (rigid, k2970, k297, k29) = (&grid[0], &grid[1], &grid[2], &grid[3]);
    println!(
        "rigid Ø5 10 mm/s: paper 0.17 µm, ours {:.4} µm",
        rigid[0][1] * 1e6
    );
    println!(
        "rigid Ø10 50 mm/s: paper < 3.6 µm, ours {:.4} µm",
        rigid[1][3] * 1e6
    );
    println!(
        "297 kN/m Ø5 10 mm/s: paper 0.019 µm, ours {:.4} µm",
        k297[0][1] * 1e6
    );
    println!(
        "297 kN/m Ø10 50 mm/s: paper < 0.4 µm, ours {:.4} µm",
        k297[1][3] * 1e6
    );

    // Quoted bounds that hold.
    assert!(rigid[1][3] < 3.6e-6);
    assert!(k297[1][3] < 0.4e-6);
    // Fig. 8A: rigid deviation rises with speed and falls with diameter.
    for d in 0..4 {
        for v in 1..4 {
            assert!(rigid[d][v] > rigid[d][v - 1]);
        }
    }
    for v in 0..4 {
        for d in 1..4 {
            assert!(rigid[d][v] < rigid[d - 1][v]);
        }
    }
    // Fig. 8C: with 297 kN/m a larger diameter can raise the deviation (heavier beams).
    for v in 0..4 {
        assert!(k297[2][v] > k297[1][v] && k297[3][v] > k297[2][v]);
    }
    // Fig. 8D: 29.7 kN/m raises the deviation in all conditions; Ø10 stays lowest.
    for d in 0..4 {
        for v in 0..4 {
            assert!(k29[d][v] > rigid[d][v] && k29[d][v] > k297[d][v]);
        }
    }
    for v in 0..4 {
        assert!((0..4).all(|d| k29[1][v] <= k29[d][v]));
    }
    // Fig. 8B: with 2970 kN/m reducing the diameter costs less than with rigid supports.
    for v in 0..4 {
        assert!(k2970[0][v] / k2970[3][v] < rigid[0][v] / rigid[3][v]);
    }
    // Not reproduced (documented above): the flexible support does not lower the deviation.
    println!(
        "297 kN/m vs rigid, Ø5 10 mm/s: {:.4} vs {:.4} µm (paper: 0.019 vs 0.17)",
        k297[0][1] * 1e6,
        rigid[0][1] * 1e6
    );
}
