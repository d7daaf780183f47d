//! What the event tracker FMU refuses in a packet before its tracker sees it (so that a refused
//! packet leaves the tracker as it was; the FMI call returns Error): an event outside the
//! reference's window, and times that go back. The events of camera instant `k` (at `t_k` us,
//! `marths_camera::events::instant_us`) all lie in `[t_{k-1}, t_k]`, in time order: the plant's
//! event camera stamps an event between two renders of the interval `(t_{k-1}, t_k]` rounded
//! to the microsecond.

use marths_camera::events::Event;
use marths_camera::PixelRect;

/// Check the events of instant `frame` at `t_us` against the reference window `rect` and the
/// previous instant `last` at `last_us`; the message names the event, the cause and the remedy.
pub fn check_events(
    events: &[Event],
    rect: &PixelRect,
    (last, last_us): (u32, i64),
    (frame, t_us): (u32, i64),
) -> Result<(), String> {
    let mut before = last_us;
    for (i, e) in events.iter().enumerate() {
        let (x, y) = (e.x as u32, e.y as u32);
        if !rect.contains_pixel(x, y) {
            return Err(format!(
                "input events: event {i} at ({x}, {y}) lies outside the reference's window {} x \
                 {} px at ({}, {}): feed the tracker the events of the camera whose \
                 event_reference it was given",
                rect.width, rect.height, rect.x, rect.y
            ));
        }
        if e.t_us < before {
            return Err(format!(
                "input events: event {i} at t = {} us comes before {before} us (the event before \
                 it, or camera instant {last}): times go back; feed each instant's events once, \
                 in time order",
                e.t_us
            ));
        }
        if e.t_us > t_us {
            return Err(format!(
                "input events: event {i} at t = {} us comes after camera instant {frame} at \
                 {t_us} us: set camera_rate to the camera's and wire its frame counter to the \
                 input frame",
                e.t_us
            ));
        }
        before = e.t_us;
    }
    Ok(())
}
