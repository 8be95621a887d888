//! How many times each command code appeared: a flat table for `G`/`M`/`T` below 1024, a
//! capped map for the rest.

use std::collections::BTreeMap;
use std::fmt;

use crate::command::Code;
use crate::names::{BeyondCap, MAX_NAMES};

/// A command code as counted: `G1`, `M104`, `G29.1`, `T0`, `SET_VELOCITY_LIMIT`.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum CodeKey {
    Word {
        letter: u8,
        number: u32,
        subcode: Option<u8>,
    },
    Extended(String),
}

impl fmt::Display for CodeKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CodeKey::Word {
                letter,
                number,
                subcode,
            } => {
                write!(f, "{}{}", *letter as char, number)?;
                if let Some(s) = subcode {
                    write!(f, ".{s}")?;
                }
                Ok(())
            }
            CodeKey::Extended(name) => f.write_str(name),
        }
    }
}

/// Letters counted in the flat table, and how many numbers each covers.
const FAST_LETTERS: [u8; 3] = [b'G', b'M', b'T'];
const FAST_NUMBERS: usize = 1024;

/// How many times each command code appeared (modal codes such as `G90` included).
#[derive(Debug, Clone)]
pub struct CodeCounts {
    /// `G`/`M`/`T` with number below `FAST_NUMBERS` and no subcode: a flat table, no hashing.
    fast: Vec<u64>,
    /// The rest, at most [`MAX_NAMES`] distinct codes.
    other: BTreeMap<CodeKey, u64>,
    beyond: BeyondCap,
}

impl Default for CodeCounts {
    fn default() -> Self {
        CodeCounts {
            fast: vec![0; FAST_LETTERS.len() * FAST_NUMBERS],
            other: BTreeMap::new(),
            beyond: BeyondCap::default(),
        }
    }
}

impl CodeCounts {
    #[inline]
    pub fn add(&mut self, code: &Code) {
        match code {
            Code::Word {
                letter,
                number,
                subcode: None,
            } if (*number as usize) < FAST_NUMBERS => {
                if let Some(slot) = FAST_LETTERS.iter().position(|l| l == letter) {
                    self.fast[slot * FAST_NUMBERS + *number as usize] += 1;
                    return;
                }
                self.add_other(CodeKey::Word {
                    letter: *letter,
                    number: *number,
                    subcode: None,
                });
            }
            Code::Word {
                letter,
                number,
                subcode,
            } => {
                self.add_other(CodeKey::Word {
                    letter: *letter,
                    number: *number,
                    subcode: *subcode,
                });
            }
            Code::Extended(name) => self.add_other(CodeKey::Extended(name.as_str().to_owned())),
        }
    }

    /// Counts a code of the capped map.
    fn add_other(&mut self, key: CodeKey) {
        if let Some(n) = self.other.get_mut(&key) {
            *n += 1;
        } else if self.other.len() < MAX_NAMES {
            self.other.insert(key, 1);
        } else {
            self.beyond.note(key.to_string().as_bytes());
        }
    }

    /// Every code kept with its count, sorted (`G0`, `G1`, ..., `M104`, ..., extended names).
    pub fn to_map(&self) -> BTreeMap<CodeKey, u64> {
        let mut map = self.other.clone();
        for (slot, letter) in FAST_LETTERS.iter().enumerate() {
            for number in 0..FAST_NUMBERS {
                let n = self.fast[slot * FAST_NUMBERS + number];
                if n > 0 {
                    let key = CodeKey::Word {
                        letter: *letter,
                        number: number as u32,
                        subcode: None,
                    };
                    map.insert(key, n);
                }
            }
        }
        map
    }

    /// The codes not kept once [`MAX_NAMES`] distinct ones are (extended command names,
    /// codes with subcodes or numbers ≥ 1024); [`Self::total`] counts them too.
    pub fn beyond_cap(&self) -> &BeyondCap {
        &self.beyond
    }
    /// Total number of command codes.
    pub fn total(&self) -> u64 {
        self.fast.iter().sum::<u64>() + self.other.values().sum::<u64>() + self.beyond.occurrences
    }
}
