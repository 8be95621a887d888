//! STEP/DIR driver against embedded-hal-mock pins: edge order (DIR before STEP), pulse width
//! and direction set-up time, and the pin sequence of a step-event stream.

use std::cell::RefCell;
use std::rc::Rc;

use embedded_hal::digital::{ErrorType, OutputPin};
use embedded_hal_mock::eh1::delay::{CheckedDelay, NoopDelay, Transaction as DelayTx};
use embedded_hal_mock::eh1::digital::{Mock as PinMock, State, Transaction as PinTx};
use firmware_sim::{CountingSink, Direction, EventSink, MachineConfig, StepDirPins, StepEvent};

#[test]
fn dir_set_before_step_with_setup_and_pulse_times() {
    let axis = MachineConfig::fabathome_model1().axes[0]; // 2 µs pulse, 1 µs dir set-up
    let step = PinMock::new(&[
        PinTx::set(State::High),
        PinTx::set(State::Low),
        PinTx::set(State::High),
        PinTx::set(State::Low),
        PinTx::set(State::High),
        PinTx::set(State::Low),
    ]);
    // DIR changes only twice: forward, forward, backward.
    let dir = PinMock::new(&[PinTx::set(State::High), PinTx::set(State::Low)]);
    let enable = PinMock::new(&[PinTx::set(State::Low), PinTx::set(State::High)]);
    let mut delay = CheckedDelay::new(&[
        DelayTx::delay_ns(1_000), // dir set-up
        DelayTx::delay_ns(2_000), // pulse
        DelayTx::delay_ns(2_000), // pulse (no dir change)
        DelayTx::delay_ns(1_000), // dir set-up after the reversal
        DelayTx::delay_ns(2_000),
    ]);
    let mut pins = StepDirPins::with_enable(step, dir, enable, &axis);
    pins.enable().unwrap();
    pins.step(Direction::Positive, &mut delay).unwrap();
    pins.step(Direction::Positive, &mut delay).unwrap();
    pins.step(Direction::Negative, &mut delay).unwrap();
    pins.disable().unwrap();
    let (mut step, mut dir, enable) = pins.release();
    step.done();
    dir.done();
    enable.unwrap().done();
    delay.done();
}

#[test]
fn inverted_dir_drives_low_for_positive() {
    let mut axis = MachineConfig::modern_cartesian().axes[0];
    axis.invert_dir = true;
    let step = PinMock::new(&[PinTx::set(State::High), PinTx::set(State::Low)]);
    let dir = PinMock::new(&[PinTx::set(State::Low)]);
    let mut pins = StepDirPins::new(step, dir, &axis);
    pins.step(Direction::Positive, &mut NoopDelay::new())
        .unwrap();
    let (mut step, mut dir, _) = pins.release();
    step.done();
    dir.done();
}

/// A pin that records (name, level, time) into a shared log, with a delay that advances a
/// shared nanosecond clock: checks the cross-pin order and timing of a whole event stream.
/// (pin name, level, time in ns) of every edge.
type EdgeLog = Rc<RefCell<Vec<(&'static str, bool, u64)>>>;

#[derive(Debug, Clone)]
struct LogPin {
    name: &'static str,
    log: EdgeLog,
    now_ns: Rc<RefCell<u64>>,
}

impl ErrorType for LogPin {
    type Error = core::convert::Infallible;
}

impl OutputPin for LogPin {
    fn set_low(&mut self) -> Result<(), Self::Error> {
        let t = *self.now_ns.borrow();
        self.log.borrow_mut().push((self.name, false, t));
        Ok(())
    }
    fn set_high(&mut self) -> Result<(), Self::Error> {
        let t = *self.now_ns.borrow();
        self.log.borrow_mut().push((self.name, true, t));
        Ok(())
    }
}

struct ClockDelay(Rc<RefCell<u64>>);

impl embedded_hal::delay::DelayNs for ClockDelay {
    fn delay_ns(&mut self, ns: u32) {
        *self.0.borrow_mut() += ns as u64;
    }
}

/// A sink that drives the X pins at each event's tick (1 MHz → 1000 ns per tick).
struct PinSink {
    pins: StepDirPins<LogPin, LogPin>,
    delay: ClockDelay,
    now_ns: Rc<RefCell<u64>>,
    count: CountingSink,
}

impl EventSink for PinSink {
    fn step(&mut self, e: StepEvent) {
        self.count.step(e);
        if e.axis != firmware_sim::Axis::X {
            return;
        }
        let t = e.tick.0 * 1000;
        // The generator left room for the DIR set-up before the edge: start early by it.
        *self.now_ns.borrow_mut() = t.saturating_sub(1_000);
        self.pins.step(e.direction, &mut self.delay).unwrap();
    }
}

#[test]
fn event_stream_drives_pins_in_order_and_with_gaps() {
    use firmware_sim::Firmware;
    use gcode::{Command, CommandKind, Geometry, Move, MoveKind, Position};
    let log = Rc::new(RefCell::new(Vec::new()));
    let now = Rc::new(RefCell::new(0u64));
    let pin = |name| LogPin {
        name,
        log: log.clone(),
        now_ns: now.clone(),
    };
    let config = MachineConfig::fabathome_model1();
    let mut sink = PinSink {
        pins: StepDirPins::new(pin("step"), pin("dir"), &config.axes[0]),
        delay: ClockDelay(now.clone()),
        now_ns: now.clone(),
        count: CountingSink::default(),
    };
    let mut fw: Firmware = Firmware::new(config);
    let mv = |line, x: f64| Command {
        line,
        kind: CommandKind::Move(Move {
            from: Position::default(),
            to: Position {
                x_mm: x,
                ..Position::default()
            },
            geometry: Geometry::Line,
            feed_mm_s: 10.0,
            rapid: false,
            kind: MoveKind::Travel,
            tool: 0,
            feature: Default::default(),
            layer: 0,
        }),
    };
    fw.process(&mv(1, 3.0), &mut sink).unwrap();
    fw.process(&mv(2, 1.5), &mut sink).unwrap();
    fw.finish(&mut sink);
    assert_eq!(sink.count.steps[0], 20 + 10);
    let log = log.borrow();
    // First edge is DIR, then STEP high/low pairs; DIR changes once more at the reversal.
    assert_eq!(log[0].0, "dir");
    let dir_edges: Vec<_> = log.iter().filter(|e| e.0 == "dir").collect();
    assert_eq!(dir_edges.len(), 2);
    let mut last_dir_t = 0;
    let mut last_fall = None::<u64>;
    let mut high_at = None::<u64>;
    for &(name, level, t) in log.iter() {
        match (name, level) {
            ("dir", _) => {
                if let Some(f) = last_fall {
                    assert!(t >= f, "DIR changed during a pulse");
                }
                last_dir_t = t;
            }
            ("step", true) => {
                assert!(t >= last_dir_t + 1_000, "STEP before DIR set-up time");
                if let Some(f) = last_fall {
                    assert!(t >= f + 2_000, "STEP low time below the pulse width");
                }
                high_at = Some(t);
            }
            ("step", false) => {
                assert!(t >= high_at.unwrap() + 2_000, "pulse shorter than 2 µs");
                last_fall = Some(t);
            }
            _ => unreachable!(),
        }
    }
}
