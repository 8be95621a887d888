//! `--set key=value` overrides on a profile: dotted TOML keys that must already exist.

use super::{MachineProfile, ProfileError};

/// Apply `key=value` assignments in order. The key must name an existing field
/// (`beams.diameter_mm`); the value is read as TOML (`5`, `2.5e3`, `true`, `"text"`), and a bare
/// word is taken as a string (`support.k_n_per_m=rigid`).
pub fn apply_overrides(
    profile: MachineProfile,
    assignments: &[String],
) -> Result<MachineProfile, ProfileError> {
    if assignments.is_empty() {
        return Ok(profile);
    }
    let mut tree = toml::Value::try_from(&profile).expect("a machine profile always serialises");
    for assignment in assignments {
        let fail = |message: String| ProfileError::Override {
            assignment: assignment.clone(),
            message,
        };
        let (key, raw) = assignment
            .split_once('=')
            .ok_or_else(|| fail("expected key=value".to_string()))?;
        let key = key.trim();
        let value = parse_value(raw.trim());
        let slot = lookup_mut(&mut tree, key).ok_or_else(|| {
            fail(format!(
                "unknown key '{key}' (see `stepflex machine show` for the keys)"
            ))
        })?;
        if slot.is_table() {
            return Err(fail(format!("'{key}' is a section, not a value")));
        }
        // Integers where the profile holds floats are fine (`beams.diameter_mm=5`).
        *slot = match (&*slot, value) {
            (toml::Value::Float(_), toml::Value::Integer(i)) => toml::Value::Float(i as f64),
            (_, v) => v,
        };
    }
    tree.try_into::<MachineProfile>()
        .map_err(|e| ProfileError::Override {
            assignment: assignments.join(" "),
            message: e.to_string(),
        })
}

fn parse_value(raw: &str) -> toml::Value {
    let doc = format!("v = {raw}");
    match doc.parse::<toml::Table>() {
        Ok(mut table) => table
            .remove("v")
            .unwrap_or(toml::Value::String(raw.to_string())),
        Err(_) => toml::Value::String(raw.to_string()),
    }
}

fn lookup_mut<'a>(tree: &'a mut toml::Value, dotted: &str) -> Option<&'a mut toml::Value> {
    let mut node = tree;
    for part in dotted.split('.') {
        node = node.as_table_mut()?.get_mut(part)?;
    }
    Some(node)
}
