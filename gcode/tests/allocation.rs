//! Bounded allocation: the reader's heap use does not grow with line length or file size.
//!
//! A counting global allocator (the only `unsafe` here, delegating to the system allocator)
//! records the peak number of live heap bytes while a reader streams adversarial input.
#![allow(unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use gcode::{CommandReader, Options};

struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded unchanged to `System`; only counters are updated.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let live = LIVE.fetch_add(layout.size(), Ordering::SeqCst) + layout.size();
        PEAK.fetch_max(live, Ordering::SeqCst);
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::SeqCst);
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// An endless-looking input made on the fly: `n` bytes of a repeating pattern.
struct Pattern {
    pattern: Vec<u8>,
    left: usize,
    pos: usize,
}

impl std::io::Read for Pattern {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = buf.len().min(self.left);
        for b in &mut buf[..n] {
            *b = self.pattern[self.pos];
            self.pos = (self.pos + 1) % self.pattern.len();
        }
        self.left -= n;
        Ok(n)
    }
}

#[test]
fn heap_use_is_flat_for_huge_lines_and_long_files() {
    let inputs = [
        // One 100 MB line with no newline at all.
        (b"G1 X1 Y2 E3 ".to_vec(), 100_000_000usize),
        // 50 MB of ordinary lines.
        (b"G1 X10.5 Y-3.25 E0.0421 F1800 ; c\n".to_vec(), 50_000_000),
    ];
    for (pattern, len) in inputs {
        let source = std::io::BufReader::with_capacity(
            64 * 1024,
            Pattern {
                pattern,
                left: len,
                pos: 0,
            },
        );
        let before = LIVE.load(Ordering::SeqCst);
        PEAK.store(before, Ordering::SeqCst);
        let mut reader = CommandReader::new(source, Options::default());
        let mut n = 0u64;
        for item in reader.by_ref() {
            n += u64::from(item.is_ok());
        }
        let peak_growth = PEAK.load(Ordering::SeqCst) - before;
        eprintln!(
            "{len} bytes, {n} commands, {} lines: peak heap growth {peak_growth} bytes",
            reader.lines()
        );
        // The line buffer (at most max_line_bytes + 2), the code-count table and the
        // diagnostics examples: well under 1 MB however large the input.
        assert!(
            peak_growth < 1_000_000,
            "peak heap growth {peak_growth} bytes"
        );
    }
}
