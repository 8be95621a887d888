//! Which G and M codes are known: interpreted, recognised as non-motion, or parameterless modes.

/// G codes recognised but not interpreted (no change to the logical position), no warning:
/// firmware retract G10/G11, nozzle clean G12, mesh/probe G26/G29/G30/G32–G35 (and their
/// subcodes), park G27, cutter compensation G40/G42, coordinate systems G53–G59, path modes
/// G60/G61/G64, canned-cycle cancel G80, feed mode G94, G425 calibration.
pub fn is_known_nonmotion_g(number: u32) -> bool {
    matches!(number, 10..=12 | 26 | 27 | 29 | 30 | 32..=35 | 40 | 42 | 49 | 53..=61 | 64 | 76 | 80 | 94 | 425)
}

/// G codes that only set a mode and take no parameters of their own. Words after them on the
/// same line belong to the line's motion command (`G90 G1 X10`, `G00 G90 X1`).
pub fn is_parameterless_g(number: u32) -> bool {
    matches!(
        number,
        17 | 20 | 21 | 40 | 49 | 53..=59 | 61 | 64 | 80 | 90 | 91 | 94
    )
}

/// M codes recognised as non-motion commands (Marlin, RepRapFirmware, Prusa, Klipper's Marlin
/// compatibility set, CNC spindle/coolant): temperatures, fans, steppers, SD card, messages,
/// settings, pauses. Kept and counted, not interpreted, no warning.
pub fn is_known_m(number: u32) -> bool {
    matches!(
        number,
        0..=12
            | 16..=34
            | 42
            | 73
            | 75..=78
            | 80..=82
            | 83..=85
            | 92
            | 100
            | 104..=121
            | 125
            | 140..=141
            | 145
            | 149..=150
            | 154..=155
            | 163..=164
            | 190..=191
            | 200..=221
            | 240
            | 250
            | 260..=261
            | 280..=281
            | 290
            | 300..=305
            | 350..=351
            | 355
            | 380..=381
            | 400..=428
            | 486
            | 500..=504
            | 510..=512
            | 524
            | 540
            | 569
            | 575
            | 592..=593
            | 600..=605
            | 665..=666
            | 672
            | 701..=702
            | 710
            | 808
            | 810
            | 851..=852
            | 860..=862
            | 871
            | 876
            | 900
            | 906..=919
            | 928
            | 951
            | 993..=995
            | 997
            | 999
    )
}
