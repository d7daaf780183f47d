//! Fuzz the SSP 1.0 System Structure Description reader of the master: any bytes in an .ssd
//! must give a system or an error, never a panic.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir().join(format!("marths-fuzz-ssp-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let path = dir.join("SystemStructure.ssd");
    if std::fs::write(&path, data).is_ok() {
        let _ = marths_host::ssp::read(&path);
    }
});
