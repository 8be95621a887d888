//! Klipper's input shapers: impulse tables (Aᵢ, Tᵢ) from the closed forms of `shaper_defs.py`,
//! normalised as `kin_shaper.c` applies them, and the smoothing figure of `shaper_calibrate.py`.
//!
//! A shaper replaces the commanded axis position x(t) by a weighted sum of delayed copies,
//! centred on the impulses' weighted mean time t_c = Σ AᵢTᵢ / ΣA:
//!
//! ```text
//! x_shaped(t) = Σᵢ (Aᵢ / ΣA) · x(t + t_c − Tᵢ)
//! ```
//!
//! so a shaped axis starts moving t_c before the nominal move and settles Tₙ − t_c after it.

use crate::math::{exp, sqrt};
use heapless::Vec;

/// Most impulses of any shaper (3hump_ei has 5).
pub const MAX_PULSES: usize = 5;

/// Klipper's `SHAPER_VIBRATION_REDUCTION`: the EI family's residual-vibration tolerance is 1/20.
const VIBRATION_REDUCTION: f64 = 20.0;

/// `shaper_type_x/y`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShaperType {
    Zv,
    Mzv,
    Zvd,
    Ei,
    TwoHumpEi,
    ThreeHumpEi,
}

impl ShaperType {
    /// Every shaper, in Klipper's order.
    pub const ALL: [ShaperType; 6] = [
        ShaperType::Zv,
        ShaperType::Mzv,
        ShaperType::Zvd,
        ShaperType::Ei,
        ShaperType::TwoHumpEi,
        ShaperType::ThreeHumpEi,
    ];

    /// The config name (`mzv`, `2hump_ei`, ...).
    pub const fn name(self) -> &'static str {
        match self {
            ShaperType::Zv => "zv",
            ShaperType::Mzv => "mzv",
            ShaperType::Zvd => "zvd",
            ShaperType::Ei => "ei",
            ShaperType::TwoHumpEi => "2hump_ei",
            ShaperType::ThreeHumpEi => "3hump_ei",
        }
    }

    /// The type from its config name.
    pub fn from_name(name: &str) -> Option<ShaperType> {
        ShaperType::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// One impulse: amplitude `a` (not normalised) at time `t_s` after the first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pulse {
    pub a: f64,
    pub t_s: f64,
}

/// A shaper's impulses as `shaper_defs.py` defines them (amplitudes not normalised).
#[derive(Debug, Clone, PartialEq)]
pub struct Shaper {
    pub pulses: Vec<Pulse, MAX_PULSES>,
}

/// Expansion coefficients of the multi-hump EI shapers, as polynomials in the damping ratio:
/// row i gives Tᵢ·f (first table) and Aᵢ (second table).
const TWO_HUMP_T: [[f64; 4]; 4] = [
    [0., 0., 0., 0.],
    [0.49890, 0.16270, -0.54262, 6.16180],
    [0.99748, 0.18382, -1.58270, 8.17120],
    [1.49920, -0.09297, -0.28338, 1.85710],
];
const TWO_HUMP_A: [[f64; 4]; 4] = [
    [0.16054, 0.76699, 2.26560, -1.22750],
    [0.33911, 0.45081, -2.58080, 1.73650],
    [0.34089, -0.61533, -0.68765, 0.42261],
    [0.15997, -0.60246, 1.00280, -0.93145],
];
const THREE_HUMP_T: [[f64; 4]; 5] = [
    [0., 0., 0., 0.],
    [0.49974, 0.23834, 0.44559, 12.4720],
    [0.99849, 0.29808, -2.36460, 23.3990],
    [1.49870, 0.10306, -2.01390, 17.0320],
    [1.99960, -0.28231, 0.61536, 5.40450],
];
const THREE_HUMP_A: [[f64; 4]; 5] = [
    [0.11275, 0.76632, 3.29160, -1.44380],
    [0.23698, 0.61164, -2.57850, 4.85220],
    [0.30008, -0.19062, -2.14560, 0.13744],
    [0.23775, -0.73297, 0.46885, -2.08650],
    [0.11244, -0.45439, 0.96382, -1.46000],
];

/// Horner evaluation of a cubic in `x` with coefficients in rising order.
fn cubic(c: &[f64; 4], x: f64) -> f64 {
    ((c[3] * x + c[2]) * x + c[1]) * x + c[0]
}

impl Shaper {
    /// The impulses of `shaper` tuned to `freq_hz` with damping ratio `damping`.
    pub fn new(shaper: ShaperType, freq_hz: f64, damping: f64) -> Shaper {
        let mut pulses: Vec<Pulse, MAX_PULSES> = Vec::new();
        let mut push = |a: f64, t_s: f64| {
            let _ = pulses.push(Pulse { a, t_s });
        };
        // Damped period of the resonance the shaper cancels.
        let df = sqrt(1.0 - damping * damping);
        let t_d = 1.0 / (freq_hz * df);
        let v_tol = 1.0 / VIBRATION_REDUCTION;
        match shaper {
            ShaperType::Zv => {
                let k = exp(-damping * core::f64::consts::PI / df);
                push(1.0, 0.0);
                push(k, 0.5 * t_d);
            }
            ShaperType::Zvd => {
                let k = exp(-damping * core::f64::consts::PI / df);
                push(1.0, 0.0);
                push(2.0 * k, 0.5 * t_d);
                push(k * k, t_d);
            }
            ShaperType::Mzv => {
                let k = exp(-0.75 * damping * core::f64::consts::PI / df);
                let a1 = 1.0 - 1.0 / core::f64::consts::SQRT_2;
                push(a1, 0.0);
                push((core::f64::consts::SQRT_2 - 1.0) * k, 0.375 * t_d);
                push(a1 * k * k, 0.75 * t_d);
            }
            ShaperType::Ei => {
                let dr = damping;
                let a1 = (0.24968 + 0.24961 * v_tol)
                    + ((0.80008 + 1.23328 * v_tol) + (0.49599 + 3.17316 * v_tol) * dr) * dr;
                let a3 = (0.25149 + 0.21474 * v_tol)
                    + ((-0.83249 + 1.41498 * v_tol) + (0.85181 - 4.90094 * v_tol) * dr) * dr;
                let t2 = 0.4999
                    + (((0.46159 + 8.57843 * v_tol) * v_tol)
                        + (((4.26169 - 108.644 * v_tol) * v_tol)
                            + ((1.75601 + 336.989 * v_tol) * v_tol) * dr)
                            * dr)
                        * dr;
                push(a1, 0.0);
                push(1.0 - a1 - a3, t2 * t_d);
                push(a3, t_d);
            }
            ShaperType::TwoHumpEi | ShaperType::ThreeHumpEi => {
                // These two are fitted on the undamped period 1/f, not t_d.
                let tau = 1.0 / freq_hz;
                let (t, a): (&[[f64; 4]], &[[f64; 4]]) = if shaper == ShaperType::TwoHumpEi {
                    (&TWO_HUMP_T, &TWO_HUMP_A)
                } else {
                    (&THREE_HUMP_T, &THREE_HUMP_A)
                };
                for (ti, ai) in t.iter().zip(a) {
                    push(cubic(ai, damping), cubic(ti, damping) * tau);
                }
            }
        }
        Shaper { pulses }
    }

    /// ΣAᵢ.
    pub fn amplitude_sum(&self) -> f64 {
        self.pulses.iter().map(|p| p.a).sum()
    }

    /// t_c = ΣAᵢTᵢ / ΣAᵢ, s: the shift that centres the impulses on the nominal motion.
    pub fn center_time_s(&self) -> f64 {
        self.pulses.iter().map(|p| p.a * p.t_s).sum::<f64>() / self.amplitude_sum()
    }

    /// The normalised weights and time offsets as `kin_shaper.c` applies them: the shaped
    /// position at t is Σ wᵢ · x(t + offsetᵢ), with wᵢ = Aᵢ/ΣA and offsetᵢ = t_c − Tᵢ.
    pub fn weighted_offsets(&self) -> Vec<(f64, f64), MAX_PULSES> {
        let inv = 1.0 / self.amplitude_sum();
        let tc = self.center_time_s();
        self.pulses
            .iter()
            .map(|p| (p.a * inv, tc - p.t_s))
            .collect()
    }

    /// Klipper's smoothing figure (`shaper_calibrate.py`, `_get_shaper_smoothing`), mm: the
    /// larger of the path offsets the shaper causes at a 90° corner taken at `scv_mm_s` and at
    /// a 180° reversal, at acceleration `accel_mm_s2` (Klipper reports it at 5000 and 5).
    pub fn smoothing_mm(&self, accel_mm_s2: f64, scv_mm_s: f64) -> f64 {
        let half_accel = 0.5 * accel_mm_s2;
        let inv_d = 1.0 / self.amplitude_sum();
        let ts = self.center_time_s();
        let mut offset_90 = 0.0;
        let mut offset_180 = 0.0;
        for p in &self.pulses {
            let dt = p.t_s - ts;
            if p.t_s >= ts {
                offset_90 += p.a * (scv_mm_s + half_accel * dt) * dt;
            }
            offset_180 += p.a * half_accel * dt * dt;
        }
        offset_90 *= inv_d * core::f64::consts::SQRT_2;
        offset_180 *= inv_d;
        offset_90.max(offset_180)
    }
}

/// Klipper's smoothing figure of a shaper at Klipper's reporting point (5000 mm/s², 5 mm/s).
pub fn shaper_smoothing_mm(shaper: ShaperType, freq_hz: f64, damping: f64) -> f64 {
    Shaper::new(shaper, freq_hz, damping).smoothing_mm(5000.0, 5.0)
}
