//! Timer ticks: the firmware's only clock, an integer count at the profile's `timer_hz`.

use crate::math;

/// A time or duration in timer ticks (at [`crate::MachineConfig::timer_hz`]).
///
/// The firmware never reads a wall clock; every instant it produces is a `Ticks`. Conversions
/// from seconds round to the nearest tick (half up); conversions to seconds are exact up to
/// `f64` precision.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Ticks(pub u64);

impl Ticks {
    pub const ZERO: Ticks = Ticks(0);

    /// Nearest tick to `seconds` (half up), saturating at 0 for negative times.
    pub fn from_seconds_rounded(seconds: f64, timer_hz: u32) -> Ticks {
        Ticks::from_fractional_rounded(seconds * timer_hz as f64)
    }

    /// Nearest tick to a fractional tick count (half up), saturating at 0.
    #[inline(always)]
    pub fn from_fractional_rounded(ticks: f64) -> Ticks {
        if ticks <= 0.0 {
            Ticks(0)
        } else if ticks < 4.0e18 {
            // Truncation is floor for non-negative values; no `floor` call.
            Ticks((ticks + 0.5) as i64 as u64)
        } else {
            Ticks(math::round_half_up(ticks) as u64)
        }
    }

    /// Smallest whole number of ticks not shorter than `nanoseconds` (rounds up, so that a
    /// minimum pulse width or set-up time is never shortened).
    pub fn from_nanos_ceil(nanoseconds: u32, timer_hz: u32) -> Ticks {
        let num = nanoseconds as u64 * timer_hz as u64;
        Ticks(num.div_ceil(1_000_000_000))
    }

    /// This instant in seconds.
    pub fn as_seconds(self, timer_hz: u32) -> f64 {
        self.0 as f64 / timer_hz as f64
    }
}

impl core::ops::Add for Ticks {
    type Output = Ticks;
    fn add(self, rhs: Ticks) -> Ticks {
        Ticks(self.0 + rhs.0)
    }
}

impl core::ops::Sub for Ticks {
    type Output = Ticks;
    /// Saturating difference (a duration is never negative).
    fn sub(self, rhs: Ticks) -> Ticks {
        Ticks(self.0.saturating_sub(rhs.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversions_round_as_documented() {
        assert_eq!(
            Ticks::from_seconds_rounded(1.0, 1_000_000),
            Ticks(1_000_000)
        );
        assert_eq!(Ticks::from_seconds_rounded(0.0000014, 1_000_000), Ticks(1));
        assert_eq!(Ticks::from_seconds_rounded(0.0000015, 1_000_000), Ticks(2));
        assert_eq!(Ticks::from_seconds_rounded(-3.0, 1_000_000), Ticks(0));
        assert_eq!(Ticks::from_nanos_ceil(2_000, 1_000_000), Ticks(2));
        assert_eq!(Ticks::from_nanos_ceil(2_001, 1_000_000), Ticks(3));
        assert_eq!(Ticks(1_500_000).as_seconds(1_000_000), 1.5);
    }
}
