//! Errors that stop a firmware run; each names the source line.

use crate::kinematics::Axis;

/// Why the firmware stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum FirmwareError {
    /// A move would leave an axis's travel range ([`crate::TravelLimitPolicy::Error`]).
    SoftLimit {
        line: u32,
        axis: Axis,
        /// Machine coordinate the move asked for, mm.
        target_mm: f64,
        min_mm: f64,
        max_mm: f64,
    },
    /// A move with a non-finite coordinate.
    InvalidTarget { line: u32, axis: Axis },
}

impl FirmwareError {
    /// Source line of the command that stopped the run.
    pub fn line(&self) -> u32 {
        match *self {
            FirmwareError::SoftLimit { line, .. } | FirmwareError::InvalidTarget { line, .. } => {
                line
            }
        }
    }
}

impl core::fmt::Display for FirmwareError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match *self {
            FirmwareError::SoftLimit {
                line,
                axis,
                target_mm,
                min_mm,
                max_mm,
            } => write!(
                f,
                "line {line}: soft limit: {} = {target_mm:.3} mm is outside the travel range \
                 [{min_mm}, {max_mm}] mm",
                axis.letter()
            ),
            FirmwareError::InvalidTarget { line, axis } => {
                write!(
                    f,
                    "line {line}: move to a non-finite {} coordinate",
                    axis.name()
                )
            }
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for FirmwareError {}
