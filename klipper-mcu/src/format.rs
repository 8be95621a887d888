//! Message formats of the data dictionary: `queue_step oid=%c interval=%u count=%hu add=%hi`
//! parsed into a name and typed parameters.

use crate::error::DictionaryError;

/// How one parameter is carried on the wire.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum ParamKind {
    /// `%u`: VLQ, read as `u32`.
    U32,
    /// `%i`: VLQ, read as `i32`.
    I32,
    /// `%hu`: VLQ, read as `u32` as the host does (the MCU keeps 16 bits).
    U16,
    /// `%hi`: VLQ, read as `i32` as the host does (the MCU keeps 16 bits).
    I16,
    /// `%c`: VLQ, read as `u32` as the host does (the MCU keeps 8 bits).
    Byte,
    /// `%s`, `%.*s`, `%*s`: a length byte then that many bytes.
    Bytes,
}

impl ParamKind {
    /// The kind of a `%…` conversion, `None` if Klipper has no such type.
    pub fn from_conversion(conv: &str) -> Option<ParamKind> {
        Some(match conv {
            "%u" => ParamKind::U32,
            "%i" => ParamKind::I32,
            "%hu" => ParamKind::U16,
            "%hi" => ParamKind::I16,
            "%c" => ParamKind::Byte,
            "%s" | "%.*s" | "%*s" => ParamKind::Bytes,
            _ => return None,
        })
    }

    /// Whether the 32-bit pattern is read as a signed number.
    pub fn is_signed(self) -> bool {
        matches!(self, ParamKind::I32 | ParamKind::I16)
    }
}

/// One parameter: its name (`interval`), kind and, when its name ends in the name of a
/// dictionary enumeration (`step_pin` → `pin`), that enumeration.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParamSpec {
    pub name: String,
    pub kind: ParamKind,
    pub enumeration: Option<String>,
}

/// Whether the dictionary lists the message as a command (host → MCU), a response
/// (MCU → host) or a debug `output()` string.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MessageClass {
    Command,
    Response,
    Output,
}

/// One message format of the dictionary.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MessageFormat {
    pub id: i32,
    pub name: String,
    /// The format string as the dictionary writes it.
    pub format: String,
    pub class: MessageClass,
    pub params: Vec<ParamSpec>,
}

impl MessageFormat {
    /// Parses a command or response format: the name, then `name=%conv` words.
    pub fn parse_command(
        id: i32,
        format: &str,
        class: MessageClass,
        enumerations: &[&str],
    ) -> Result<MessageFormat, DictionaryError> {
        let mut words = format.split_whitespace();
        let name = words.next().ok_or_else(|| bad(format, "empty format"))?;
        let mut params = Vec::new();
        for word in words {
            let (pname, conv) = word
                .split_once('=')
                .ok_or_else(|| bad(format, "a parameter without `=`"))?;
            let kind = ParamKind::from_conversion(conv)
                .ok_or_else(|| bad(format, "an unknown `%` conversion"))?;
            // msgproto.py: the first enumeration whose name equals the parameter name or is
            // its `_`-suffix.
            let enumeration = enumerations
                .iter()
                .find(|e| pname == **e || pname.strip_suffix(**e).is_some_and(|p| p.ends_with('_')))
                .map(|e| e.to_string());
            params.push(ParamSpec {
                name: pname.to_string(),
                kind,
                enumeration,
            });
        }
        Ok(MessageFormat {
            id,
            name: name.to_string(),
            format: format.to_string(),
            class,
            params,
        })
    }

    /// Parses a debug `output()` format: printf text whose `%…` conversions are the
    /// parameters (`%%` is a literal percent sign).
    pub fn parse_output(id: i32, format: &str) -> Result<MessageFormat, DictionaryError> {
        let mut params = Vec::new();
        let mut rest = format;
        while let Some(p) = rest.find('%') {
            rest = &rest[p..];
            if rest.starts_with("%%") {
                rest = &rest[2..];
                continue;
            }
            let conv = ["%.*s", "%*s", "%hu", "%hi", "%u", "%i", "%c", "%s"]
                .into_iter()
                .find(|c| rest.starts_with(c))
                .ok_or_else(|| bad(format, "an unknown `%` conversion"))?;
            let kind = ParamKind::from_conversion(conv).expect("listed conversion");
            params.push(ParamSpec {
                name: format!("arg{}", params.len()),
                kind,
                enumeration: None,
            });
            rest = &rest[conv.len()..];
        }
        Ok(MessageFormat {
            id,
            name: "#output".to_string(),
            format: format.to_string(),
            class: MessageClass::Output,
            params,
        })
    }

    /// Index of the parameter called `name`.
    pub fn param_index(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p.name == name)
    }
}

fn bad(format: &str, what: &'static str) -> DictionaryError {
    DictionaryError::BadFormat {
        format: format.to_string(),
        what,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn queue_step_format() {
        let f = MessageFormat::parse_command(
            22,
            "queue_step oid=%c interval=%u count=%hu add=%hi",
            MessageClass::Command,
            &["pin"],
        )
        .unwrap();
        assert_eq!(f.name, "queue_step");
        let kinds: Vec<_> = f.params.iter().map(|p| (p.name.as_str(), p.kind)).collect();
        assert_eq!(
            kinds,
            [
                ("oid", ParamKind::Byte),
                ("interval", ParamKind::U32),
                ("count", ParamKind::U16),
                ("add", ParamKind::I16)
            ]
        );
    }

    #[test]
    fn enumerated_parameters_by_suffix() {
        let f = MessageFormat::parse_command(
            23,
            "config_stepper oid=%c step_pin=%c dir_pin=%c invert_step=%c step_pulse_ticks=%u",
            MessageClass::Command,
            &["pin", "spi_bus"],
        )
        .unwrap();
        assert_eq!(f.params[1].enumeration.as_deref(), Some("pin"));
        assert_eq!(f.params[3].enumeration, None, "invert_step is no pin");
        assert_eq!(f.params[0].enumeration, None);
    }

    #[test]
    fn output_format_and_errors() {
        let f = MessageFormat::parse_output(-40, "bad %u of %%s %.*s").unwrap();
        assert_eq!(f.params.len(), 2);
        assert_eq!(f.params[1].kind, ParamKind::Bytes);
        assert!(MessageFormat::parse_command(1, "x a=%q", MessageClass::Command, &[]).is_err());
        assert!(MessageFormat::parse_command(1, "x a", MessageClass::Command, &[]).is_err());
        assert!(MessageFormat::parse_command(1, "", MessageClass::Command, &[]).is_err());
    }
}
