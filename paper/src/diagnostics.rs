//! Extra runs behind the explanations in `paper.md`: sensitivity to the unstated α and the
//! quasi-static estimate (head inertia load × structural compliance).

use plant::statics::quasi_static_circle_deviation;
use plant::{circle_experiment, StartUp};
use rayon::prelude::*;

use super::grid::{Case, Model, Support};

/// Mass-proportional damping values tried, 1/s (the paper does not give α; we use 0).
pub const ALPHAS_PER_S: [f64; 3] = [0.0, 1.0, 10.0];

/// Results of the extra runs.
#[derive(Debug, Clone)]
pub struct Diagnostics {
    /// (α 1/s, max |eq. 14| µm over turns 2–10) for rigid Ø5 mm at 10 mm/s, paper model.
    pub alpha_um: Vec<(f64, f64)>,
    /// (model, support, quasi-static max |deviation| µm) at Ø5 mm, 10 mm/s.
    pub quasi_static_um: Vec<(Model, Support, f64)>,
}

/// Run the extra cases (cheap: a handful of runs).
pub fn run(models: &[Model], turns: f64) -> Result<Diagnostics, crate::PaperError> {
    let base = Case {
        model: Model::Paper,
        start: StartUp::Abrupt,
        support: Support::Rigid,
        diameter_mm: 5.0,
        speed_mm_s: 10.0,
        turns,
    };
    let alpha_um = ALPHAS_PER_S
        .par_iter()
        .map(|&alpha| {
            let mut spec = base.circle();
            spec.mechanism.rayleigh_alpha_per_s = alpha;
            let r = circle_experiment(&spec).map_err(|source| crate::PaperError::Case {
                case: format!("damping probe, alpha = {alpha} 1/s"),
                source,
            })?;
            Ok((alpha, r.max_abs_deviation_after_first_turn_m * 1e6))
        })
        .collect::<Result<Vec<_>, crate::PaperError>>()?;
    let mut quasi_static_um = Vec::new();
    for &model in models {
        for support in [Support::Rigid, Support::Spring { k_n_per_m: 297e3 }] {
            let case = Case {
                model,
                support,
                ..base
            };
            let c = case.circle();
            let qs = quasi_static_circle_deviation(
                &c.mechanism,
                (c.center_x_m, c.center_y_m),
                0.5 * c.circle_diameter_m,
                c.speed_m_s,
                72,
            )
            .map_err(|source| crate::PaperError::Case {
                case: format!(
                    "quasi-static check, {} model, {} support",
                    model.label(),
                    support.pretty()
                ),
                source,
            })?;
            let m = qs.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            quasi_static_um.push((model, support, m * 1e6));
        }
    }
    Ok(Diagnostics {
        alpha_um,
        quasi_static_um,
    })
}
