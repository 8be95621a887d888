//! With the `zlib` feature the dictionary may be the zlib stream an MCU sends in its
//! `identify_response` chunks; without it that is a typed error.

use std::io::Write;

use klipper_mcu::encode::MINIMAL_DICTIONARY_JSON;
use klipper_mcu::{Dictionary, DictionaryError};

#[test]
fn zlib_compressed_dictionary() {
    let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
    z.write_all(MINIMAL_DICTIONARY_JSON.as_bytes()).unwrap();
    let compressed = z.finish().unwrap();
    let got = Dictionary::from_bytes(&compressed);
    if cfg!(feature = "zlib") {
        let d = got.unwrap();
        assert_eq!(d.version(), "minimal-test");
        assert_eq!(d.format_by_name("queue_step").unwrap().id, 22);
    } else {
        assert!(matches!(got, Err(DictionaryError::Compressed)), "{got:?}");
    }
}
