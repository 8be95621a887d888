//! Fuzz target: arbitrary bytes through the message reader, the step decoder and the
//! time-ordered merge must never panic; whatever decodes must be consistent (merged steps in
//! (clock, rank) order and equal in number to the decoder's totals).
//!
//! Half of the inputs are used raw; for the other half the bytes are taken as message
//! payloads and framed into valid blocks first, so that the fuzzer reaches the message and
//! step layers instead of stopping at the CRC.
#![no_main]

use klipper_mcu::block::encode_block;
use klipper_mcu::encode::MINIMAL_DICTIONARY_JSON;
use klipper_mcu::{Dictionary, MessageReader, StepDecoder, StepperMap, TimeOrderedSteps};
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

fn dict() -> &'static Dictionary {
    static D: OnceLock<Dictionary> = OnceLock::new();
    D.get_or_init(|| Dictionary::from_bytes(MINIMAL_DICTIONARY_JSON.as_bytes()).unwrap())
}

fn check(stream: &[u8]) {
    let d = dict();
    let mut m = MessageReader::new(stream, d);
    while let Ok(Some(msg)) = m.next() {
        let _ = msg.to_string();
    }
    let decoder = StepDecoder::new(stream, d, StepperMap::default()).unwrap();
    let mut merged = TimeOrderedSteps::new(decoder);
    let mut last: Option<(u64, u8)> = None;
    let mut n = 0u64;
    let mut failed = false;
    for ev in merged.by_ref() {
        match ev {
            Ok(ev) => {
                if let Some(l) = last {
                    assert!(l.0 <= ev.clock, "time order: {l:?} then {ev:?}");
                }
                last = Some((ev.clock, ev.oid));
                n += 1;
            }
            Err(_) => failed = true,
        }
    }
    if !failed {
        let total: u64 = merged.decoder().steppers().map(|s| s.total_steps()).sum();
        assert_eq!(n, total);
    }
}

fuzz_target!(|data: &[u8]| {
    if data.first().is_some_and(|b| b & 1 == 0) {
        check(&data[1..]);
    } else if !data.is_empty() {
        // Frame: each chunk's first byte (mod 60) is its payload length.
        let mut stream = Vec::new();
        let mut rest = &data[1..];
        let mut seq = 0u8;
        while let Some((&len, tail)) = rest.split_first() {
            let len = usize::from(len % 60).min(tail.len());
            encode_block(seq, &tail[..len], &mut stream);
            seq = seq.wrapping_add(1);
            rest = &tail[len..];
        }
        check(&stream);
    }
});
