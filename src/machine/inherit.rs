//! `base = "NAME"`: a profile that inherits a preset or another profile file and changes only
//! what differs.
//!
//! The base (a preset name, or a `.toml` path relative to the inheriting file's folder) is
//! resolved first, recursively, to a TOML table; the inheriting file's table is then merged
//! into it key by key (tables merge, values replace), and the result is deserialised as one
//! profile, so a three-line file is a whole machine. Two keys that state the same thing in
//! different words replace each other rather than clash: an axis that gives `steps_per_mm` or
//! `rotation_distance_mm` drops the base's `step_mm` (and the other way round). Unknown keys
//! are still errors, located at their line and column in the inheriting file.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::profile::one_line;
use super::{preset_names, preset_toml, MachineProfile, ProfileError};

/// Deepest chain of bases (a longer one is taken to be a cycle).
pub const MAX_BASE_DEPTH: usize = 8;

/// The keys of an axis table that state its step length; one group replaces another.
const STEP_KEYS: [&str; 6] = [
    "step_mm",
    "steps_per_mm",
    "rotation_distance_mm",
    "rotation_distance",
    "microsteps",
    "full_steps_per_rotation",
];
const GEAR_KEY: &str = "gear_ratio";

/// Parse profile text, resolving its `base` (relative paths from `dir`).
pub fn profile_from_text(
    text: &str,
    origin: &str,
    dir: Option<&Path>,
) -> Result<MachineProfile, ProfileError> {
    let parse = |message: String| ProfileError::Parse {
        origin: origin.to_string(),
        message,
    };
    let table: toml::Table = toml::from_str(text).map_err(|e| parse(one_line(text, &e)))?;
    if !table.contains_key("base") {
        return MachineProfile::from_toml(text).map_err(parse);
    }
    let merged = resolve_table(table, origin, dir, 0)?;
    let mut profile = MachineProfile::deserialize(toml::Value::Table(merged))
        .map_err(|e| parse(locate(text, e.message())))?;
    profile.fill_dependent_defaults();
    Ok(profile)
}

/// A profile's table with its base chain merged in (the `base` key removed).
fn resolve_table(
    mut table: toml::Table,
    origin: &str,
    dir: Option<&Path>,
    depth: usize,
) -> Result<toml::Table, ProfileError> {
    let Some(base) = table.remove("base") else {
        return Ok(table);
    };
    let parse = |message: String| ProfileError::Parse {
        origin: origin.to_string(),
        message,
    };
    let base = base
        .as_str()
        .ok_or_else(|| parse("`base` must be a preset name or a file path, in quotes".into()))?
        .to_string();
    if depth >= MAX_BASE_DEPTH {
        return Err(parse(format!(
            "`base = \"{base}\"`: more than {MAX_BASE_DEPTH} bases in a chain (a profile that inherits itself?)"
        )));
    }
    let (base_text, base_origin, base_dir) = if let Some(text) = preset_toml(&base) {
        (text.to_string(), format!("preset '{base}'"), None)
    } else {
        let path = match dir {
            Some(d) => d.join(&base),
            None => PathBuf::from(&base),
        };
        let text = std::fs::read_to_string(&path).map_err(|e| {
            parse(format!(
                "`base = \"{base}\"` is neither a built-in machine ({}) nor a readable file ({}: {e})",
                preset_names().join(", "),
                path.display()
            ))
        })?;
        let parent = path.parent().map(Path::to_path_buf);
        (text, path.display().to_string(), parent)
    };
    let base_table: toml::Table = toml::from_str(&base_text).map_err(|e| ProfileError::Parse {
        origin: base_origin.clone(),
        message: one_line(&base_text, &e),
    })?;
    let mut merged = resolve_table(base_table, &base_origin, base_dir.as_deref(), depth + 1)?;
    merge(&mut merged, table, "");
    Ok(merged)
}

/// Merge `over` into `into`: tables recursively, other values replace.
fn merge(into: &mut toml::Table, over: toml::Table, path: &str) {
    if path.starts_with("axes.") && over.keys().any(|k| is_step_key(k)) {
        into.retain(|k, _| !is_step_key(k) && k != GEAR_KEY);
    }
    for (key, value) in over {
        match (into.get_mut(&key), value) {
            (Some(toml::Value::Table(mine)), toml::Value::Table(theirs)) => {
                let sub = if path.is_empty() {
                    key.clone()
                } else {
                    format!("{path}.{key}")
                };
                merge(mine, theirs, &sub);
            }
            (_, value) => {
                into.insert(key, value);
            }
        }
    }
}

fn is_step_key(key: &str) -> bool {
    STEP_KEYS.contains(&key)
}

/// A deserialisation message about the merged profile, with the line and column of the key it
/// names in the inheriting file when that file wrote it.
fn locate(text: &str, message: &str) -> String {
    let message = message.trim().replace('\n', " ");
    let key = message
        .split('`')
        .nth(1)
        .filter(|k| !k.is_empty() && !k.contains(' '));
    if let Some(key) = key {
        for (i, line) in text.lines().enumerate() {
            let trimmed = line.trim_start();
            if let Some(rest) = trimmed.strip_prefix(key) {
                if rest.trim_start().starts_with('=') {
                    let column = line.len() - trimmed.len() + 1;
                    return format!("line {}, column {column}: {message}", i + 1);
                }
            }
        }
    }
    message
}
