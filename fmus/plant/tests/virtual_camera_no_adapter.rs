//! No graphics adapter: the virtual plant with its camera must fail at
//! initialization with an fmi2Error that names the cause and the remedy (the apt packages of
//! Mesa's software renderers, or `camera = false`), never a panic; without the camera the same
//! plant initializes.
//!
//! `WGPU_BACKEND=metal` asks wgpu for a backend Linux does not have, so no adapter is found on
//! any machine (this test binary is its own process: the variable touches no other test).

use marths_fmi::{Model, Values};
use plant::fmu::{vr, Plant};

#[test]
fn no_adapter_is_a_clear_error_with_the_remedy() {
    std::env::set_var("WGPU_BACKEND", "metal");
    let mut vars = Values::from_spec(&Plant::spec());
    vars.set_string(vr::MODE, "virtual");
    let e = Plant::new(&mut vars, None, 0.0).err().unwrap();
    println!("{}", e.message);
    assert!(e.message.contains("no graphics adapter"), "{}", e.message);
    assert!(e.message.contains("apt-get install"), "{}", e.message);
    assert!(e.message.contains("camera = false"), "{}", e.message);
    vars.set_boolean(vr::CAMERA, false);
    assert!(Plant::new(&mut vars, None, 0.0).is_ok());
}
