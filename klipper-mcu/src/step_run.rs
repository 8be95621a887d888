//! Steps as the MCU runs them: one `queue_step` becomes a [`StepRun`] of `count` steps, each
//! a [`StepEvent`].

/// One step: which stepper, when (64-bit MCU clock), which way.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepEvent {
    /// The stepper's MCU object id (see [`StepDecoder::stepper`](crate::StepDecoder::stepper)
    /// for its name).
    pub oid: u8,
    /// MCU clock of the step, ticks since clock 0 of the run.
    pub clock: u64,
    /// `true` when the step increases the stepper position (the dir pin level, flipped when
    /// the printer.cfg `dir_pin` has `!`).
    pub dir: bool,
}

/// The steps of one `queue_step oid interval count add`, with the 64-bit clock resolved.
///
/// Step k (k = 1 ..= count) is at
/// `start_clock + k·interval + add·k(k−1)/2`: the MCU adds `interval` to its clock, steps,
/// then adds `add` to `interval`, `count` times (`src/stepper.c`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepRun {
    pub oid: u8,
    /// The stepper's clock before the run: its previous step, or its `reset_step_clock`.
    pub start_clock: u64,
    /// Ticks from `start_clock` to the first step (after the far-step unwrap, so it may
    /// exceed 2³²).
    pub interval_ticks: u64,
    pub count: u16,
    /// Ticks added to the interval after each step.
    pub add_ticks: i16,
    pub dir: bool,
}

impl StepRun {
    /// Clock of the first step.
    pub fn first_clock(&self) -> u64 {
        self.start_clock + self.interval_ticks
    }

    /// Clock of the last step.
    pub fn last_clock(&self) -> u64 {
        let n = i64::from(self.count);
        let ticks = self.interval_ticks as i64 * n + i64::from(self.add_ticks) * n * (n - 1) / 2;
        (self.start_clock as i64 + ticks) as u64
    }

    /// The steps, in time order.
    pub fn steps(&self) -> StepRunIter {
        StepRunIter {
            oid: self.oid,
            dir: self.dir,
            clock: self.start_clock,
            interval: self.interval_ticks as i64,
            add: i64::from(self.add_ticks),
            remaining: self.count,
        }
    }

    /// Calls `f` for each step, in time order (the tight loop behind
    /// [`StepDecoder::for_each_step`](crate::StepDecoder::for_each_step)).
    #[inline]
    pub fn for_each(&self, mut f: impl FnMut(StepEvent)) {
        let mut clock = self.start_clock as i64;
        let mut interval = self.interval_ticks as i64;
        let add = i64::from(self.add_ticks);
        for _ in 0..self.count {
            clock += interval;
            interval += add;
            f(StepEvent {
                oid: self.oid,
                clock: clock as u64,
                dir: self.dir,
            });
        }
    }
}

/// Iterator over the steps of a [`StepRun`].
#[derive(Debug, Clone)]
pub struct StepRunIter {
    oid: u8,
    dir: bool,
    clock: u64,
    interval: i64,
    add: i64,
    remaining: u16,
}

impl StepRunIter {
    /// Clock of the next step, without taking it.
    #[inline]
    pub fn peek_clock(&self) -> Option<u64> {
        (self.remaining > 0).then(|| self.clock.wrapping_add_signed(self.interval))
    }

    /// Steps left.
    pub fn remaining(&self) -> u16 {
        self.remaining
    }
}

impl Iterator for StepRunIter {
    type Item = StepEvent;

    #[inline]
    fn next(&mut self) -> Option<StepEvent> {
        if self.remaining == 0 {
            return None;
        }
        self.remaining -= 1;
        self.clock = self.clock.wrapping_add_signed(self.interval);
        self.interval += self.add;
        Some(StepEvent {
            oid: self.oid,
            clock: self.clock,
            dir: self.dir,
        })
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (
            usize::from(self.remaining),
            Some(usize::from(self.remaining)),
        )
    }
}

impl ExactSizeIterator for StepRunIter {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_form_equals_the_mcu_loop() {
        let run = StepRun {
            oid: 3,
            start_clock: 1000,
            interval_ticks: 500,
            count: 40,
            add_ticks: -7,
            dir: true,
        };
        let steps: Vec<u64> = run.steps().map(|s| s.clock).collect();
        assert_eq!(steps.len(), 40);
        assert_eq!(steps[0], run.first_clock());
        assert_eq!(*steps.last().unwrap(), run.last_clock());
        // clock += interval; step; interval += add
        let (mut c, mut iv) = (1000i64, 500i64);
        for s in &steps {
            c += iv;
            assert_eq!(*s as i64, c);
            iv -= 7;
        }
        let mut via_for_each = Vec::new();
        run.for_each(|e| via_for_each.push(e.clock));
        assert_eq!(via_for_each, steps);
    }
}
