//! stepflex: firmware-in-the-loop motion simulation of stepper-driven deposition machines.
//!
//! The root package joins the stages (`gcode` → `firmware-sim` → channel → `plant` →
//! comparison → report), owns threads, files and the command line. See `docs/ARCHITECTURE.md`.

pub mod cli;
pub mod compare;
pub mod cosim;
pub mod machine;
pub mod paper;
pub mod report;
pub mod summary;
pub mod sweep;
