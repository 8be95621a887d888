//! `[actuator]` as written in a profile: shared values, per-axis tables, or both.
//!
//! `[actuator]` with `natural_frequency_hz` and `damping_ratio` sets both axes (the original
//! form, still accepted); `[actuator.x]` and `[actuator.y]` override it key by key, so a
//! profile can give only the axis that differs (a bed-slinger's Y carries the bed). A profile
//! whose axes agree is written back in the shared form.

use serde::{Deserialize, Serialize};

use super::{Actuator, AxisActuator};

/// One axis's table, every key optional (it overrides the shared values).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartialAxisActuator {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub natural_frequency_hz: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<f64>,
}

/// `[actuator]` as written.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActuatorSpec {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub natural_frequency_hz: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping_ratio: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<PartialAxisActuator>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<PartialAxisActuator>,
}

impl TryFrom<ActuatorSpec> for Actuator {
    type Error = String;

    fn try_from(s: ActuatorSpec) -> Result<Actuator, String> {
        let axis = |name: &str, own: Option<PartialAxisActuator>| {
            let own = own.unwrap_or_default();
            let pick = |key: &str, own: Option<f64>, shared: Option<f64>| {
                own.or(shared).ok_or_else(|| {
                    format!("missing `{key}` for axis {name}: give it in [actuator] or [actuator.{name}]")
                })
            };
            Ok::<_, String>(AxisActuator {
                natural_frequency_hz: pick(
                    "natural_frequency_hz",
                    own.natural_frequency_hz,
                    s.natural_frequency_hz,
                )?,
                damping_ratio: pick("damping_ratio", own.damping_ratio, s.damping_ratio)?,
            })
        };
        Ok(Actuator {
            x: axis("x", s.x)?,
            y: axis("y", s.y)?,
        })
    }
}

impl From<Actuator> for ActuatorSpec {
    fn from(a: Actuator) -> ActuatorSpec {
        let full = |v: AxisActuator| PartialAxisActuator {
            natural_frequency_hz: Some(v.natural_frequency_hz),
            damping_ratio: Some(v.damping_ratio),
        };
        if a.x == a.y {
            ActuatorSpec {
                natural_frequency_hz: Some(a.x.natural_frequency_hz),
                damping_ratio: Some(a.x.damping_ratio),
                x: None,
                y: None,
            }
        } else {
            ActuatorSpec {
                natural_frequency_hz: None,
                damping_ratio: None,
                x: Some(full(a.x)),
                y: Some(full(a.y)),
            }
        }
    }
}
