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
    /// A firmware feature the selected dialect does not simulate.
    Unsupported { line: u32, what: &'static str },
    /// A grbl alarm or error, with grbl's own number and message (`error:33`).
    Grbl {
        line: u32,
        code: u8,
        message: &'static str,
    },
}

impl FirmwareError {
    /// Source line of the command that stopped the run.
    pub fn line(&self) -> u32 {
        match *self {
            FirmwareError::SoftLimit { line, .. }
            | FirmwareError::InvalidTarget { line, .. }
            | FirmwareError::Unsupported { line, .. }
            | FirmwareError::Grbl { line, .. } => line,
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
            FirmwareError::Unsupported { line, what } => write!(f, "line {line}: {what}"),
            FirmwareError::Grbl {
                line,
                code,
                message,
            } => write!(f, "line {line}: grbl error:{code}: {message}"),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for FirmwareError {}
