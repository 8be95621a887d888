//! Machine profiles: TOML descriptions of a machine (axes, firmware, actuators, structure),
//! built-in presets, `--set key=value` overrides and validation.

mod actuator_spec;
mod annotate;
pub mod fit;
mod inherit;
pub mod klipper_cfg;
pub mod m503;
pub mod not_modelled;
mod overrides;
mod presets;
mod profile;
mod resolved;
mod steps;
mod to_stages;
mod validate;

pub use overrides::apply_overrides;
pub use presets::{preset, preset_names, preset_toml, DEFAULT_PRESET};
pub use profile::*;
pub use resolved::{
    grbl_from_profile, klipper_from_profile, marlin_from_profile, Machine, PRINTER_CFG_BASE,
};
pub use steps::{parse_gear_ratio, DEFAULT_FULL_STEPS_PER_ROTATION};
pub use validate::validate;

use std::path::Path;

/// Why a profile could not be used. Every variant names the key or file concerned.
#[derive(Debug, thiserror::Error)]
pub enum ProfileError {
    #[error("unknown machine '{name}' (built-in: {known}; or give a path to a .toml file)")]
    UnknownMachine { name: String, known: String },
    #[error("cannot read machine profile {path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("invalid machine profile {origin}: {message}")]
    Parse { origin: String, message: String },
    #[error("invalid override '{assignment}': {message}")]
    Override { assignment: String, message: String },
    #[error("invalid value for '{key}': {message}")]
    Invalid { key: String, message: String },
}

/// Load a profile by preset name or TOML file path (resolving its `base`), apply overrides,
/// validate.
pub fn load(name_or_path: &str, overrides: &[String]) -> Result<MachineProfile, ProfileError> {
    let (origin, text, dir) = if let Some(text) = preset_toml(name_or_path) {
        (format!("preset '{name_or_path}'"), text.to_string(), None)
    } else if name_or_path.ends_with(".toml") || Path::new(name_or_path).exists() {
        let text = std::fs::read_to_string(name_or_path).map_err(|source| ProfileError::Io {
            path: name_or_path.to_string(),
            source,
        })?;
        let dir = Path::new(name_or_path).parent().map(Path::to_path_buf);
        (name_or_path.to_string(), text, dir)
    } else {
        return Err(ProfileError::UnknownMachine {
            name: name_or_path.to_string(),
            known: preset_names().join(", "),
        });
    };
    let profile = inherit::profile_from_text(&text, &origin, dir.as_deref())?;
    let profile = apply_overrides(profile, overrides)?;
    validate(&profile)?;
    Ok(profile)
}
