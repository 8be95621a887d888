//! MCU clocks: 32-bit on the wire, 64-bit here; the unwrap rules and Klipper's ordering bound.
//!
//! The MCU counts time in 32-bit ticks that wrap every 2³² ticks (85.9 s at 50 MHz). Relative
//! quantities (`queue_step` intervals) are exact as they are; absolute ones
//! (`reset_step_clock`) carry the low 32 bits only and are placed at the 64-bit value nearest
//! to a reference: the largest *request clock* seen in the stream so far. Klipper's
//! serial queue sends messages ordered by request clock to within [`CLOCK_DIFF_MAX`]
//! (`stepcompress.c`), far less than 2³¹ ticks, so "nearest" is unambiguous.

/// Ticks by which the stream may go back in request clock (`stepcompress.c`: 3 · 2²⁸,
/// 16.1 s at 50 MHz); also the interval from which a lone step is queued with its own time
/// as request clock.
pub const CLOCK_DIFF_MAX: u64 = 3 << 28;

/// Half the 32-bit clock range: the unwrap tolerance.
pub const HALF_WRAP: u64 = 1 << 31;
/// The 32-bit clock range.
pub const WRAP: u64 = 1 << 32;

/// The 64-bit clock nearest to `reference` whose low 32 bits are `clock32`.
///
/// On a tie (exactly 2³¹ away on both sides) the earlier one is taken, as the reference
/// decoder's `min` over the candidates does; no candidate below zero is considered.
pub fn unwrap_near(clock32: u32, reference: u64) -> u64 {
    let mid = (reference & !(WRAP - 1)) | u64::from(clock32);
    if mid >= reference + HALF_WRAP && mid >= WRAP {
        mid - WRAP
    } else if mid + HALF_WRAP < reference {
        mid + WRAP
    } else {
        mid
    }
}

/// Moves a lone step's time on by 2³² while it lies more than 2³¹ ticks behind
/// `running_clock`.
///
/// stepcompress sends a step after an idle gap longer than 2³² ticks as a single-step
/// `queue_step` whose interval is the gap truncated to 32 bits (a real MCU is right modulo
/// 2³²). Such a message is queued with its step time as request clock, and the stream is
/// ordered by request clock to within `CLOCK_DIFF_MAX`, so a step that would land more than
/// 2³¹ ticks behind the stream is a truncated one.
pub fn unwrap_far_step(step_clock: u64, running_clock: u64) -> u64 {
    let mut t = step_clock;
    while running_clock.saturating_sub(t) > HALF_WRAP {
        t += WRAP;
    }
    t
}

/// Formats `clock` as seconds with 8 decimals (`480.62880400`), the trace format.
///
/// Exact when 10⁸ is a multiple of `clock_freq` (50 MHz: one tick = 2·10⁻⁸ s); otherwise the
/// fraction is rounded to the nearest 10⁻⁸ s, ties up.
pub fn write_time_s(
    out: &mut impl std::fmt::Write,
    clock: u64,
    clock_freq: u64,
) -> std::fmt::Result {
    let mut secs = clock / clock_freq;
    let rem = u128::from(clock % clock_freq);
    let freq = u128::from(clock_freq);
    let mut frac = (rem * 100_000_000 + freq / 2) / freq;
    if frac >= 100_000_000 {
        secs += 1;
        frac -= 100_000_000;
    }
    write!(out, "{secs}.{frac:08}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_unwrap() {
        assert_eq!(unwrap_near(100, 0), 100);
        assert_eq!(
            unwrap_near(0xFFFF_FFF0, 5),
            0xFFFF_FFF0,
            "no candidate below zero"
        );
        assert_eq!(unwrap_near(5, 0xFFFF_FFF0), WRAP + 5);
        assert_eq!(unwrap_near(0xFFFF_FFF0, WRAP + 5), 0xFFFF_FFF0);
        assert_eq!(unwrap_near(7, 3 * WRAP + 9), 3 * WRAP + 7);
        // Ties: exactly 2^31 away on both sides → the earlier candidate.
        assert_eq!(unwrap_near(0, WRAP + HALF_WRAP), WRAP);
        assert_eq!(unwrap_near(HALF_WRAP as u32, WRAP), HALF_WRAP);
    }

    #[test]
    fn far_step_moves_on_by_whole_wraps() {
        let running = 5 * WRAP + 1000;
        assert_eq!(unwrap_far_step(running - 10, running), running - 10);
        assert_eq!(
            unwrap_far_step(running - HALF_WRAP, running),
            running - HALF_WRAP
        );
        assert_eq!(
            unwrap_far_step(running - HALF_WRAP - 1, running),
            running - HALF_WRAP - 1 + WRAP
        );
        assert_eq!(
            unwrap_far_step(running - 2 * WRAP - 5, running),
            running - 5
        );
    }

    #[test]
    fn trace_time_format() {
        let t = |c, f| {
            let mut s = String::new();
            write_time_s(&mut s, c, f).unwrap();
            s
        };
        assert_eq!(t(24_031_440_200, 50_000_000), "480.62880400");
        assert_eq!(t(12_644_338, 50_000_000), "0.25288676");
        assert_eq!(t(1, 16_000_000), "0.00000006"); // 62.5 ns rounds up
        assert_eq!(t(15_999_999, 16_000_000), "0.99999994");
        assert_eq!(t(u64::MAX, 3), "6148914691236517205.00000000");
    }
}
