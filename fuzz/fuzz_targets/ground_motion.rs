//! Fuzz the ground-motion readers (CSV, MATLAB v5 .mat, PEER NGA .AT2): any bytes must give a
//! record or an error, never a panic, an endless loop or a huge allocation.
#![no_main]
use libfuzzer_sys::fuzz_target;
use marths_core::ground_motion::{parse_at2, parse_csv, parse_mat};

fuzz_target!(|data: &[u8]| {
    let _ = parse_mat(data);
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = parse_csv(text);
        let _ = parse_at2(text);
    }
});
