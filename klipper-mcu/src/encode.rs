//! The inverse of the decoder: builds host → MCU streams from message names and values, for
//! tests, fuzzing and synthetic inputs.

use crate::block::{encode_block, BLOCK_MAX, BLOCK_MIN};
use crate::dictionary::Dictionary;
use crate::format::ParamKind;
use crate::vlq;

/// A small data dictionary with the stepper commands (ids as in Klipper's Linux MCU build)
/// and a few others, 50 MHz.
pub const MINIMAL_DICTIONARY_JSON: &str = r#"{
 "version": "minimal-test", "build_versions": "",
 "config": {"CLOCK_FREQ": 50000000},
 "commands": {
  "allocate_oids count=%c": 8,
  "config_stepper oid=%c step_pin=%c dir_pin=%c invert_step=%c step_pulse_ticks=%u": 23,
  "queue_step oid=%c interval=%u count=%hu add=%hi": 22,
  "set_next_step_dir oid=%c dir=%c": 21,
  "reset_step_clock oid=%c clock=%u": 20,
  "stepper_get_position oid=%c": 19,
  "queue_digital_out oid=%c clock=%u on_ticks=%u": 15,
  "debug_ping data=%*s": 10
 },
 "responses": {"stepper_position oid=%c pos=%i": -1, "clock clock=%u": -5},
 "enumerations": {"pin": {"gpio0": [0, 32]}}
}"#;

/// Why a message cannot be encoded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum EncodeError {
    #[error("no message `{0}` in the dictionary")]
    UnknownMessage(String),
    #[error("`{name}` takes {expected} values, {given} given")]
    Arity {
        name: String,
        expected: usize,
        given: usize,
    },
    #[error("`{name}` parameter {index} is a buffer; use `push_bytes`")]
    NotAnInteger { name: String, index: usize },
    #[error("`{name}` value {value} is not a 32-bit integer")]
    OutOfRange { name: String, value: i64 },
    #[error("message of {0} bytes does not fit in a block")]
    TooLong(usize),
}

/// Packs messages into blocks (up to 59 payload bytes each, sequence numbers counting up)
/// the way klippy's serial queue does.
#[derive(Debug)]
pub struct StreamWriter<'d> {
    dict: &'d Dictionary,
    out: Vec<u8>,
    payload: Vec<u8>,
    seq: u8,
}

impl<'d> StreamWriter<'d> {
    pub fn new(dict: &'d Dictionary) -> Self {
        StreamWriter {
            dict,
            out: Vec::new(),
            payload: Vec::new(),
            seq: 1,
        }
    }

    /// Appends message `name` with integer parameters `values`.
    pub fn push(&mut self, name: &str, values: &[i64]) -> Result<&mut Self, EncodeError> {
        let f = self
            .dict
            .format_by_name(name)
            .ok_or_else(|| EncodeError::UnknownMessage(name.to_string()))?;
        if f.params.len() != values.len() {
            return Err(EncodeError::Arity {
                name: name.to_string(),
                expected: f.params.len(),
                given: values.len(),
            });
        }
        let mut msg = Vec::new();
        vlq::encode(i64::from(f.id), &mut msg);
        for (i, (p, &v)) in f.params.iter().zip(values).enumerate() {
            if p.kind == ParamKind::Bytes {
                return Err(EncodeError::NotAnInteger {
                    name: name.to_string(),
                    index: i,
                });
            }
            if !(-(1i64 << 31)..(1i64 << 32)).contains(&v) {
                return Err(EncodeError::OutOfRange {
                    name: name.to_string(),
                    value: v,
                });
            }
            vlq::encode(v, &mut msg);
        }
        self.push_raw(&msg)?;
        Ok(self)
    }

    /// Appends already-encoded message bytes (kept within one block).
    pub fn push_raw(&mut self, msg: &[u8]) -> Result<&mut Self, EncodeError> {
        let max = BLOCK_MAX - BLOCK_MIN;
        if msg.len() > max {
            return Err(EncodeError::TooLong(msg.len()));
        }
        if self.payload.len() + msg.len() > max {
            self.flush();
        }
        self.payload.extend_from_slice(msg);
        Ok(self)
    }

    /// Ends the current block.
    pub fn flush(&mut self) -> &mut Self {
        if !self.payload.is_empty() {
            encode_block(self.seq, &self.payload, &mut self.out);
            self.seq = (self.seq + 1) & 0x0F;
            self.payload.clear();
        }
        self
    }

    /// The stream.
    pub fn finish(mut self) -> Vec<u8> {
        self.flush();
        self.out
    }
}
