//! The numbers the paper quotes in section 3, each with the sentence it comes from.
//!
//! Source: Okabe et al., COBEM 2011, `shared/seed/000_9cc3687d74470baa.txt`, section 3. These
//! are the paper's values, not ours: ours come from runs and sit next to them in `paper.md`.

/// A number quoted by the paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quoted {
    /// Short name.
    pub name: &'static str,
    /// The value as printed in the paper (this exact text must appear in `paper.md`).
    pub printed: &'static str,
    /// The value in the unit of `unit`.
    pub value: f64,
    /// Unit of `value`.
    pub unit: &'static str,
    /// The sentence (or clause) it comes from.
    pub source: &'static str,
}

/// Rigid support, Ø5 mm, 10 mm/s: maximum deviation, µm (Fig. 4A).
pub const RIGID_D5_V10_MAX_UM: Quoted = Quoted {
    name: "rigid, Ø5 mm, 10 mm/s: maximum deviation",
    printed: "0.17",
    value: 0.17,
    unit: "µm",
    source: "even the smallest diameter (5 mm) presents a very low deviation (maximum of 0.17 μm)",
};

/// Rigid support, Ø10 mm, up to 50 mm/s: deviation bound, µm (Fig. 4B).
pub const RIGID_D10_BOUND_UM: Quoted = Quoted {
    name: "rigid, Ø10 mm, 5–50 mm/s: deviation below",
    printed: "3.6",
    value: 3.6,
    unit: "µm",
    source:
        "The deviation is also low (less than 3.6 µm), even considering a top speed of 50 mm/s.",
};

/// Stepper-leadscrew precision of the Fab@home, µm.
pub const LEADSCREW_PRECISION_UM: Quoted = Quoted {
    name: "stepper-leadscrew precision",
    printed: "150",
    value: 150.0,
    unit: "µm",
    source: "a stepper motor connected to a leadscrew that can reach a maximum precision of 150 µm",
};

/// Ratio of the leadscrew precision to the structural deviation (rigid, Ø10 mm, Fig. 4B).
pub const FORTY_TIMES: Quoted = Quoted {
    name: "leadscrew precision / structural deviation (rigid, Ø10 mm) more than",
    printed: "forty",
    value: 40.0,
    unit: "×",
    source: "deviations caused by the flexibility of its components are more than forty times lower than precision that the system stepper-leadscrew can achieve",
};

/// Flexible support 297 kN/m, Ø5 mm (10 mm/s, Fig. 6A): maximum deviation, µm.
pub const FLEX_D5_V10_MAX_UM: Quoted = Quoted {
    name: "297 kN/m, Ø5 mm, 10 mm/s: maximum deviation",
    printed: "0.019",
    value: 0.019,
    unit: "µm",
    source: "it results a maximum deviation of 0.019 μm in the most flexible configuration (beam diameter of 5 mm)",
};

/// Flexible support 297 kN/m, Ø10 mm, 50 mm/s (Fig. 6B): deviation bound, µm.
pub const FLEX_D10_V50_BOUND_UM: Quoted = Quoted {
    name: "297 kN/m, Ø10 mm, 50 mm/s: maximum deviation below",
    printed: "0.4",
    value: 0.4,
    unit: "µm",
    source: "On Fig. 6B, a maximum deviation of less than 0.4 μm in the highest speed (50 mm/s) can be seen.",
};

/// Peaks over the ten circles (Fig. 4A).
pub const TWENTY_PEAKS: Quoted = Quoted {
    name: "deviation peaks over ten circles",
    printed: "twenty",
    value: 20.0,
    unit: "peaks",
    source: "the deviation increases twice during the completion of one circle, and then twenty peaks can be seen on the Fig. 4A, related to the ten circles",
};

/// Amplification of Fig. 5A (rigid, Ø10 mm, 10 mm/s).
pub const AMPLIFICATION_5A: Quoted = Quoted {
    name: "Fig. 5A amplification (rigid, Ø10 mm, 10 mm/s)",
    printed: "10^5",
    value: 1e5,
    unit: "×",
    source: "To highlight the deviation, it was amplified 10^5 times.",
};

/// Amplification of Fig. 5B (rigid, Ø5 mm, 50 mm/s).
pub const AMPLIFICATION_5B: Quoted = Quoted {
    name: "Fig. 5B amplification (rigid, Ø5 mm, 50 mm/s)",
    printed: "10^3",
    value: 1e3,
    unit: "×",
    source: "the deviation is higher than the previous case, then the amplification factor used was lower (10^3 times)",
};

/// Amplification of Fig. 7A (297 kN/m, Ø10 mm, 10 mm/s).
pub const AMPLIFICATION_7A: Quoted = Quoted {
    name: "Fig. 7A amplification (297 kN/m, Ø10 mm, 10 mm/s)",
    printed: "10^6",
    value: 1e6,
    unit: "×",
    source: "a higher amplification factor (10⁶) was employed",
};

/// Amplification of Fig. 7B (297 kN/m, Ø5 mm, 50 mm/s).
pub const AMPLIFICATION_7B: Quoted = Quoted {
    name: "Fig. 7B amplification (297 kN/m, Ø5 mm, 50 mm/s)",
    printed: "10^4",
    value: 1e4,
    unit: "×",
    source: "in this case, a higher amplification factor (10⁴) had to be employed",
};

/// Support stiffnesses of Fig. 8, kN/m.
pub const SUPPORT_STIFFNESSES_KN_PER_M: [Quoted; 3] = [
    Quoted {
        name: "support stiffness (Fig. 8D)",
        printed: "29.7",
        value: 29.7,
        unit: "kN/m",
        source: "used three different stiffness coefficients (29.7 kN/m, 297 kN/m and 2970 kN/m)",
    },
    Quoted {
        name: "support stiffness (acrylic L-beams; Figs. 6, 7, 8C)",
        printed: "297",
        value: 297.0,
        unit: "kN/m",
        source:
            "The calculated direct stiffness coefficients (part of K_s) of each beam were 297 kN/m",
    },
    Quoted {
        name: "support stiffness (Fig. 8B)",
        printed: "2970",
        value: 2970.0,
        unit: "kN/m",
        source: "used three different stiffness coefficients (29.7 kN/m, 297 kN/m and 2970 kN/m)",
    },
];

/// Support damping coefficient β_s, s.
pub const BETA_S: Quoted = Quoted {
    name: "support damping coefficient β_s",
    printed: "0.1",
    value: 0.1,
    unit: "s",
    source: "considering a damping coefficients β_s equals to 0.1",
};

/// Direct support damping at 297 kN/m, kN·s/m.
pub const SUPPORT_DAMPING_KNS_PER_M: Quoted = Quoted {
    name: "direct support damping (297 kN/m, β_s = 0.1)",
    printed: "29.7",
    value: 29.7,
    unit: "kN·s/m",
    source: "the direct damping coefficients were equal to 29.7 kNs/m",
};

/// Total path length of the ten circles, mm.
pub const PATH_LENGTH_MM: Quoted = Quoted {
    name: "total path of the ten circles, about",
    printed: "628",
    value: 628.0,
    unit: "mm",
    source: "The circular trajectory was repeated ten times for each test, which leaded to a total test run of about 628 mm.",
};

/// Every quoted result and figure parameter, in the order of `paper.md`.
pub fn all() -> Vec<Quoted> {
    let mut v = vec![
        RIGID_D5_V10_MAX_UM,
        TWENTY_PEAKS,
        RIGID_D10_BOUND_UM,
        LEADSCREW_PRECISION_UM,
        FORTY_TIMES,
        AMPLIFICATION_5A,
        AMPLIFICATION_5B,
        FLEX_D5_V10_MAX_UM,
        FLEX_D10_V50_BOUND_UM,
        AMPLIFICATION_7A,
        AMPLIFICATION_7B,
    ];
    v.extend(SUPPORT_STIFFNESSES_KN_PER_M);
    v.extend([BETA_S, SUPPORT_DAMPING_KNS_PER_M, PATH_LENGTH_MM]);
    v
}

/// The quoted numbers that `markdown` does not show: each must appear on a table row that
/// names it (`| name | ... printed ...`).
pub fn missing_in(markdown: &str) -> Vec<Quoted> {
    all()
        .into_iter()
        .filter(|q| {
            let key = format!("| {} |", q.name);
            !markdown.lines().any(|l| {
                l.contains(&key) && l[l.find(&key).unwrap_or(0) + key.len()..].contains(q.printed)
            })
        })
        .collect()
}
