//! STEP/DIR(/ENABLE) driver over `embedded_hal::digital::OutputPin`: the hardware seam.
//!
//! One [`StepDirPins`] per motor. For each step event it drives, in this order:
//! DIR to the new level (only when the direction changes) and waits the direction set-up
//! time; STEP high; waits the minimum pulse width; STEP low. Waiting goes through
//! `embedded_hal::delay::DelayNs`, so the same code runs against a microcontroller timer, a
//! simulated clock or a checking mock. The step generator has already spaced the events so
//! that these waits fit between them.

use crate::config::AxisConfig;
use crate::events::Direction;
use embedded_hal::delay::DelayNs;
use embedded_hal::digital::{ErrorType, OutputPin};

/// An absent pin (for a driver without ENABLE); every operation succeeds and does nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoPin;

impl ErrorType for NoPin {
    type Error = core::convert::Infallible;
}

impl OutputPin for NoPin {
    fn set_low(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
    fn set_high(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}

/// Which pin failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PinError<S, D, E> {
    Step(S),
    Dir(D),
    Enable(E),
}

/// Error type of a [`StepDirPins`] over pins `S`, `D`, `E`.
pub type StepDirError<S, D, E> =
    PinError<<S as ErrorType>::Error, <D as ErrorType>::Error, <E as ErrorType>::Error>;

/// STEP, DIR and optional ENABLE pins of one motor driver (ENABLE active low, as on A4988,
/// DRV8825 and TMC drivers).
#[derive(Debug)]
pub struct StepDirPins<S, D, E = NoPin> {
    step: S,
    dir: D,
    enable: Option<E>,
    current: Option<Direction>,
    pulse_ns: u32,
    dir_setup_ns: u32,
    invert_dir: bool,
}

impl<S: OutputPin, D: OutputPin> StepDirPins<S, D, NoPin> {
    /// A driver without ENABLE pin, with the timing of `axis`.
    pub fn new(step: S, dir: D, axis: &AxisConfig) -> Self {
        StepDirPins {
            step,
            dir,
            enable: None,
            current: None,
            pulse_ns: axis.min_pulse_ns,
            dir_setup_ns: axis.dir_setup_ns,
            invert_dir: axis.invert_dir,
        }
    }
}

impl<S: OutputPin, D: OutputPin, E: OutputPin> StepDirPins<S, D, E> {
    /// A driver with an ENABLE pin (active low), with the timing of `axis`.
    pub fn with_enable(step: S, dir: D, enable: E, axis: &AxisConfig) -> Self {
        StepDirPins {
            step,
            dir,
            enable: Some(enable),
            current: None,
            pulse_ns: axis.min_pulse_ns,
            dir_setup_ns: axis.dir_setup_ns,
            invert_dir: axis.invert_dir,
        }
    }

    /// Energise the motor (ENABLE low).
    pub fn enable(&mut self) -> Result<(), StepDirError<S, D, E>> {
        match self.enable.as_mut() {
            Some(pin) => pin.set_low().map_err(PinError::Enable),
            None => Ok(()),
        }
    }

    /// Release the motor (ENABLE high).
    pub fn disable(&mut self) -> Result<(), StepDirError<S, D, E>> {
        match self.enable.as_mut() {
            Some(pin) => pin.set_high().map_err(PinError::Enable),
            None => Ok(()),
        }
    }

    /// One step in `direction`: DIR (if changed) + set-up wait, STEP high, pulse wait, STEP low.
    pub fn step<T: DelayNs>(
        &mut self,
        direction: Direction,
        delay: &mut T,
    ) -> Result<(), StepDirError<S, D, E>> {
        if self.current != Some(direction) {
            let high = (direction == Direction::Positive) != self.invert_dir;
            if high {
                self.dir.set_high().map_err(PinError::Dir)?;
            } else {
                self.dir.set_low().map_err(PinError::Dir)?;
            }
            self.current = Some(direction);
            delay.delay_ns(self.dir_setup_ns);
        }
        self.step.set_high().map_err(PinError::Step)?;
        delay.delay_ns(self.pulse_ns);
        self.step.set_low().map_err(PinError::Step)
    }

    /// Give the pins back.
    pub fn release(self) -> (S, D, Option<E>) {
        (self.step, self.dir, self.enable)
    }
}
