//! The MCU data dictionary (`klipper.dict`): message ids and formats, enumerations (pin
//! names), constants such as `CLOCK_FREQ`, and the firmware version string.
//!
//! The dictionary is the JSON document an MCU build writes to `out/klipper.dict` and sends,
//! zlib-compressed, in its `identify_response` chunks. Plain JSON is read directly; a
//! zlib stream (first byte 0x78) needs the `zlib` feature. Message ids are small integers,
//! possibly negative (a VLQ on the wire), so lookups go through a dense table for the
//! one-byte ids −32 ..= 95 and a sorted list for the rest.

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use serde_json::Value;

use crate::error::DictionaryError;
use crate::format::{MessageClass, MessageFormat};

/// Smallest and largest id whose VLQ is one byte.
const DENSE_MIN: i32 = -32;
const DENSE_LEN: usize = 128;

/// A parsed data dictionary.
#[derive(Debug, Clone)]
pub struct Dictionary {
    version: String,
    build_versions: String,
    config: BTreeMap<String, Value>,
    formats: Vec<MessageFormat>,
    /// Index into `formats` for ids −32 ..= 95, `u16::MAX` when absent.
    dense: Vec<u16>,
    /// (id, index into `formats`) for other ids, sorted by id.
    sparse: Vec<(i32, usize)>,
    by_name: HashMap<String, usize>,
    /// Enumeration name → (entry name → value), ranges expanded as `msgproto.py` does.
    enumerations: HashMap<String, HashMap<String, i64>>,
}

impl Dictionary {
    /// Reads a dictionary file.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Dictionary, DictionaryError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| DictionaryError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Dictionary::from_bytes(&bytes)
    }

    /// Parses a dictionary from plain JSON, or from a zlib stream with the `zlib` feature.
    pub fn from_bytes(bytes: &[u8]) -> Result<Dictionary, DictionaryError> {
        if looks_like_zlib(bytes) {
            return Dictionary::from_zlib(bytes);
        }
        let value: Value = serde_json::from_slice(bytes)?;
        Dictionary::from_json(&value)
    }

    #[cfg(feature = "zlib")]
    fn from_zlib(bytes: &[u8]) -> Result<Dictionary, DictionaryError> {
        use std::io::Read;
        let mut json = Vec::new();
        flate2::read::ZlibDecoder::new(bytes)
            .read_to_end(&mut json)
            .map_err(|source| DictionaryError::Io {
                path: "<zlib dictionary>".into(),
                source,
            })?;
        let value: Value = serde_json::from_slice(&json)?;
        Dictionary::from_json(&value)
    }

    #[cfg(not(feature = "zlib"))]
    fn from_zlib(_bytes: &[u8]) -> Result<Dictionary, DictionaryError> {
        Err(DictionaryError::Compressed)
    }

    /// Builds the dictionary from its JSON document.
    pub fn from_json(doc: &Value) -> Result<Dictionary, DictionaryError> {
        let enumerations = parse_enumerations(doc.get("enumerations"))?;
        let enum_names: Vec<&str> = enumerations.keys().map(String::as_str).collect();
        let mut formats = Vec::new();
        for (key, class) in [
            ("commands", MessageClass::Command),
            ("responses", MessageClass::Response),
            ("output", MessageClass::Output),
        ] {
            let Some(section) = doc.get(key) else {
                if class == MessageClass::Output {
                    continue;
                }
                return Err(DictionaryError::MissingSection(key));
            };
            let section = section
                .as_object()
                .ok_or(DictionaryError::MissingSection(key))?;
            for (format, id) in section {
                let id = id
                    .as_i64()
                    .and_then(|v| i32::try_from(v).ok())
                    .ok_or_else(|| DictionaryError::BadFormat {
                        format: format.clone(),
                        what: "an id that is not a 32-bit integer",
                    })?;
                formats.push(match class {
                    MessageClass::Output => MessageFormat::parse_output(id, format)?,
                    _ => MessageFormat::parse_command(id, format, class, &enum_names)?,
                });
            }
        }
        // msgproto.py always knows the two hard-coded identify messages.
        for (id, format, class) in [
            (
                0,
                "identify_response offset=%u data=%.*s",
                MessageClass::Response,
            ),
            (1, "identify offset=%u count=%c", MessageClass::Command),
        ] {
            if !formats.iter().any(|f| f.id == id) {
                formats.push(MessageFormat::parse_command(id, format, class, &[])?);
            }
        }
        let mut dense = vec![u16::MAX; DENSE_LEN];
        let mut sparse = Vec::new();
        let mut by_name = HashMap::new();
        for (i, f) in formats.iter().enumerate() {
            let slot = dense_slot(f.id);
            let previous = match slot {
                Some(s) => std::mem::replace(&mut dense[s], i as u16),
                None => {
                    sparse.push((f.id, i));
                    u16::MAX
                }
            };
            if previous != u16::MAX {
                return Err(DictionaryError::DuplicateId {
                    id: f.id,
                    first: formats[previous as usize].format.clone(),
                    second: f.format.clone(),
                });
            }
            if f.class != MessageClass::Output {
                by_name.insert(f.name.clone(), i);
            }
        }
        sparse.sort_unstable();
        if let Some(w) = sparse.windows(2).find(|w| w[0].0 == w[1].0) {
            return Err(DictionaryError::DuplicateId {
                id: w[0].0,
                first: formats[w[0].1].format.clone(),
                second: formats[w[1].1].format.clone(),
            });
        }
        let text = |k: &str| doc.get(k).and_then(Value::as_str).unwrap_or("").to_string();
        let config = doc
            .get("config")
            .and_then(Value::as_object)
            .map(|m| m.iter().map(|(k, v)| (k.clone(), v.clone())).collect())
            .unwrap_or_default();
        Ok(Dictionary {
            version: text("version"),
            build_versions: text("build_versions"),
            config,
            formats,
            dense,
            sparse,
            by_name,
            enumerations,
        })
    }

    /// The firmware version string (`version`), e.g. `v0.13.0-…` or `?-20261216_153044-vm`.
    pub fn version(&self) -> &str {
        &self.version
    }

    /// The compiler and binutils versions of the build (`build_versions`).
    pub fn build_versions(&self) -> &str {
        &self.build_versions
    }

    /// A constant of the `config` section (`CLOCK_FREQ`, `MCU`, …) as JSON.
    pub fn constant(&self, name: &str) -> Option<&Value> {
        self.config.get(name)
    }

    /// A numeric constant (number or numeric string, as `get_constant_float` accepts).
    pub fn constant_f64(&self, name: &str) -> Result<Option<f64>, DictionaryError> {
        let Some(v) = self.config.get(name) else {
            return Ok(None);
        };
        let parsed = match v {
            Value::Number(n) => n.as_f64(),
            Value::String(s) => s.trim().parse().ok(),
            _ => None,
        };
        parsed
            .map(Some)
            .ok_or_else(|| DictionaryError::BadConstant {
                name: name.to_string(),
                value: v.to_string(),
            })
    }

    /// The MCU clock frequency in Hz (`CLOCK_FREQ`), `None` if the dictionary has none.
    pub fn clock_freq_hz(&self) -> Option<f64> {
        self.constant_f64("CLOCK_FREQ").ok().flatten()
    }

    /// The format of message `id`.
    #[inline]
    pub fn format_by_id(&self, id: i32) -> Option<&MessageFormat> {
        let index = match dense_slot(id) {
            Some(s) => match self.dense[s] {
                u16::MAX => return None,
                i => i as usize,
            },
            None => {
                let k = self.sparse.binary_search_by_key(&id, |e| e.0).ok()?;
                self.sparse[k].1
            }
        };
        Some(&self.formats[index])
    }

    /// The format of the command or response called `name` (`queue_step`).
    pub fn format_by_name(&self, name: &str) -> Option<&MessageFormat> {
        self.by_name.get(name).map(|&i| &self.formats[i])
    }

    /// Every message format.
    pub fn formats(&self) -> &[MessageFormat] {
        &self.formats
    }

    /// The value of entry `entry` of enumeration `enumeration` (`pin`, `gpio12` → 12).
    pub fn enumeration_value(&self, enumeration: &str, entry: &str) -> Option<i64> {
        self.enumerations.get(enumeration)?.get(entry).copied()
    }

    /// Names of the entries of `enumeration` with value `value`, sorted.
    pub fn enumeration_names(&self, enumeration: &str, value: i64) -> Vec<&str> {
        let mut names: Vec<&str> = self
            .enumerations
            .get(enumeration)
            .into_iter()
            .flatten()
            .filter(|(_, v)| **v == value)
            .map(|(k, _)| k.as_str())
            .collect();
        names.sort_unstable();
        names
    }
}

fn dense_slot(id: i32) -> Option<usize> {
    let s = id.checked_sub(DENSE_MIN)?;
    usize::try_from(s).ok().filter(|&s| s < DENSE_LEN)
}

fn looks_like_zlib(bytes: &[u8]) -> bool {
    // RFC 1950 header: CM = 8 (deflate) and the 16-bit header a multiple of 31.
    bytes.len() >= 2
        && bytes[0] & 0x0F == 8
        && (u16::from(bytes[0]) << 8 | u16::from(bytes[1])) % 31 == 0
}

/// Expands the `enumerations` object. An entry is either `"name": value` or a range
/// `"root<N>": [start, count]`, meaning `root<N>` … `root<N+count-1>` = `start` …
/// `start+count-1` (`"gpio0": [0, 288]` is gpio0 … gpio287).
fn parse_enumerations(
    value: Option<&Value>,
) -> Result<HashMap<String, HashMap<String, i64>>, DictionaryError> {
    let mut out: HashMap<String, HashMap<String, i64>> = HashMap::new();
    let Some(obj) = value.and_then(Value::as_object) else {
        return Ok(out);
    };
    for (enum_name, entries) in obj {
        let map = out.entry(enum_name.clone()).or_default();
        let Some(entries) = entries.as_object() else {
            continue;
        };
        for (entry, v) in entries {
            let bad = || DictionaryError::BadEnumeration {
                enumeration: enum_name.clone(),
                entry: entry.clone(),
            };
            if let Some(n) = v.as_i64() {
                map.insert(entry.clone(), n);
                continue;
            }
            let range = v.as_array().filter(|a| a.len() == 2).ok_or_else(bad)?;
            let (start, count) = (
                range[0].as_i64().ok_or_else(bad)?,
                range[1].as_i64().ok_or_else(bad)?,
            );
            if !(0..=1 << 20).contains(&count) {
                return Err(bad());
            }
            let root = entry.trim_end_matches(|c: char| c.is_ascii_digit());
            let first: i64 = if root.len() == entry.len() {
                0
            } else {
                entry[root.len()..].parse().map_err(|_| bad())?
            };
            for i in 0..count {
                map.insert(format!("{root}{}", first + i), start + i);
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tiny() -> Dictionary {
        let doc = serde_json::json!({
            "version": "v-test",
            "config": {"CLOCK_FREQ": 16000000, "MCU": "atmega", "X": "12.5"},
            "commands": {"queue_step oid=%c interval=%u count=%hu add=%hi": 22, "neg x=%u": -5},
            "responses": {"big r=%u": 130},
            "enumerations": {"pin": {"PA0": [0, 8], "gpio3": [40, 2], "LED": 99}}
        });
        Dictionary::from_json(&doc).unwrap()
    }

    #[test]
    fn ids_names_and_constants() {
        let d = tiny();
        assert_eq!(d.version(), "v-test");
        assert_eq!(d.clock_freq_hz(), Some(16e6));
        assert_eq!(d.constant_f64("X").unwrap(), Some(12.5));
        assert!(d.constant_f64("MCU").is_err());
        assert_eq!(d.format_by_id(22).unwrap().name, "queue_step");
        assert_eq!(d.format_by_id(-5).unwrap().name, "neg");
        assert_eq!(d.format_by_id(130).unwrap().name, "big");
        assert_eq!(d.format_by_id(1).unwrap().name, "identify");
        assert!(d.format_by_id(23).is_none());
        assert!(d.format_by_id(131).is_none());
        assert_eq!(d.format_by_name("neg").unwrap().id, -5);
    }

    #[test]
    fn enumeration_ranges_expand_from_the_trailing_number() {
        let d = tiny();
        assert_eq!(d.enumeration_value("pin", "PA0"), Some(0));
        assert_eq!(d.enumeration_value("pin", "PA7"), Some(7));
        assert_eq!(d.enumeration_value("pin", "PA8"), None);
        assert_eq!(d.enumeration_value("pin", "gpio4"), Some(41));
        assert_eq!(d.enumeration_value("pin", "gpio2"), None);
        assert_eq!(d.enumeration_value("pin", "LED"), Some(99));
        assert_eq!(d.enumeration_names("pin", 41), ["gpio4"]);
    }

    #[test]
    fn duplicate_ids_and_compressed_input_are_errors() {
        let doc = serde_json::json!({"commands": {"a": 3, "b": 3}, "responses": {}});
        assert!(matches!(
            Dictionary::from_json(&doc),
            Err(DictionaryError::DuplicateId { id: 3, .. })
        ));
        let doc = serde_json::json!({"commands": {}});
        assert!(matches!(
            Dictionary::from_json(&doc),
            Err(DictionaryError::MissingSection("responses"))
        ));
        #[cfg(not(feature = "zlib"))]
        assert!(matches!(
            Dictionary::from_bytes(&[0x78, 0x9C, 1, 2]),
            Err(DictionaryError::Compressed)
        ));
        assert!(matches!(
            Dictionary::from_bytes(b"{\"commands\""),
            Err(DictionaryError::Json(_))
        ));
    }
}
