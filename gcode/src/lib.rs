//! G-code front end: line tokenizer and modal interpreter.
//!
//! The core is `no_std` and allocation-free; the `std` feature adds a streaming reader over any
//! `BufRead`.
#![cfg_attr(not(feature = "std"), no_std)]

pub mod command;

pub use command::*;
