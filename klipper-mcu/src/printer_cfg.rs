//! A reader of Klipper `printer.cfg` files: sections, options, includes, typed getters.
//!
//! It follows what `klippy/configfile.py` does on top of Python's `RawConfigParser`:
//!
//! - `[section name]` headers; the name is kept as written (case-sensitive). A section that
//!   appears twice, in one file or across includes, is one section: later options are added
//!   to it and a repeated option replaces the earlier value.
//! - `key: value` or `key = value` (the first `:` or `=` splits); keys are case-insensitive
//!   (stored lower-case), values are trimmed.
//! - A line indented deeper than its option's line continues that option's value (joined
//!   with `\n`; blank lines between continuation lines are kept, trailing ones dropped).
//! - `#` starts a comment anywhere on a line (klippy strips it before parsing); `;` starts a
//!   comment at the start of a line or after whitespace.
//! - `[include PATTERN]` reads the file(s) relative to the including file's folder, in
//!   place; `*`, `?` and `[…]` wildcards in the file name match sorted, and a pattern without
//!   wildcards must name an existing file. Including a file that is already being read is an
//!   error.
//! - The `#*# <---- SAVE_CONFIG ---->` block at the end of the main file is read as config
//!   after everything else (its values win), with the `#*#` prefixes removed.
//!
//! Every value remembers its file and line, so a getter's error names file, section and key.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::pin::PinDesc;

const SAVE_CONFIG_MARKER: &str = "#*# <---------------------- SAVE_CONFIG ---------------------->";

/// An error reading a printer.cfg or reading a value from it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{file}:{line}: {message}")]
    Syntax {
        file: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{file}:{line}: include file `{pattern}` does not exist")]
    IncludeNotFound {
        file: PathBuf,
        line: usize,
        pattern: String,
    },
    #[error("{file}:{line}: recursive include of `{included}`")]
    RecursiveInclude {
        file: PathBuf,
        line: usize,
        included: PathBuf,
    },
    #[error("no section [{section}]")]
    MissingSection { section: String },
    #[error("{file}: section [{section}] has no option `{key}`")]
    MissingOption {
        file: PathBuf,
        section: String,
        key: String,
    },
    #[error("{file}:{line}: [{section}] {key} = `{value}` is not {expected}")]
    BadValue {
        file: PathBuf,
        line: usize,
        section: String,
        key: String,
        value: String,
        expected: &'static str,
    },
}

/// One option value and where it was written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ConfigValue {
    pub value: String,
    /// Index into [`PrinterConfig::files`].
    pub file: usize,
    /// 1-based line of the `key:` line.
    pub line: usize,
}

/// One (merged) section.
#[derive(Debug, Clone, Default)]
pub struct Section {
    name: String,
    file: usize,
    /// (lower-case key, value), in first-appearance order.
    options: Vec<(String, ConfigValue)>,
}

impl Section {
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The options, in the order they first appeared.
    pub fn options(&self) -> impl Iterator<Item = (&str, &ConfigValue)> {
        self.options.iter().map(|(k, v)| (k.as_str(), v))
    }
    /// The value of `key` (case-insensitive).
    pub fn get(&self, key: &str) -> Option<&ConfigValue> {
        let key = key.to_ascii_lowercase();
        self.options.iter().find(|(k, _)| *k == key).map(|(_, v)| v)
    }
}

/// A parsed printer.cfg with its includes.
#[derive(Debug, Clone, Default)]
pub struct PrinterConfig {
    sections: Vec<Section>,
    index: HashMap<String, usize>,
    files: Vec<PathBuf>,
}

/// Parser state of one file.
struct Cursor {
    section: Option<usize>,
    /// (section, option index, indent of the option line, blank lines pending).
    option: Option<(usize, usize, usize, usize)>,
}

impl PrinterConfig {
    /// Reads `path` and everything it includes.
    pub fn from_path(path: impl AsRef<Path>) -> Result<PrinterConfig, ConfigError> {
        let path = path.as_ref();
        let text = read(path)?;
        PrinterConfig::from_str_at(&text, path)
    }

    /// Parses `text` as if read from `path` (includes are resolved relative to its folder).
    pub fn from_str_at(text: &str, path: &Path) -> Result<PrinterConfig, ConfigError> {
        let mut cfg = PrinterConfig::default();
        let (regular, autosave) = split_autosave(text);
        let mut stack = vec![canonical(path)];
        cfg.parse_file(&regular, path, &mut stack)?;
        if let Some(autosave) = autosave {
            cfg.parse_file(&autosave, path, &mut stack)?;
        }
        Ok(cfg)
    }

    fn parse_file(
        &mut self,
        text: &str,
        path: &Path,
        stack: &mut Vec<PathBuf>,
    ) -> Result<(), ConfigError> {
        let file = self.files.len();
        self.files.push(path.to_path_buf());
        let syntax = |line: usize, message: String| ConfigError::Syntax {
            file: path.to_path_buf(),
            line,
            message,
        };
        let mut cur = Cursor {
            section: None,
            option: None,
        };
        for (i, raw) in text.lines().enumerate() {
            let line_no = i + 1;
            let line = strip_comments(raw);
            let stripped = line.trim();
            if stripped.is_empty() {
                if let Some(o) = cur.option.as_mut() {
                    o.3 += 1;
                }
                continue;
            }
            let indent = line.len() - line.trim_start().len();
            if let Some((s, o, opt_indent, blanks)) = cur.option {
                if indent > opt_indent {
                    let v = &mut self.sections[s].options[o].1.value;
                    // RawConfigParser joins the lines with `\n`, blank ones included.
                    for _ in 0..=blanks {
                        v.push('\n');
                    }
                    v.push_str(stripped);
                    cur.option = Some((s, o, opt_indent, 0));
                    continue;
                }
            }
            cur.option = None;
            if let Some(rest) = stripped.strip_prefix('[') {
                let Some(end) = rest.rfind(']') else {
                    return Err(syntax(
                        line_no,
                        format!("section header without `]`: {stripped}"),
                    ));
                };
                let name = &rest[..end];
                if name.is_empty() {
                    return Err(syntax(line_no, "empty section name".into()));
                }
                if let Some(pattern) = name.strip_prefix("include ") {
                    self.include(pattern.trim(), path, line_no, stack)?;
                    cur.section = None;
                    continue;
                }
                cur.section = Some(self.section_index(name, file));
                continue;
            }
            let Some(split) = stripped.find([':', '=']) else {
                return Err(syntax(
                    line_no,
                    format!("expected `key: value`, found `{stripped}`"),
                ));
            };
            let key = stripped[..split].trim().to_ascii_lowercase();
            if key.is_empty() {
                return Err(syntax(line_no, "option without a name".into()));
            }
            let Some(s) = cur.section else {
                return Err(syntax(
                    line_no,
                    format!("option `{key}` outside any section"),
                ));
            };
            let value = ConfigValue {
                value: stripped[split + 1..].trim().to_string(),
                file,
                line: line_no,
            };
            let options = &mut self.sections[s].options;
            let o = match options.iter().position(|(k, _)| *k == key) {
                Some(o) => {
                    options[o].1 = value;
                    o
                }
                None => {
                    options.push((key, value));
                    options.len() - 1
                }
            };
            cur.option = Some((s, o, indent, 0));
        }
        Ok(())
    }

    fn include(
        &mut self,
        pattern: &str,
        from: &Path,
        line: usize,
        stack: &mut Vec<PathBuf>,
    ) -> Result<(), ConfigError> {
        let dir = from.parent().unwrap_or(Path::new("."));
        let full = dir.join(pattern);
        let has_magic = pattern.contains(['*', '?', '[']);
        let paths = if has_magic {
            glob_file_names(&full).map_err(|source| ConfigError::Io {
                path: full.clone(),
                source,
            })?
        } else if full.is_file() {
            vec![full.clone()]
        } else {
            return Err(ConfigError::IncludeNotFound {
                file: from.to_path_buf(),
                line,
                pattern: pattern.to_string(),
            });
        };
        for p in paths {
            let canon = canonical(&p);
            if stack.contains(&canon) {
                return Err(ConfigError::RecursiveInclude {
                    file: from.to_path_buf(),
                    line,
                    included: p,
                });
            }
            let text = read(&p)?;
            stack.push(canon);
            self.parse_file(&text, &p, stack)?;
            stack.pop();
        }
        Ok(())
    }

    fn section_index(&mut self, name: &str, file: usize) -> usize {
        if let Some(&i) = self.index.get(name) {
            return i;
        }
        self.sections.push(Section {
            name: name.to_string(),
            file,
            options: Vec::new(),
        });
        self.index.insert(name.to_string(), self.sections.len() - 1);
        self.sections.len() - 1
    }

    /// The sections, in the order they first appeared.
    pub fn sections(&self) -> &[Section] {
        &self.sections
    }

    /// The section called `name` (exact spelling).
    pub fn section(&self, name: &str) -> Option<&Section> {
        self.index.get(name).map(|&i| &self.sections[i])
    }

    pub fn has_section(&self, name: &str) -> bool {
        self.index.contains_key(name)
    }

    /// Every file read, the main one first.
    pub fn files(&self) -> &[PathBuf] {
        &self.files
    }

    /// The raw value of `key` in `section`, `None` if either is missing.
    pub fn get_opt(&self, section: &str, key: &str) -> Option<&ConfigValue> {
        self.section(section)?.get(key)
    }

    fn get_value(&self, section: &str, key: &str) -> Result<&ConfigValue, ConfigError> {
        let s = self
            .section(section)
            .ok_or_else(|| ConfigError::MissingSection {
                section: section.to_string(),
            })?;
        s.get(key).ok_or_else(|| ConfigError::MissingOption {
            file: self.files[s.file].clone(),
            section: section.to_string(),
            key: key.to_string(),
        })
    }

    fn bad(
        &self,
        section: &str,
        key: &str,
        v: &ConfigValue,
        expected: &'static str,
    ) -> ConfigError {
        ConfigError::BadValue {
            file: self.files[v.file].clone(),
            line: v.line,
            section: section.to_string(),
            key: key.to_string(),
            value: v.value.clone(),
            expected,
        }
    }

    /// The text of `key` in `section`.
    pub fn get_str(&self, section: &str, key: &str) -> Result<&str, ConfigError> {
        Ok(&self.get_value(section, key)?.value)
    }

    /// `key` as a finite number (`40`, `0.0125`, `1e3`).
    pub fn get_f64(&self, section: &str, key: &str) -> Result<f64, ConfigError> {
        let v = self.get_value(section, key)?;
        v.value
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| self.bad(section, key, v, "a finite number"))
    }

    /// `key` as a number, or `default` when the option is absent (a present but malformed
    /// value is still an error).
    pub fn get_f64_or(&self, section: &str, key: &str, default: f64) -> Result<f64, ConfigError> {
        match self.get_opt(section, key) {
            None => Ok(default),
            Some(_) => self.get_f64(section, key),
        }
    }

    /// `key` as a decimal integer.
    pub fn get_i64(&self, section: &str, key: &str) -> Result<i64, ConfigError> {
        let v = self.get_value(section, key)?;
        v.value
            .parse::<i64>()
            .map_err(|_| self.bad(section, key, v, "an integer"))
    }

    /// `key` as a boolean: `true/yes/on/1` or `false/no/off/0`, any case.
    pub fn get_bool(&self, section: &str, key: &str) -> Result<bool, ConfigError> {
        let v = self.get_value(section, key)?;
        match v.value.to_ascii_lowercase().as_str() {
            "1" | "yes" | "true" | "on" => Ok(true),
            "0" | "no" | "false" | "off" => Ok(false),
            _ => Err(self.bad(
                section,
                key,
                v,
                "a boolean (true/false, yes/no, on/off, 1/0)",
            )),
        }
    }

    /// `key` as a pin description (`^!mcu:gpio12`).
    pub fn get_pin(&self, section: &str, key: &str) -> Result<PinDesc, ConfigError> {
        let v = self.get_value(section, key)?;
        PinDesc::parse(&v.value)
            .map_err(|_| self.bad(section, key, v, "a pin ([^|~][!][chip:]pin)"))
    }
}

fn read(path: &Path) -> Result<String, ConfigError> {
    std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
        path: path.to_path_buf(),
        source,
    })
}

fn canonical(path: &Path) -> PathBuf {
    std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())
}

/// Splits off the SAVE_CONFIG block: lines after the marker, `#*#` prefix and one space
/// removed.
fn split_autosave(text: &str) -> (String, Option<String>) {
    let Some(at) = text.find(SAVE_CONFIG_MARKER) else {
        return (text.to_string(), None);
    };
    let regular = text[..at].to_string();
    let mut auto = String::new();
    // Keep line numbers aligned with the file: the marker line and the regular part become
    // blank lines.
    for _ in text[..at].lines() {
        auto.push('\n');
    }
    for line in text[at..].lines().skip(1) {
        let l = line.trim_start();
        let l = l
            .strip_prefix("#*#")
            .map_or("", |r| r.strip_prefix(' ').unwrap_or(r));
        auto.push_str(l);
        auto.push('\n');
    }
    (regular, Some(auto))
}

/// Removes `#` comments (anywhere) and `;` comments (at line start or after whitespace).
fn strip_comments(line: &str) -> &str {
    let line = match line.find('#') {
        Some(p) => &line[..p],
        None => line,
    };
    let bytes = line.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        if b == b';' && (i == 0 || bytes[i - 1].is_ascii_whitespace()) {
            return &line[..i];
        }
    }
    line
}

/// The files matching `pattern`'s file-name wildcards in its folder, sorted.
fn glob_file_names(pattern: &Path) -> std::io::Result<Vec<PathBuf>> {
    let dir = pattern.parent().unwrap_or(Path::new("."));
    let name = pattern.file_name().and_then(|n| n.to_str()).unwrap_or("");
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        if let Some(n) = entry.file_name().to_str() {
            if entry.path().is_file() && wildcard_match(name.as_bytes(), n.as_bytes()) {
                out.push(entry.path());
            }
        }
    }
    out.sort();
    Ok(out)
}

/// Shell-style match of `*`, `?` and `[abc]` / `[a-z]` / `[!a]` classes.
fn wildcard_match(pattern: &[u8], name: &[u8]) -> bool {
    match pattern.first() {
        None => name.is_empty(),
        Some(b'*') => (0..=name.len()).any(|k| wildcard_match(&pattern[1..], &name[k..])),
        Some(b'?') => !name.is_empty() && wildcard_match(&pattern[1..], &name[1..]),
        Some(b'[') => {
            let Some(close) = pattern
                .iter()
                .skip(2)
                .position(|&c| c == b']')
                .map(|p| p + 2)
            else {
                return name.first() == Some(&b'[') && wildcard_match(&pattern[1..], &name[1..]);
            };
            let Some(&c) = name.first() else { return false };
            let mut class = &pattern[1..close];
            let negate = matches!(class.first(), Some(b'!') | Some(b'^'));
            if negate {
                class = &class[1..];
            }
            let mut hit = false;
            let mut i = 0;
            while i < class.len() {
                if i + 2 < class.len() && class[i + 1] == b'-' {
                    hit |= (class[i]..=class[i + 2]).contains(&c);
                    i += 3;
                } else {
                    hit |= class[i] == c;
                    i += 1;
                }
            }
            hit != negate && wildcard_match(&pattern[close + 1..], &name[1..])
        }
        Some(&p) => name.first() == Some(&p) && wildcard_match(&pattern[1..], &name[1..]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> PrinterConfig {
        PrinterConfig::from_str_at(text, Path::new("/nonexistent/printer.cfg")).unwrap()
    }

    #[test]
    fn keys_values_comments_and_continuations() {
        let c = parse(
            "# header\n[stepper_x]\nstep_pin: gpio0   # trailing\nDir_Pin = !gpio1 ; inline\n\
             rotation_distance:40\n; full-line\n[gcode_macro G28]\ngcode:\n  G28.1\n\n  M400 ;x\n\
             [stepper_x]\nmicrosteps: 16\nstep_pin: gpio9\n",
        );
        assert_eq!(
            c.get_str("stepper_x", "step_pin").unwrap(),
            "gpio9",
            "later value wins"
        );
        assert_eq!(c.get_str("stepper_x", "dir_pin").unwrap(), "!gpio1");
        assert_eq!(
            c.get_str("stepper_x", "DIR_PIN").unwrap(),
            "!gpio1",
            "keys are case-insensitive"
        );
        assert_eq!(c.get_f64("stepper_x", "rotation_distance").unwrap(), 40.0);
        assert_eq!(c.get_i64("stepper_x", "microsteps").unwrap(), 16);
        assert_eq!(
            c.get_str("gcode_macro G28", "gcode").unwrap(),
            "\nG28.1\n\nM400"
        );
        assert_eq!(c.sections().len(), 2, "duplicate section merged");
        assert!(c.get_pin("stepper_x", "dir_pin").unwrap().invert);
    }

    #[test]
    fn getter_errors_name_file_section_and_key() {
        let c = parse("[printer]\nmax_velocity: fast\nenabled: maybe\n");
        let e = c
            .get_f64("printer", "max_velocity")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("printer.cfg:2")
                && e.contains("[printer] max_velocity")
                && e.contains("fast"),
            "{e}"
        );
        let e = c.get_f64("printer", "max_accel").unwrap_err().to_string();
        assert!(
            e.contains("printer.cfg") && e.contains("[printer]") && e.contains("max_accel"),
            "{e}"
        );
        assert!(matches!(
            c.get_f64("extruder", "x"),
            Err(ConfigError::MissingSection { .. })
        ));
        assert!(c.get_bool("printer", "enabled").is_err());
        assert_eq!(
            c.get_f64_or("printer", "max_accel", 3000.0).unwrap(),
            3000.0
        );
        assert!(c.get_f64_or("printer", "max_velocity", 1.0).is_err());
    }

    #[test]
    fn syntax_errors_have_lines() {
        let bad = |t: &str| PrinterConfig::from_str_at(t, Path::new("p.cfg")).unwrap_err();
        assert!(matches!(
            bad("key: 1\n"),
            ConfigError::Syntax { line: 1, .. }
        ));
        assert!(matches!(
            bad("[a]\nnot an option\n"),
            ConfigError::Syntax { line: 2, .. }
        ));
        assert!(matches!(bad("[a\n"), ConfigError::Syntax { line: 1, .. }));
        assert!(matches!(
            bad("[a]\n: v\n"),
            ConfigError::Syntax { line: 2, .. }
        ));
    }

    #[test]
    fn save_config_block_overrides() {
        let c = parse(&format!(
            "[printer]\nmax_accel: 3000\n\n{SAVE_CONFIG_MARKER}\n#*# [printer]\n#*# max_accel = 5000\n#*#\n#*# [input_shaper]\n#*# shaper_freq_x = 48\n"
        ));
        assert_eq!(c.get_f64("printer", "max_accel").unwrap(), 5000.0);
        assert_eq!(c.get_f64("input_shaper", "shaper_freq_x").unwrap(), 48.0);
    }

    #[test]
    fn wildcards() {
        assert!(wildcard_match(b"*.cfg", b"a.cfg"));
        assert!(!wildcard_match(b"*.cfg", b"a.cfgx"));
        assert!(wildcard_match(b"mac?o[0-9].cfg", b"macro7.cfg"));
        assert!(!wildcard_match(b"x[!0-9]", b"x5"));
        assert!(wildcard_match(b"x[!0-9]", b"xa"));
    }
}
