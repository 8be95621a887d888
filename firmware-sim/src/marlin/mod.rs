//! The Marlin dialect: Marlin 2.1.x motion (`planner.cpp`, `stepper.cpp`, `G2_G3.cpp`) with
//! its `Configuration.h` / `Configuration_adv.h` defaults ([`MarlinConfig`]).
//!
//! The chain follows Marlin's: G-code semantics, the step grid and the block builder
//! ([`firmware`]) → corner speeds by classic jerk or junction deviation ([`junction`]) → the
//! `BLOCK_BUFFER_SIZE` look-ahead ([`planner`]) → trapezoids → the stepper ISR: the fastest
//! axis timed, the others by Bresenham, multi-stepping above the ISR's rate ([`stepper`]);
//! arcs cut by length ([`arcs`]). Steps go to the same [`crate::EventSink`] as every dialect.

pub mod arcs;
pub mod config;
pub mod firmware;
pub mod junction;
pub mod planner;
pub mod stepper;

pub use arcs::MarlinArc;
pub use config::MarlinConfig;
pub use firmware::{MarlinFirmware, MarlinStats};
