//! Run a G-code file through the Klipper dialect (default config) and print the counters.
use firmware_sim::{
    CountingSink, EventSink, KlipperConfig, KlipperFirmware, PlannedBlock, StepEvent,
};

/// Counts steps; prints each block when `BLOCKS` is set.
#[derive(Default)]
struct Sink {
    counts: CountingSink,
    print_blocks: bool,
}

impl EventSink for Sink {
    fn step(&mut self, e: StepEvent) {
        self.counts.step(e);
    }
    fn step_run(&mut self, t: StepEvent, ticks: &[u64]) {
        self.counts.step_run(t, ticks);
        if self.print_blocks {
            for k in ticks {
                println!("S {} {} {:?} {}", t.axis.index(), k, t.direction, t.line);
            }
        }
    }
    fn block(&mut self, b: &PlannedBlock) {
        if self.print_blocks {
            eprintln!("block line {} t {:.6} {:?}", b.line, b.start_s, b.profile);
        }
    }
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("usage: klipper_run FILE.gcode");
    let text = std::fs::read(&path).unwrap();
    std::thread::Builder::new()
        .stack_size(256 << 20)
        .spawn(move || {
            let mut fw: Box<KlipperFirmware> =
                Box::new(KlipperFirmware::new(KlipperConfig::cartesian_default()));
            let mut sink = Sink {
                print_blocks: std::env::var_os("BLOCKS").is_some(),
                ..Sink::default()
            };
            let t = std::time::Instant::now();
            for c in gcode::CommandReader::new(&text[..], gcode::Options::default()).flatten() {
                if std::env::var_os("TRACE").is_some() {
                    eprintln!("{} {:?}", c.line, fw.stats().print_time_s);
                }
                fw.process(&c, &mut sink).unwrap();
            }
            let s = fw.finish(&mut sink);
            println!("{:?}\n{:?}\n{:?}", s, fw.klipper_stats(), t.elapsed());
            let _ = sink.counts;
        })
        .unwrap()
        .join()
        .unwrap();
}
