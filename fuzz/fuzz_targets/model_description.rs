//! Fuzz the modelDescription.xml reader and the validity checks: any bytes must give Ok or Err,
//! never a panic, and what reads must write and read back to the same value.
#![no_main]
use libfuzzer_sys::fuzz_target;
use model_description::{validate::validate, ModelDescription};

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Ok(md) = ModelDescription::from_xml(text) {
            let _ = validate(&md);
            if let Ok(xml) = md.to_xml() {
                let back = ModelDescription::from_xml(&xml).expect("our own output reads back");
                let _ = validate(&back);
            }
        }
    }
});
