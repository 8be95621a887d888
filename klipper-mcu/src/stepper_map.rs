//! Names of the steppers: printer.cfg stepper sections matched to `config_stepper` by step pin.
//!
//! Every section of the printer.cfg with a `step_pin` option is a stepper (`[stepper_x]`,
//! `[stepper_z1]`, `[extruder]`, `[extruder1]`, `[extruder_stepper belt]`,
//! `[manual_stepper m]`); its Klipper name is the last word of the section name, as
//! `mcu_stepper.get_name(short=True)` gives it. The `step_pin` is resolved to its number
//! through the dictionary's `pin` enumeration, the number `config_stepper` carries. Only
//! steppers on the main MCU (`mcu`, no chip prefix) are in the stream of that MCU. A `!` on
//! `dir_pin` means the dir pin is high for decreasing position.

use crate::dictionary::Dictionary;
use crate::pin::PinDesc;
use crate::printer_cfg::{ConfigError, PrinterConfig};

/// The tie order of Klipper's traces: these first, in this order, then other names sorted.
pub const TRACE_ORDER: [&str; 4] = ["stepper_x", "stepper_y", "stepper_z", "extruder"];

/// One named stepper of the printer.cfg.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StepperSpec {
    pub name: String,
    pub section: String,
    pub step_pin: PinDesc,
    /// Value of the step pin in the dictionary's `pin` enumeration.
    pub step_pin_value: i64,
    pub dir_invert: bool,
    /// Position in the tie order ([`TRACE_ORDER`], then the other names sorted).
    pub rank: u32,
}

/// A stepper section whose pins cannot be matched.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StepperMapError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("[{section}] step_pin `{pin}` is not in the data dictionary's pin enumeration")]
    UnknownPin { section: String, pin: String },
    #[error("[{first}] and [{second}] use the same step_pin `{pin}`")]
    SharedPin {
        first: String,
        second: String,
        pin: String,
    },
}

/// Stepper names by step pin.
#[derive(Debug, Clone, Default)]
pub struct StepperMap {
    specs: Vec<StepperSpec>,
}

impl StepperMap {
    /// Rank of a stepper with no name: after every named one (plus its oid).
    pub const UNNAMED_RANK: u32 = 1 << 16;

    /// The steppers of `cfg` on the main MCU, step pins resolved with `dict`.
    pub fn from_config(
        cfg: &PrinterConfig,
        dict: &Dictionary,
    ) -> Result<StepperMap, StepperMapError> {
        let mut specs: Vec<StepperSpec> = Vec::new();
        for section in cfg.sections() {
            if section.get("step_pin").is_none() {
                continue;
            }
            let sname = section.name();
            let step_pin = cfg.get_pin(sname, "step_pin")?;
            if step_pin.chip != "mcu" {
                continue;
            }
            let dir_invert = match section.get("dir_pin") {
                Some(_) => cfg.get_pin(sname, "dir_pin")?.invert,
                None => false,
            };
            let step_pin_value = dict
                .enumeration_value("pin", &step_pin.pin)
                .ok_or_else(|| StepperMapError::UnknownPin {
                    section: sname.to_string(),
                    pin: step_pin.pin.clone(),
                })?;
            if let Some(other) = specs.iter().find(|s| s.step_pin_value == step_pin_value) {
                return Err(StepperMapError::SharedPin {
                    first: other.section.clone(),
                    second: sname.to_string(),
                    pin: step_pin.pin,
                });
            }
            let name = sname.split_whitespace().last().unwrap_or(sname).to_string();
            specs.push(StepperSpec {
                name,
                section: sname.to_string(),
                step_pin,
                step_pin_value,
                dir_invert,
                rank: 0,
            });
        }
        let mut order: Vec<(usize, &str, usize)> = specs
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let known = TRACE_ORDER
                    .iter()
                    .position(|n| *n == s.name)
                    .unwrap_or(TRACE_ORDER.len());
                (known, s.name.as_str(), i)
            })
            .collect();
        order.sort();
        let ranks: Vec<(usize, u32)> = order
            .iter()
            .enumerate()
            .map(|(rank, e)| (e.2, rank as u32))
            .collect();
        for (i, rank) in ranks {
            specs[i].rank = rank;
        }
        Ok(StepperMap { specs })
    }

    /// The stepper whose step pin has enumeration value `value`.
    pub fn by_step_pin(&self, value: i64) -> Option<&StepperSpec> {
        self.specs.iter().find(|s| s.step_pin_value == value)
    }

    pub fn specs(&self) -> &[StepperSpec] {
        &self.specs
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn names_ranks_and_pins() {
        let dict = Dictionary::from_json(&serde_json::json!({
            "commands": {}, "responses": {},
            "enumerations": {"pin": {"gpio0": [0, 32]}}
        }))
        .unwrap();
        let cfg = PrinterConfig::from_str_at(
            "[extruder]\nstep_pin: gpio9\ndir_pin: !gpio10\n[stepper_z]\nstep_pin: ^gpio6\n\
             [extruder_stepper belt]\nstep_pin: mcu:gpio12\n[stepper_x]\nstep_pin: gpio0\n\
             [stepper_y]\nstep_pin: other:gpio3\n[output_pin marker]\npin: gpio30\n",
            Path::new("p.cfg"),
        )
        .unwrap();
        let m = StepperMap::from_config(&cfg, &dict).unwrap();
        let got: Vec<(&str, i64, bool, u32)> = m
            .specs()
            .iter()
            .map(|s| (s.name.as_str(), s.step_pin_value, s.dir_invert, s.rank))
            .collect();
        assert_eq!(
            got,
            [
                ("extruder", 9, true, 2),
                ("stepper_z", 6, false, 1),
                ("belt", 12, false, 3),
                ("stepper_x", 0, false, 0)
            ]
        );
        assert_eq!(m.by_step_pin(12).unwrap().section, "extruder_stepper belt");
        let bad =
            PrinterConfig::from_str_at("[stepper_x]\nstep_pin: PA1\n", Path::new("p.cfg")).unwrap();
        assert!(matches!(
            StepperMap::from_config(&bad, &dict),
            Err(StepperMapError::UnknownPin { .. })
        ));
    }
}
