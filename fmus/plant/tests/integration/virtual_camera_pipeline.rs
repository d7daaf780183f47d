//! The pipelined camera of the virtual plant (`camera_pipeline = true`): the frames of
//! step n are drawn and tracked on a second thread and their reading is output at the end of
//! step n + 1. Under the same drive (open loop, so the physics is the same) its readings are
//! the inline camera's one step later, bit for bit (the master's tracker indices measure the
//! delay of a whole run: `delay_samples` 1). Its FMU state (the camera's memory after the
//! frames in flight and the reading in flight) is tested with the inline camera's, in
//! virtual_camera_loop.rs `restored_states_go_on_exactly_as_the_uninterrupted_run`.
//!
//! These need a graphics adapter (a GPU, or Mesa's lavapipe / llvmpipe, as
//! virtual_camera_loop.rs); XDG_RUNTIME_DIR is set to /tmp if unset.

use crate::common;

use common::{ready, steps, CAMERA};
use plant::fmu::vr;

fn pipeline(pipelined: bool) -> (plant::fmu::Plant, marths_fmi::Values) {
    ready("improved", |v| {
        v.set_boolean(vr::CAMERA_PIPELINE, pipelined)
    })
}

#[test]
fn pipelined_readings_are_the_inline_ones_one_step_later() {
    let n = 400;
    let (mut a, mut va) = pipeline(false);
    let (mut b, mut vb) = pipeline(true);
    let inline = steps(&mut a, &mut va, 0, n);
    let piped = steps(&mut b, &mut vb, 0, n);
    assert_eq!(
        piped[0][CAMERA..],
        [0.0, 0.0, 0.0],
        "nothing read yet at step 0"
    );
    for k in 0..n {
        assert_eq!(piped[k][..CAMERA], inline[k][..CAMERA], "step {k}: physics");
        if k > 0 {
            assert_eq!(
                piped[k][CAMERA..],
                inline[k - 1][CAMERA..],
                "step {k}: camera"
            );
        }
    }
}
