//! A long stream is decoded in bounded memory: the merge's buffer depends on the ordering
//! window, not on the stream length.

use std::io::Read;

use klipper_mcu::encode::{StreamWriter, MINIMAL_DICTIONARY_JSON};
use klipper_mcu::{Dictionary, StepDecoder, StepperMap, TimeOrderedSteps};

/// Repeats `body` `times` times after `head`, without holding the whole stream.
struct Repeat {
    head: Vec<u8>,
    body: Vec<u8>,
    times: usize,
    pos: usize,
}

impl Read for Repeat {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let total = self.head.len() + self.body.len() * self.times;
        if self.pos >= total {
            return Ok(0);
        }
        let (src, at) = if self.pos < self.head.len() {
            (&self.head, self.pos)
        } else {
            (&self.body, (self.pos - self.head.len()) % self.body.len())
        };
        let n = out.len().min(src.len() - at);
        out[..n].copy_from_slice(&src[at..at + n]);
        self.pos += n;
        Ok(n)
    }
}

/// Decodes `times` repetitions; (steps, most runs buffered, stream bytes).
fn decode(times: usize) -> (u64, usize, u64) {
    let dict = Dictionary::from_bytes(MINIMAL_DICTIONARY_JSON.as_bytes()).unwrap();
    let mut w = StreamWriter::new(&dict);
    for oid in 0..3 {
        w.push("config_stepper", &[oid, oid * 3, oid * 3 + 1, 0, 0])
            .unwrap();
    }
    let head = w.finish();
    // 16 blocks (one full sequence cycle) of interleaved queue_steps for three steppers at
    // the same rate, so that the stream is ordered by request clock as klippy's is (a stepper
    // running ahead in time is buffered until the others catch up, up to CLOCK_DIFF_MAX).
    let mut w = StreamWriter::new(&dict);
    for k in 0..16 * 9 {
        w.push("queue_step", &[k % 3, 700, 3, 1]).unwrap();
    }
    let body = w.finish();
    let reader = std::io::BufReader::new(Repeat {
        head,
        body,
        times,
        pos: 0,
    });
    let d = StepDecoder::new(reader, &dict, StepperMap::default()).unwrap();
    let mut m = TimeOrderedSteps::new(d);
    let mut n = 0u64;
    m.try_for_each_step(|_| n += 1).unwrap();
    (
        n,
        m.stats().max_buffered_runs,
        m.decoder().block_stats().bytes,
    )
}

#[test]
fn buffer_does_not_grow_with_the_stream() {
    let (n_small, max_small, bytes_small) = decode(100);
    let (n_big, max_big, bytes_big) = decode(20_000);
    assert!(bytes_big > 15_000_000, "{bytes_big} bytes");
    assert_eq!(n_big, 20_000 * 16 * 9 * 3);
    assert!(n_small > 0 && bytes_small > 0);
    assert_eq!(
        max_big, max_small,
        "the buffer depends on the ordering window only"
    );
    assert!(max_big < 64, "{max_big} runs buffered");
}
