//! Klipper pin descriptions as printer.cfg writes them: `[^|~][!][chip:]name`.

/// A parsed pin description (`klippy/pins.py`, `lookup_pin`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PinDesc {
    /// The MCU the pin is on: `mcu` unless the description has a `chip:` prefix.
    pub chip: String,
    /// The pin name as the MCU's `pin` enumeration spells it (`gpio12`, `PA1`).
    pub pin: String,
    /// `!`: the signal is inverted.
    pub invert: bool,
    /// `^` pull-up (+1), `~` pull-down (−1), neither (0).
    pub pull: i8,
}

/// Why a pin description cannot be parsed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a pin description ([^|~][!][chip:]pin)")]
pub struct PinError(pub String);

impl PinDesc {
    /// Parses `desc` as Klipper does: optional `^` or `~`, then optional `!`, then an
    /// optional `chip:` prefix; spaces around each part are ignored.
    pub fn parse(desc: &str) -> Result<PinDesc, PinError> {
        let mut rest = desc.trim();
        let mut pull = 0;
        if let Some(r) = rest.strip_prefix('^') {
            pull = 1;
            rest = r.trim_start();
        } else if let Some(r) = rest.strip_prefix('~') {
            pull = -1;
            rest = r.trim_start();
        }
        let mut invert = false;
        if let Some(r) = rest.strip_prefix('!') {
            invert = true;
            rest = r.trim_start();
        }
        let (chip, pin) = match rest.split_once(':') {
            Some((c, p)) => (c.trim(), p.trim()),
            None => ("mcu", rest),
        };
        let valid = |s: &str| {
            !s.is_empty() && !s.contains(|c: char| c.is_whitespace() || "^~!:".contains(c))
        };
        if !valid(chip) || !valid(pin) {
            return Err(PinError(desc.to_string()));
        }
        Ok(PinDesc {
            chip: chip.to_string(),
            pin: pin.to_string(),
            invert,
            pull,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn prefixes_and_chips() {
        let p = |s| PinDesc::parse(s).unwrap();
        assert_eq!(
            p("gpio12"),
            PinDesc {
                chip: "mcu".into(),
                pin: "gpio12".into(),
                invert: false,
                pull: 0
            }
        );
        assert_eq!(p("^gpio12").pull, 1);
        assert_eq!(
            p("~!gpio12"),
            PinDesc {
                chip: "mcu".into(),
                pin: "gpio12".into(),
                invert: true,
                pull: -1
            }
        );
        assert!(p(" ! gpio1 ").invert);
        assert_eq!(p("mcu:gpio12").pin, "gpio12");
        assert_eq!(
            p("^!z:PA1"),
            PinDesc {
                chip: "z".into(),
                pin: "PA1".into(),
                invert: true,
                pull: 1
            }
        );
        for bad in ["", "!", "mcu:", "a b", "!^gpio1", "gpio1:x:y"] {
            assert!(PinDesc::parse(bad).is_err(), "{bad:?}");
        }
    }
}
