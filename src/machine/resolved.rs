//! [`Machine`]: a validated machine profile, ready to simulate, with how it was obtained.

use super::{apply_overrides, load, validate, MachineProfile, ProfileError};

/// A machine ready to simulate: a validated [`MachineProfile`] plus its origin (preset name or
/// file) and every override applied to it, so that a result can name the machine it ran on.
///
/// ```
/// let machine = stepflex::Machine::preset("fabathome-model1")?.with("beams.diameter_mm", "5")?;
/// assert_eq!(machine.profile().beams.diameter_mm, 5.0);
/// assert_eq!(machine.overrides(), ["beams.diameter_mm=5"]);
/// # Ok::<(), stepflex::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Machine {
    profile: MachineProfile,
    origin: String,
    overrides: Vec<String>,
}

impl Machine {
    /// A built-in preset (`stepflex machine list`).
    pub fn preset(name: &str) -> Result<Machine, ProfileError> {
        if super::preset_toml(name).is_none() {
            return Err(ProfileError::UnknownMachine {
                name: name.to_string(),
                known: super::preset_names().join(", "),
            });
        }
        Machine::load(name)
    }

    /// A built-in preset by name, or a TOML profile file by path.
    pub fn load(name_or_path: &str) -> Result<Machine, ProfileError> {
        Ok(Machine {
            profile: load(name_or_path, &[])?,
            origin: name_or_path.to_string(),
            overrides: Vec::new(),
        })
    }

    /// A preset or file with `key=value` overrides applied in order (as `--set`).
    pub fn load_with(name_or_path: &str, overrides: &[String]) -> Result<Machine, ProfileError> {
        Machine::load(name_or_path)?.with_assignments(overrides)
    }

    /// A profile given as TOML text; `origin` names it in messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Machine, ProfileError> {
        let profile = MachineProfile::from_toml(text).map_err(|message| ProfileError::Parse {
            origin: origin.to_string(),
            message,
        })?;
        validate(&profile)?;
        Ok(Machine {
            profile,
            origin: origin.to_string(),
            overrides: Vec::new(),
        })
    }

    /// The same machine with one profile value changed (`key` as in `stepflex machine show`,
    /// `value` as TOML or a bare word), validated.
    pub fn with(self, key: &str, value: &str) -> Result<Machine, ProfileError> {
        self.with_assignments(&[format!("{key}={value}")])
    }

    /// The same machine with `key=value` assignments applied in order, validated.
    pub fn with_assignments(mut self, assignments: &[String]) -> Result<Machine, ProfileError> {
        if assignments.is_empty() {
            return Ok(self);
        }
        let profile = apply_overrides(self.profile, assignments)?;
        validate(&profile)?;
        self.profile = profile;
        self.overrides.extend(assignments.iter().cloned());
        Ok(self)
    }

    /// The resolved profile.
    pub fn profile(&self) -> &MachineProfile {
        &self.profile
    }

    /// The profile's name.
    pub fn name(&self) -> &str {
        &self.profile.name
    }

    /// Preset name or file the machine came from.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// Overrides applied, as `key=value`.
    pub fn overrides(&self) -> &[String] {
        &self.overrides
    }

    /// The firmware configuration the profile describes.
    pub fn firmware_config(&self) -> firmware_sim::MachineConfig {
        self.profile.firmware_config()
    }
}

impl From<Machine> for MachineProfile {
    fn from(m: Machine) -> MachineProfile {
        m.profile
    }
}
