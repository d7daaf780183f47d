//! The `event_tracker` FMU's model: events in, the node's motion out (docs/MODEL.md "Event
//! tracker FMU"; the crate doc states the rules).

use marths_camera::events::{
    decode_packet, instant_us, is_no_reference, Event, EventReference, EventTracker,
    EventTrackerMemory,
};
use marths_camera::node_reading;
use marths_fmi::{Context, Error, FmuSpec, Model, Result, Values};
use serde::{Deserialize, Serialize};

use crate::checks::check_events;
use crate::settings::Settings;
use crate::variables::vr;

/// What the tracker has seen: its FMU state beside its settings and the tracker's memory
/// (`EventTrackerMemory`: a restore builds the tracker from the settings and the reference and
/// gives it the memory, which makes it the saved tracker bit for bit; the state's size does not
/// grow with the instants tracked).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Seen {
    /// The reference's bytes, once taken.
    reference: Option<Vec<u8>>,
    /// The last camera instant tracked (0: the reference's).
    last: u32,
    /// The node's displacement [m] and rotation [rad] then.
    reading: (f64, f64),
}

/// The event tracker FMU's model as built at initialization.
pub struct EventTrackerFmu {
    settings: Settings,
    /// The tracker, once the reference is taken.
    tracker: Option<EventTracker>,
    /// The reference's window.
    reference: Option<EventReference>,
    seen: Seen,
    events: Vec<Event>,
}

/// What `save_state` stores: the tracker's memory once there is a tracker (a reference).
type State = (Settings, Seen, Option<EventTrackerMemory>);

impl EventTrackerFmu {
    /// A tracker of `settings` with no reference and no instant seen yet.
    fn unstarted(settings: Settings) -> EventTrackerFmu {
        EventTrackerFmu {
            settings,
            tracker: None,
            reference: None,
            seen: Seen::default(),
            events: Vec::new(),
        }
    }

    /// Read the parameters and take the inputs the host gave (crate doc); write the outputs.
    pub fn new(vars: &mut Values) -> Result<EventTrackerFmu> {
        let mut t = Self::unstarted(Settings::read(vars).map_err(Error::new)?);
        t.take(vars)?;
        Ok(t)
    }

    /// Take the reference if it is new, then the events of `frame` if it moved on by one
    /// (crate doc); write the outputs. A refusal leaves the model as it was.
    pub fn take(&mut self, vars: &mut Values) -> Result<()> {
        self.take_reference(vars.binary(vr::EVENT_REFERENCE))?;
        let frame = vars.integer(vr::FRAME);
        let frame = u32::try_from(frame).map_err(|_| {
            Error::new(format!(
                "input frame = {frame}: a camera instant is 0 or more (wire the plant's frame)"
            ))
        })?;
        let last = self.seen.last;
        if frame < last {
            return Err(Error::new(format!(
                "input frame: instant {frame} after instant {last} (the camera was restarted): \
                 reset the tracker with the camera"
            )));
        }
        if frame > last + 1 {
            return Err(Error::new(format!(
                "input frame: instant {frame} after instant {last}: the events of instants {} to \
                 {frame} came in one packet, which does not say which event belongs to which \
                 instant: take communication steps of at most 1 / camera_rate = {} s",
                last + 1,
                1.0 / self.settings.camera_rate_hz
            )));
        }
        if frame == last + 1 {
            self.track(frame, vars.binary(vr::EVENTS))?;
        }
        self.write_outputs(vars);
        Ok(())
    }

    /// Take reference `bytes` unless there is none yet (crate doc); one that differs from the
    /// reference taken is an error.
    fn take_reference(&mut self, bytes: &[u8]) -> Result<()> {
        match &self.seen.reference {
            Some(taken) if taken.as_slice() == bytes => Ok(()),
            Some(_) => Err(Error::new(
                "input event_reference changed after the tracker took it (the camera was \
                 rebuilt): reset the tracker with the camera",
            )),
            None if is_no_reference(bytes) => Ok(()),
            None => {
                let reference = EventReference::decode(bytes).map_err(|e| {
                    Error::new(format!(
                        "input event_reference: {e}: wire the plant's output event_reference \
                         (tracker = events)"
                    ))
                })?;
                self.tracker = Some(self.settings.tracker(&reference).map_err(Error::new)?);
                self.reference = Some(reference);
                self.seen.reference = Some(bytes.to_vec());
                Ok(())
            }
        }
    }

    /// Track the events of `packet`, those of instant `frame` (the next one).
    fn track(&mut self, frame: u32, packet: &[u8]) -> Result<()> {
        let (Some(tracker), Some(reference)) = (self.tracker.as_mut(), &self.reference) else {
            return Err(Error::new(format!(
                "input frame: instant {frame} came before the reference: wire the plant's \
                 output event_reference to the input event_reference"
            )));
        };
        decode_packet(packet, &mut self.events).map_err(|e| {
            Error::new(format!("input events: {e}: wire the plant's output events"))
        })?;
        let rate = self.settings.camera_rate_hz;
        let last = self.seen.last;
        let t_us = instant_us(frame as u64, rate);
        check_events(
            &self.events,
            &reference.rect,
            (last, instant_us(last as u64, rate)),
            (frame, t_us),
        )
        .map_err(Error::new)?;
        let m = tracker
            .track(&self.events, t_us)
            .map_err(|e| Error::new(format!("event tracker, instant {frame}: {e}")))?;
        self.seen.last = frame;
        self.seen.reading = node_reading(&m, self.settings.optics.lever);
        Ok(())
    }

    fn write_outputs(&self, vars: &mut Values) {
        vars.set_real(vr::X_CAMERA, self.seen.reading.0);
        vars.set_real(vr::THETA_CAMERA, self.seen.reading.1);
        let used = self.tracker.as_ref().map_or(0, |t| t.events());
        vars.set_integer(vr::EVENTS_USED, used.min(i32::MAX as u64) as i32);
    }

    /// The tracker of bytes from [`Model::save_state`]: built from the saved settings and
    /// reference, then given the saved tracker's memory.
    pub fn restore(bytes: &[u8]) -> Result<EventTrackerFmu> {
        let (settings, saved, memory): State = marths_fmi::state::decode(bytes)?;
        let corrupt = |e: Error| Error::new(format!("FMU state bytes are corrupt: {e}"));
        let mut t = Self::unstarted(settings);
        if let Some(reference) = &saved.reference {
            t.take_reference(reference).map_err(corrupt)?;
        }
        match (t.tracker.as_mut(), &memory) {
            (None, None) => {}
            (Some(tracker), Some(memory)) => {
                let t_us = instant_us(saved.last as u64, t.settings.camera_rate_hz);
                if memory.t_last_us() != t_us {
                    return Err(Error::new(format!(
                        "FMU state bytes are corrupt: the tracker's memory is of {} us, the \
                         last instant {} of {t_us} us",
                        memory.t_last_us(),
                        saved.last
                    )));
                }
                tracker.set_memory(memory).map_err(|e| {
                    Error::new(format!(
                        "FMU state bytes are corrupt: the tracker's memory does not fit: {e}"
                    ))
                })?;
            }
            (Some(_), None) => {
                return Err(Error::new(
                    "FMU state bytes are corrupt: a reference without the tracker's memory",
                ))
            }
            (None, Some(_)) => {
                return Err(Error::new(
                    "FMU state bytes are corrupt: the tracker's memory without a reference",
                ))
            }
        }
        if saved.reference.is_none() && (saved.last, saved.reading) != (0, (0.0, 0.0)) {
            return Err(Error::new(format!(
                "FMU state bytes are corrupt: instant {} tracked without a reference",
                saved.last
            )));
        }
        t.seen = saved;
        Ok(t)
    }
}

impl Model for EventTrackerFmu {
    fn spec() -> FmuSpec {
        FmuSpec::new(
            "event_tracker",
            "v-maRTHS event tracker: the node's displacement and rotation from the DVS events \
             the plant outputs with tracker = events (FMI 3.0 Binary events and \
             event_reference)",
            vr::variables(),
        )
    }

    fn build(vars: &mut Values, _ctx: &Context) -> Result<Self> {
        EventTrackerFmu::new(vars)
    }

    fn do_step(&mut self, vars: &mut Values, _time: f64, _step: f64, _ctx: &Context) -> Result<()> {
        self.take(vars)
    }

    fn save_state(&self) -> Result<Vec<u8>> {
        let memory = self.tracker.as_ref().map(EventTracker::memory);
        marths_fmi::state::encode(&(&self.settings, &self.seen, memory))
    }

    fn load_state(bytes: &[u8], _previous: Option<Self>, _ctx: &Context) -> Result<Self> {
        EventTrackerFmu::restore(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use marths_camera::events::encode_packet;
    use marths_camera::{PixelRect, RoiLayout};

    /// The default ROI and a window 20 px wider on each side (the plant's event window).
    fn window() -> (PixelRect, PixelRect) {
        let roi = RoiLayout {
            sensor: [320, 240],
            roi_px: [128, 32],
        }
        .roi();
        let rect = PixelRect {
            x: roi.x - 20,
            y: roi.y - 20,
            width: roi.width + 40,
            height: roi.height + 40,
        };
        (roi, rect)
    }

    /// A smooth pattern over the window as the reference's bytes (`sensor` its sensor).
    fn reference(sensor: [u32; 2]) -> Vec<u8> {
        let (_, rect) = window();
        let intensities = (0..rect.width * rect.height)
            .map(|i| {
                let (x, y) = ((i % rect.width) as f32, (i / rect.width) as f32);
                0.5 + 0.4 * (0.7 * x).sin() * (0.9 * y).cos()
            })
            .collect();
        let mut b = Vec::new();
        EventReference {
            sensor,
            rect,
            intensities,
        }
        .encode_into(&mut b)
        .unwrap();
        b
    }

    /// `n` events of instant `k` at 1024 Hz spread over the ROI and the interval.
    fn packet(k: u32, n: u32) -> Vec<u8> {
        let (roi, _) = window();
        let (t0, t1) = (
            instant_us(k as u64 - 1, 1024.0),
            instant_us(k as u64, 1024.0),
        );
        let events: Vec<Event> = (0..n)
            .map(|i| Event {
                t_us: t0 + (t1 - t0) * i as i64 / n as i64,
                x: (roi.x + (i * 37 + k * 11) % roi.width) as u16,
                y: (roi.y + (i * 13 + k * 5) % roi.height) as u16,
                on: !(i + k).is_multiple_of(3),
            })
            .collect();
        let mut b = Vec::new();
        encode_packet(&events, &mut b);
        b
    }

    fn fresh() -> (EventTrackerFmu, Values) {
        let mut v = Values::from_spec(&EventTrackerFmu::spec());
        v.set_binary(vr::EVENT_REFERENCE, &reference([320, 240]));
        let t = EventTrackerFmu::new(&mut v).unwrap();
        (t, v)
    }

    /// The message of taking `events` as instant `frame` (an error expected).
    fn refused(t: &mut EventTrackerFmu, v: &mut Values, frame: i32, events: &[u8]) -> String {
        v.set_integer(vr::FRAME, frame);
        v.set_binary(vr::EVENTS, events);
        t.take(v).unwrap_err().message
    }

    #[test]
    fn bad_packets_are_refused_by_cause_and_leave_the_tracker_as_it_was() {
        let (mut t, mut v) = fresh();
        let (_, rect) = window();
        let mut bytes = vec![1, 0, 0, 0];
        bytes.extend([0; 9]);
        assert_eq!(
            refused(&mut t, &mut v, 1, &bytes),
            "input events: 13 bytes is not 4 + 13 n (a u32 count n, then 13 bytes per event: \
             u16 x, u16 y, i64 t [us], u8 polarity; docs/MODEL.md \"Event camera\"): wire the \
             plant's output events"
        );
        let outside = |x: u16, y: u16, t_us: i64| {
            let mut b = Vec::new();
            encode_packet(
                &[Event {
                    t_us,
                    x,
                    y,
                    on: true,
                }],
                &mut b,
            );
            b
        };
        assert_eq!(
            refused(&mut t, &mut v, 1, &outside(rect.x as u16 - 1, 120, 500)),
            format!(
                "input events: event 0 at ({}, 120) lies outside the reference's window 168 x 72 \
                 px at ({}, {}): feed the tracker the events of the camera whose \
                 event_reference it was given",
                rect.x - 1,
                rect.x,
                rect.y
            )
        );
        assert_eq!(
            refused(&mut t, &mut v, 1, &outside(160, 120, 978)),
            "input events: event 0 at t = 978 us comes after camera instant 1 at 977 us: set \
             camera_rate to the camera's and wire its frame counter to the input frame"
        );
        assert_eq!(
            refused(&mut t, &mut v, 2, &packet(2, 20)),
            "input frame: instant 2 after instant 0: the events of instants 1 to 2 came in one \
             packet, which does not say which event belongs to which instant: take \
             communication steps of at most 1 / camera_rate = 0.0009765625 s"
        );
        assert_eq!(
            refused(&mut t, &mut v, -1, &packet(1, 20)),
            "input frame = -1: a camera instant is 0 or more (wire the plant's frame)"
        );
        // nothing was taken: instant 1 tracks now, and a held instant is not tracked again
        v.set_integer(vr::FRAME, 1);
        v.set_binary(vr::EVENTS, &packet(1, 40));
        t.take(&mut v).unwrap();
        assert_eq!(v.integer(vr::EVENTS_USED), 40);
        t.take(&mut v).unwrap();
        assert_eq!(v.integer(vr::EVENTS_USED), 40, "instant 1 is tracked once");
        let mut back = packet(2, 20);
        back[4 + 4..4 + 12].copy_from_slice(&970i64.to_le_bytes());
        assert_eq!(
            refused(&mut t, &mut v, 2, &back),
            "input events: event 0 at t = 970 us comes before 977 us (the event before it, or \
             camera instant 1): times go back; feed each instant's events once, in time order"
        );
        assert_eq!(
            refused(&mut t, &mut v, 0, &packet(1, 20)),
            "input frame: instant 0 after instant 1 (the camera was restarted): reset the \
             tracker with the camera"
        );
        v.set_binary(vr::EVENT_REFERENCE, &reference([320, 241]));
        assert_eq!(
            refused(&mut t, &mut v, 1, &packet(1, 40)),
            "input event_reference changed after the tracker took it (the camera was rebuilt): \
             reset the tracker with the camera"
        );
        assert_eq!(v.integer(vr::EVENTS_USED), 40);
    }

    #[test]
    fn bad_references_are_refused_by_cause() {
        let bad = |bytes: &[u8]| {
            let mut v = Values::from_spec(&EventTrackerFmu::spec());
            v.set_binary(vr::EVENT_REFERENCE, bytes);
            EventTrackerFmu::new(&mut v).err().unwrap().message
        };
        let good = reference([320, 240]);
        assert_eq!(
            bad(&good[..good.len() - 4]),
            "input event_reference: 48396 bytes for a 168 x 72 px window, which takes 16 + 4 x \
             12096 = 48400 bytes: wire the plant's output event_reference (tracker = events)"
        );
        assert_eq!(
            bad(&reference([640, 480])),
            "input event_reference: the reference comes from a 640 x 480 px sensor, but \
             camera_width x camera_height = 320 x 240 px: set them (and the lens) to the \
             camera's"
        );
        let mut v = Values::from_spec(&EventTrackerFmu::spec());
        v.set_integer(vr::ROI_WIDTH, 200);
        v.set_binary(vr::EVENT_REFERENCE, &good);
        let e = EventTrackerFmu::new(&mut v).err().unwrap().message;
        assert_eq!(
            e,
            "input event_reference: its window 168 x 72 px at (76, 84) does not hold the ROI 200 \
             x 32 px at (60, 104) (roi_width x roi_height centred on the sensor): set roi_width, \
             roi_height to the camera's, or give the camera a wider event window"
        );
        // no reference yet: events are refused until one comes
        let mut v = Values::from_spec(&EventTrackerFmu::spec());
        let mut t = EventTrackerFmu::new(&mut v).unwrap();
        assert_eq!(
            refused(&mut t, &mut v, 1, &packet(1, 20)),
            "input frame: instant 1 came before the reference: wire the plant's output \
             event_reference to the input event_reference"
        );
        v.set_binary(vr::EVENT_REFERENCE, &good);
        t.take(&mut v).unwrap();
        assert_eq!(v.integer(vr::EVENTS_USED), 20);
    }

    #[test]
    fn a_restored_state_tracks_on_as_the_saved_tracker() {
        let (mut a, mut v) = fresh();
        for k in 1..5 {
            v.set_integer(vr::FRAME, k);
            v.set_binary(vr::EVENTS, &packet(k as u32, 30 + 7 * k as u32));
            a.take(&mut v).unwrap();
        }
        let mut b = EventTrackerFmu::restore(&a.save_state().unwrap()).unwrap();
        let mut w = v.clone();
        for k in 5..9 {
            for (t, v) in [(&mut a, &mut v), (&mut b, &mut w)] {
                v.set_integer(vr::FRAME, k);
                v.set_binary(vr::EVENTS, &packet(k as u32, 30 + 7 * k as u32));
                t.take(v).unwrap();
            }
        }
        assert_eq!(v, w);
        assert_ne!(v.real(vr::X_CAMERA), 0.0, "the test moves the tracker");
        assert!(EventTrackerFmu::restore(&[1, 2, 3]).is_err());
    }

    /// Take instants `from..to` of `packet(k, 30 + 7 k)`; the events in them.
    fn take_instants(t: &mut EventTrackerFmu, v: &mut Values, from: u32, to: u32) -> u32 {
        (from..to)
            .map(|k| {
                v.set_integer(vr::FRAME, k as i32);
                v.set_binary(vr::EVENTS, &packet(k, 30 + 7 * k));
                t.take(v).unwrap();
                30 + 7 * k
            })
            .sum()
    }

    #[test]
    fn the_saved_state_does_not_grow_with_the_instants_tracked() {
        let (mut t, mut v) = fresh();
        let before = t.save_state().unwrap().len();
        take_instants(&mut t, &mut v, 1, 20);
        let early = t.save_state().unwrap().len();
        let events = take_instants(&mut t, &mut v, 20, 80);
        let late = t.save_state().unwrap().len();
        println!(
            "state: {before} bytes at instant 0, {early} at 19, {late} at 79 ({events} events)"
        );
        // equal but for postcard's varints of the counters (the last instant's time, the
        // events, the pixels' counts): a byte now and then, where a log of the packets grew by
        // 13 bytes per event (48541, 73374 and 367464 bytes)
        assert!(
            late <= early + 16,
            "{early} bytes at instant 19, {late} at 79"
        );
        assert!(events > 10_000);
    }

    #[test]
    fn corrupt_states_are_refused_by_cause() {
        let (mut t, mut v) = fresh();
        take_instants(&mut t, &mut v, 1, 5);
        let (settings, seen4, memory4): State =
            marths_fmi::state::decode(&t.save_state().unwrap()).unwrap();
        take_instants(&mut t, &mut v, 5, 9);
        let (_, seen8, memory8): State =
            marths_fmi::state::decode(&t.save_state().unwrap()).unwrap();
        let refused = |state: State| {
            let bytes = marths_fmi::state::encode(&state).unwrap();
            EventTrackerFmu::restore(&bytes).err().unwrap().message
        };
        assert_eq!(
            refused((settings.clone(), seen8.clone(), memory4)),
            "FMU state bytes are corrupt: the tracker's memory is of 3906 us, the last instant 8 \
             of 7813 us"
        );
        assert_eq!(
            refused((settings.clone(), seen8.clone(), None)),
            "FMU state bytes are corrupt: a reference without the tracker's memory"
        );
        let unstarted = Seen::default();
        assert_eq!(
            refused((settings.clone(), unstarted, memory8.clone())),
            "FMU state bytes are corrupt: the tracker's memory without a reference"
        );
        let no_reference = Seen {
            reference: None,
            ..seen4
        };
        assert_eq!(
            refused((settings.clone(), no_reference, None)),
            "FMU state bytes are corrupt: instant 4 tracked without a reference"
        );
        let other = Seen {
            reference: Some(reference([640, 480])),
            ..seen8
        };
        assert!(refused((settings, other, memory8)).starts_with(
            "FMU state bytes are corrupt: input event_reference: the reference comes from a \
             640 x 480 px sensor"
        ));
    }

    #[test]
    fn parameters_are_checked_by_name() {
        let bad = |f: &dyn Fn(&mut Values)| {
            let mut v = Values::from_spec(&EventTrackerFmu::spec());
            f(&mut v);
            EventTrackerFmu::new(&mut v).err().unwrap().message
        };
        assert!(bad(&|v| v.set_real(vr::EVENT_THRESHOLD, 0.0)).contains("event_threshold = 0"));
        assert!(bad(&|v| v.set_real(vr::EVENT_REFRACTORY, -1e-6))
            .contains("event_refractory = -0.000001 s"));
        assert!(bad(&|v| v.set_real(vr::CAMERA_RATE, 0.0)).contains("camera_rate"));
        assert!(bad(&|v| v.set_integer(vr::ROI_WIDTH, 400)).contains("roi_width"));
        assert!(bad(&|v| v.set_real(vr::FX, -1.0)).contains("fx"));
        assert!(bad(&|v| v.set_real(vr::DISTANCE, 0.0)).contains("distance"));
        assert!(bad(&|v| v.set_real(vr::LEVER_X, f64::NAN)).contains("lever_x"));
        assert!(bad(&|v| v.set_real(vr::EVENT_ACCELERATION, -1.0))
            .starts_with("event_acceleration = -1 m/s^2"));
        assert!(bad(&|v| v.set_real(vr::EVENT_ANGULAR_ACCELERATION, 0.0))
            .contains("set both above 0 (the motion model) or both to 0 (none)"));
    }
}
