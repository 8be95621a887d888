//! Fuzz target: the plain-move fast path and the general word path agree on every line of
//! arbitrary input (result, commands, warnings, codes and interpreter state, compared through
//! their Debug output so that `-0.0` and `0.0` differ).
#![no_main]

use gcode::{Interpreter, LineOutput, Options};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let options = Options { max_line_bytes: 256, ..Options::default() };
    let mut fast = Interpreter::new(options);
    let mut general = Interpreter::new(options);
    let (mut fast_out, mut general_out) = (LineOutput::default(), LineOutput::default());
    for (i, line) in data.split(|&b| b == b'\n').enumerate() {
        let n = i as u32 + 1;
        let a = fast.interpret_line(line, n, &mut fast_out);
        let b = general.interpret_line_general(line, n, &mut general_out);
        assert_eq!(format!("{a:?}"), format!("{b:?}"), "{:?}", String::from_utf8_lossy(line));
        assert_eq!(format!("{:?}", fast_out.commands), format!("{:?}", general_out.commands));
        assert_eq!(format!("{:?}", fast_out.warnings), format!("{:?}", general_out.warnings));
        assert_eq!(format!("{:?}", fast_out.codes), format!("{:?}", general_out.codes));
        assert_eq!(format!("{fast:?}"), format!("{general:?}"));
    }
});
