//! Property tests: number parsing agrees with `str::parse::<f64>` bit for bit, and any bytes
//! at all never make the reader or interpreter panic.

use gcode::{parse_decimal, CommandKind, CommandReader, Interpreter, LineOutput, Options};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// Correct rounding: every decimal `[+-]digits[.digits]` parses to the same bits as std.
    #[test]
    fn decimals_match_std(
        sign in prop::sample::select(vec!["", "-", "+"]),
        int in "[0-9]{0,22}",
        frac in prop::option::of("[0-9]{0,22}"),
    ) {
        let text = match &frac {
            Some(f) => format!("{sign}{int}.{f}"),
            None => format!("{sign}{int}"),
        };
        let has_digits = !int.is_empty() || frac.as_ref().is_some_and(|f| !f.is_empty());
        match parse_decimal(text.as_bytes()) {
            Some((v, n)) => {
                prop_assert!(has_digits);
                prop_assert_eq!(n, text.len());
                let std_text = text.trim_start_matches('+').trim_end_matches('.');
                let std_text = if std_text.is_empty() || std_text == "-" { "0" } else { std_text };
                let expected: f64 = std_text.parse().unwrap();
                prop_assert_eq!(v.to_bits(), expected.to_bits(), "{}", text);
            }
            None => prop_assert!(!has_digits, "{}", text),
        }
    }

    /// Typical slicer numbers (up to 6 decimals) take the fast path and are exact too.
    #[test]
    fn slicer_numbers_match_std(m in -100_000_000_000i64..100_000_000_000, decimals in 0u32..7) {
        let scale = 10f64.powi(decimals as i32);
        let text = format!("{:.*}", decimals as usize, m as f64 / scale);
        let (v, _) = parse_decimal(text.as_bytes()).unwrap();
        prop_assert_eq!(v.to_bits(), text.parse::<f64>().unwrap().to_bits(), "{}", text);
    }

    /// Any bytes: no panic, and every move is finite.
    #[test]
    fn arbitrary_bytes_never_panic(data in prop::collection::vec(any::<u8>(), 0..4000)) {
        for options in [Options::default(), Options::strict()] {
            let reader = CommandReader::new(&data[..], Options { max_line_bytes: 300, ..options });
            for command in reader.flatten() {
                if let CommandKind::Move(m) = command.kind {
                    prop_assert!(m.to.x_mm.is_finite() && m.to.e_mm.is_finite());
                }
            }
        }
    }

    /// G-code-shaped noise reaches deeper into the interpreter than random bytes do.
    #[test]
    fn gcode_like_lines_never_panic(
        lines in prop::collection::vec(
            "(N[0-9]{1,3} )?[GMTgmt][0-9]{1,9}(\\.[0-9])?( [XYZEFIJKRPSTxyz]-?[0-9]{0,12}\\.?[0-9]{0,4}){0,6}( ?;.*)?( ?\\*[0-9]{1,3})?",
            0..60,
        )
    ) {
        let mut interp = Interpreter::new(Options::default());
        let mut out = LineOutput::default();
        for (i, line) in lines.iter().enumerate() {
            let _ = interp.interpret_line(line.as_bytes(), i as u32 + 1, &mut out);
        }
    }
}

#[test]
fn adversarial_inputs_never_panic() {
    let inputs: Vec<Vec<u8>> = vec![
        b"M777777777\n".to_vec(),
        b"G99999999999999999999999999 X1\n".to_vec(),
        b"G1 X1 F600\nG2 X1 Y1 I0 J0\nG2 R0 X5\nG3 I1e308 X1\n".to_vec(),
        format!("G1 X{} F600\n", "9".repeat(5000)).into_bytes(),
        vec![0u8; 10_000],
        vec![0xFF; 10_000],
        b"\xC3\x28 G1 X1\n;TYPE:\xF0\x9F\x98\n".to_vec(),
        b"(((((((\n))))))\n*\n**\nN\nN-1 G1\n%%%\n;;;;\n".to_vec(),
        b"G1 X1 F600\nG2 X2 Y0 I0.5 J0 P1000\nG2 X1 I-1 P1001\n".to_vec(),
        "G1 X1 F1\r\r\r\n\r\n".repeat(1000).into_bytes(),
    ];
    for data in inputs {
        for options in [Options::default(), Options::strict()] {
            let reader = CommandReader::new(&data[..], options);
            let _ = reader.count();
        }
    }
}
