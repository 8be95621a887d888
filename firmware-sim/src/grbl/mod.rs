//! The grbl dialect: grbl 1.1's planner, arcs and step generator (`planner.c`,
//! `motion_control.c`, `stepper.c`, `gcode.c`), with its `config.h` defaults
//! ([`GrblConfig`]).
//!
//! The chain: G-code semantics, error 33 and arcs ([`firmware`], [`arcs`]) → junction
//! deviation and the look-ahead queue (shared with [`crate::marlin`], whose planner grbl's
//! is the ancestor of) → the segment buffer at `ACCELERATION_TICKS_PER_SECOND` and the AMASS
//! Bresenham ISR ([`stepper`]) → the same [`crate::EventSink`] as every dialect.

pub mod arcs;
pub mod config;
pub mod firmware;
pub mod stepper;

pub use arcs::GrblArc;
pub use config::GrblConfig;
pub use firmware::{GrblFirmware, GrblStats};
