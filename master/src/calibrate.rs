//! `marths calibrate`: calibrate the virtual camera the way a lab does (docs/MODEL.md "Camera
//! and calibration", "Tracker"): the checkerboard rendered in nine poses, its corners detected
//! and Zhang's method (`marths_camera::calibration::virtual_calibration`), written as an SSP
//! parameter-values file (`.ssv`) of the tracker FMU's lens parameters `fx`, `fy`, `cx`, `cy`,
//! `k1`, `k2`, `k3`, `p1`, `p2` (`ssv:Real`) and `calibration` (`ssv:String`: the method and its
//! RMS reprojection error), which an SSD binds to the tracker with
//! `<ssd:ParameterBinding source="camera.ssv"/>`.

use std::path::Path;

use marths_camera::calibration::{virtual_calibration_seed, CalibrationResult};
#[cfg(test)]
use marths_camera::CameraParams;
#[cfg(test)]
use nalgebra::Point3;

use crate::html::escape;

/// The lens parameters in the order the file lists them, with their values in `r`.
pub fn lens_parameters(r: &CalibrationResult) -> [(&'static str, f64); 9] {
    let k = &r.intrinsics;
    [
        ("fx", k.fx),
        ("fy", k.fy),
        ("cx", k.cx),
        ("cy", k.cy),
        ("k1", k.k1),
        ("k2", k.k2),
        ("k3", k.k3),
        ("p1", k.p1),
        ("p2", k.p2),
    ]
}

/// The value of the tracker's `calibration` parameter for `r`.
pub fn provenance(r: &CalibrationResult) -> String {
    format!(
        "marths calibrate: virtual checkerboard, RMS reprojection error {:.4} px",
        r.rms_error_px
    )
}

/// Calibrate the seed camera of a `width` x `height` px sensor
/// (`marths_camera::calibration::virtual_calibration_seed`: a sensor smaller than 640 x 480 px
/// as the centred crop of one that large; needs a graphics adapter, as the plant's camera
/// does).
pub fn calibrate(width: u32, height: u32) -> Result<CalibrationResult, String> {
    virtual_calibration_seed(width, height)
        .map_err(|e| format!("virtual calibration of a {width} x {height} px camera: {e}"))
}

/// `r` as an SSP 1.0 parameter-values document (module doc); Reals in Rust's shortest
/// round-trip form, so a reader gets the very doubles.
pub fn ssv(r: &CalibrationResult) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssv:ParameterSet version=\"1.0\" \
         name=\"camera calibration\" \
         xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\">\n  \
         <ssv:Parameters>\n",
    );
    for (name, v) in lens_parameters(r) {
        s += &format!(
            "    <ssv:Parameter name=\"{name}\"><ssv:Real value=\"{v:?}\"/></ssv:Parameter>\n"
        );
    }
    s += &format!(
        "    <ssv:Parameter name=\"calibration\"><ssv:String value=\"{}\"/></ssv:Parameter>\n",
        escape(&provenance(r))
    );
    s + "  </ssv:Parameters>\n</ssv:ParameterSet>\n"
}

/// Calibrate (see [`calibrate`]), write the `.ssv` to `out` and return what to print.
pub fn run(width: u32, height: u32, out: &Path) -> Result<String, String> {
    let r = calibrate(width, height)?;
    std::fs::write(out, ssv(&r)).map_err(|e| format!("cannot write {} ({e})", out.display()))?;
    let mut text = format!("{} ({} x {} px):\n", provenance(&r), width, height);
    for (name, v) in lens_parameters(&r) {
        text += &format!("  {name} = {v:?}\n");
    }
    Ok(text + &format!("written to {}\n", out.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use marths_host::fmu::Value;

    /// The file parses with the host's SSP reader bound to a component, and its values are
    /// the renderer's lens within the calibration's own tolerance (fmus/camera/tests/
    /// calibration.rs: focal lengths 0.1 %, principal point 2 px, k1 and k2 within half).
    #[test]
    fn the_ssv_binds_the_calibrated_lens_through_an_ssd() {
        if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
            std::env::set_var("XDG_RUNTIME_DIR", "/tmp");
        }
        let d = tempfile::tempdir().unwrap();
        let ssv = d.path().join("camera.ssv");
        let printed = run(320, 240, &ssv).expect("calibrates");
        println!("{printed}");
        std::fs::write(
            d.path().join("s.ssd"),
            r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="s" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription">
  <ssd:System name="s"><ssd:Elements>
    <ssd:Component name="tracker" source="tracker.fmu">
      <ssd:ParameterBindings><ssd:ParameterBinding source="camera.ssv"/></ssd:ParameterBindings>
    </ssd:Component>
  </ssd:Elements></ssd:System>
</ssd:SystemStructureDescription>"#,
        )
        .unwrap();
        let sys = marths_host::ssp::read(&d.path().join("s.ssd")).expect("reads");
        let p: std::collections::HashMap<_, _> =
            sys.components[0].parameters.iter().cloned().collect();
        let real = |n: &str| match p.get(n) {
            Some(Value::Real(v)) => *v,
            other => panic!("{n}: {other:?}"),
        };
        let exact = CameraParams::seed(320, 240, Point3::origin()).intrinsics;
        assert!(
            (real("fx") / exact.fx - 1.0).abs() < 1e-3,
            "fx {}",
            real("fx")
        );
        assert!(
            (real("fy") / exact.fy - 1.0).abs() < 1e-3,
            "fy {}",
            real("fy")
        );
        assert!((real("cx") - exact.cx).abs() < 2.0 && (real("cy") - exact.cy).abs() < 2.0);
        assert!(
            (real("k1") - exact.k1).abs() < 0.5 * exact.k1.abs(),
            "k1 {}",
            real("k1")
        );
        assert!(
            (real("k2") - exact.k2).abs() < 0.5 * exact.k2.abs(),
            "k2 {}",
            real("k2")
        );
        assert!(["k3", "p1", "p2"].iter().all(|n| real(n).is_finite()));
        match p.get("calibration") {
            Some(Value::String(s)) => {
                assert!(
                    s.starts_with("marths calibrate: virtual checkerboard"),
                    "{s}"
                )
            }
            other => panic!("calibration: {other:?}"),
        }
        assert!(printed.contains("fx = "), "{printed}");
    }
}
