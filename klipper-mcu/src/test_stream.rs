//! Test helper: a tiny stepper stream builder over the minimal dictionary.

use crate::encode::{StreamWriter, MINIMAL_DICTIONARY_JSON};
use crate::Dictionary;

pub const TINY_DICT: &str = MINIMAL_DICTIONARY_JSON;

/// Messages recorded as (name, values), encoded by `finish`.
#[derive(Debug, Default)]
pub struct Stream {
    msgs: Vec<(&'static str, Vec<i64>)>,
}

impl Stream {
    pub fn config(&mut self, oid: i64, step_pin: i64) -> &mut Self {
        self.msgs
            .push(("config_stepper", vec![oid, step_pin, step_pin + 1, 0, 0]));
        self
    }
    pub fn queue_step(&mut self, oid: i64, interval: i64, count: i64, add: i64) -> &mut Self {
        self.msgs
            .push(("queue_step", vec![oid, interval, count, add]));
        self
    }
    pub fn dir(&mut self, oid: i64, dir: i64) -> &mut Self {
        self.msgs.push(("set_next_step_dir", vec![oid, dir]));
        self
    }
    pub fn reset(&mut self, oid: i64, clock: i64) -> &mut Self {
        self.msgs.push(("reset_step_clock", vec![oid, clock]));
        self
    }
    pub fn finish(&self) -> Vec<u8> {
        let dict = Dictionary::from_bytes(TINY_DICT.as_bytes()).unwrap();
        let mut w = StreamWriter::new(&dict);
        for (n, v) in &self.msgs {
            w.push(n, v).unwrap();
        }
        w.finish()
    }
}
