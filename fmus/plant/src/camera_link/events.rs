//! `tracker = events`: the plant's camera as an event camera (docs/MODEL.md "Event camera",
//! "Event camera in the plant"; issue 30).
//!
//! The sensor is a fixed window of the camera, the ROI plus [`EVENT_WINDOW_MARGIN_PX`] on each
//! side (clipped to the sensor), drawn by the CPU ray caster (`marths_camera::RayCaster`, the
//! same scene, lens and speckle as the wgpu render, unquantised intensities). Between two
//! camera instants `t_{k-1}` and `t_k = k / camera_rate` the bodies move linearly (each body's
//! centre and angle interpolated between its poses at the two instants); the interval is cut
//! into `ceil(event_render_rate / camera_rate)` equal parts, and each part is rendered at the
//! times `marths_camera::events::sample_interval` picks (at the part's end, halved while some
//! pixel's log intensity moved by more than [`MAX_THRESHOLDS_PER_RENDER`] thresholds, down to
//! [`MIN_RENDER_INTERVAL_S`]), which feed the DVS pixel model (`DvsSensor`). The events of the
//! interval go to the `EventTracker` at `t_k`, whose measurement of the ROI's face point becomes
//! the node's displacement and rotation as the frame trackers' does (`node_reading`), and, with
//! `events_file`, to an event file, one packet per instant (`*.aedat4`: AEDAT4, `Aedat4Writer`;
//! `*.raw`: Prophesee EVT 3.0, `Evt3Writer`; full-sensor coordinates, microseconds from the
//! start), flushed when the plant is freed. The tracker's reference (the window's render at
//! rest) is kept as the Binary `event_reference` ([`EventCamera::reference`]) and each step's
//! events as the Binary `events` ([`EventCamera::packet`]), for an event tracker FMU.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

pub use marths_camera::events::{encode_packet, PACKET_EVENT_BYTES};
use marths_camera::events::{
    instant_us, sample_interval, Aedat4Writer, DvsParams, DvsSensor, DvsSensorMemory, Event,
    EventReference, EventTracker, EventTrackerMemory, Evt3Writer, SamplingStats,
};
use marths_camera::{
    node_reading, Calibration, CameraError, CameraParams, Intrinsics, PixelRect, RayCaster,
    SceneBox,
};
use nalgebra::Isometry3;
use serde::{Deserialize, Serialize};

use super::patch::patch_half;
use super::scene::fill_scene;
use super::settings::{CameraSettings, EventSettings};
use crate::virtual_bay::BodyPose;

/// Margin of the event sensor's window beyond the ROI on each side [px] (8.1 mm on the face:
/// the El Centro x0.8 loop moves the node by about 5 mm; beyond the margin the ROI's events
/// find no reference and the tracker degrades).
pub const EVENT_WINDOW_MARGIN_PX: u32 = 20;

/// The adaptive sampling's bound: no pixel's log intensity moves by more than this many
/// thresholds between two renders.
pub const MAX_THRESHOLDS_PER_RENDER: f64 = 2.0;

/// The shortest render interval of the adaptive sampling [s].
pub const MIN_RENDER_INTERVAL_S: f64 = 1e-6;

/// The event camera of `tracker = events` (module doc).
pub struct EventCamera {
    caster: RayCaster,
    cam: Isometry3<f64>,
    k: Intrinsics,
    window: PixelRect,
    patch_half: [f64; 2],
    sensor: DvsSensor,
    tracker: EventTracker,
    lever: [f64; 2],
    /// Renders per camera interval at least.
    parts: u32,
    rate_hz: f64,
    /// The poses at the last instant, and a buffer of interpolated ones.
    prev: Vec<BodyPose>,
    between: Vec<BodyPose>,
    scene: Vec<SceneBox>,
    events: Vec<Event>,
    /// The events since the last [`EventCamera::packet`], and its bytes.
    unsent: Vec<Event>,
    packet: Vec<u8>,
    /// The tracker's reference as the Binary `event_reference` (`EventReference`).
    reference: Vec<u8>,
    stats: SamplingStats,
    file: Option<EventFile>,
}

/// What the event camera carries from one instant to the next (the part of the plant's FMU
/// state that is the event camera's): the DVS sensor's memory (`DvsSensorMemory`: per pixel its
/// levels, reference and refractory end; the time, the noise generator, the counts), the event
/// tracker's (`EventTrackerMemory`, its motion model's filter included), the bodies' poses at
/// the last instant (each body's centre and angle, which the renders interpolate from), the last
/// instant's events, the events not yet output as a packet and the sampling's counts. The rule:
/// an event camera built with the same settings for the same bay at rest and given this memory
/// ([`EventCamera::set_memory`]) is that camera bit for bit. Not with `events_file`: a file
/// written cannot be rewound, so the plant refuses FMU state with it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EventCameraMemory {
    sensor: DvsSensorMemory,
    tracker: EventTrackerMemory,
    /// Per body: centre [m] and angle [rad] at the last instant.
    prev: Vec<([f64; 3], f64)>,
    events: Vec<Event>,
    unsent: Vec<Event>,
    stats: SamplingStats,
}

/// The `events_file` writer, by the file's extension.
enum EventFile {
    /// `.aedat4`: iniVation AEDAT4 (read back by the PyPI decoder `aedat` in the tests).
    Aedat4(Aedat4Writer<BufWriter<File>>),
    /// `.raw`: Prophesee EVT 3.0.
    Evt3(Evt3Writer<BufWriter<File>>),
}

impl EventFile {
    fn write(&mut self, events: &[Event]) -> Result<(), String> {
        match self {
            EventFile::Aedat4(w) => w.write(events),
            EventFile::Evt3(w) => w.write(events),
        }
    }

    fn finish(self) -> Result<(), String> {
        match self {
            EventFile::Aedat4(w) => w.finish().map(drop),
            EventFile::Evt3(w) => w.finish().map(drop),
        }
    }
}

impl std::fmt::Debug for EventCamera {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EventCamera")
            .field("window", &self.window)
            .field("counts", &self.sensor.counts())
            .finish_non_exhaustive()
    }
}

/// The event sensor's window: `roi` and the margin, inside the `width` x `height` sensor.
pub fn event_window(roi: &PixelRect, width: u32, height: u32) -> PixelRect {
    let m = EVENT_WINDOW_MARGIN_PX;
    let x = roi.x.saturating_sub(m);
    let y = roi.y.saturating_sub(m);
    PixelRect {
        x,
        y,
        width: (roi.x + roi.width + m).min(width) - x,
        height: (roi.y + roi.height + m).min(height) - y,
    }
}

fn err(e: CameraError) -> String {
    format!("event camera: {e}")
}

impl EventCamera {
    /// The event camera of `camera` (its ROI, rate and event settings) and `params` (the plant
    /// camera's lens and pose) over the window around the ROI, its reference the bay at rest
    /// `rest` at time 0; the tracked face point at `lever` [m] from the node.
    pub fn new(
        camera: &CameraSettings,
        params: &CameraParams,
        calibration: Calibration,
        lever: [f64; 2],
        plate_half: [f64; 3],
        rest: &[BodyPose],
    ) -> Result<EventCamera, String> {
        let settings = camera
            .events
            .as_ref()
            .ok_or("event camera: tracker = events has no event settings (internal error)")?;
        let (roi, rate_hz) = (camera.roi(), camera.rate_hz);
        let dvs = settings.dvs();
        dvs.validate()?;
        let window = event_window(&roi, params.width, params.height);
        let caster = RayCaster::new(params.clone(), Some(window)).map_err(err)?;
        let (cam, k) = (params.camera_from_world, params.intrinsics);
        let half = patch_half(&window, &k, plate_half);
        let mut scene = Vec::with_capacity(rest.len());
        fill_scene(&mut scene, rest, half, &window, &cam, &k);
        let mut image = Vec::new();
        caster.render(&scene, &mut image).map_err(err)?;
        let sensor = DvsSensor::new(dvs, window, &image, 0.0)?;
        let tracker = EventTracker::new(&dvs, &image, window, roi, calibration, settings.motion, 0)
            .map_err(err)?;
        let mut reference = Vec::new();
        EventReference {
            sensor: [params.width, params.height],
            rect: window,
            intensities: image,
        }
        .encode_into(&mut reference)
        .map_err(|e| format!("event camera: event_reference: {e}"))?;
        let file = match &settings.file {
            Some(path) => Some(open_file(path, params.width, params.height)?),
            None => None,
        };
        Ok(EventCamera {
            caster,
            cam,
            k,
            window,
            patch_half: half,
            sensor,
            tracker,
            lever,
            parts: (settings.render_rate_hz / rate_hz).ceil().max(1.0) as u32,
            rate_hz,
            prev: rest.to_vec(),
            between: rest.to_vec(),
            scene,
            events: Vec::new(),
            unsent: Vec::new(),
            packet: Vec::new(),
            reference,
            stats: SamplingStats::default(),
            file,
        })
    }

    /// ON and OFF events so far.
    pub fn counts(&self) -> (u64, u64) {
        self.sensor.counts()
    }

    /// The events of the last instant.
    pub fn last_events(&self) -> &[Event] {
        &self.events
    }

    /// The events since the last call as the FMI 3.0 Binary output `events` ([`encode_packet`]).
    pub fn packet(&mut self) -> &[u8] {
        encode_packet(&self.unsent, &mut self.packet);
        self.unsent.clear();
        &self.packet
    }

    /// The tracker's reference, the window at rest, as the FMI 3.0 Binary output
    /// `event_reference` (`marths_camera::events::EventReference`).
    pub fn reference(&self) -> &[u8] {
        &self.reference
    }

    /// Renders so far.
    pub fn renders(&self) -> u64 {
        self.stats.renders
    }

    /// What it carries to the next instant (see [`EventCameraMemory`]).
    pub fn memory(&self) -> EventCameraMemory {
        EventCameraMemory {
            sensor: self.sensor.memory(),
            tracker: self.tracker.memory(),
            prev: self.prev.iter().map(|p| (p.translation, p.angle)).collect(),
            events: self.events.clone(),
            unsent: self.unsent.clone(),
            stats: self.stats,
        }
    }

    /// Take up `memory` of an event camera built with the same settings for the same bay at
    /// rest, whose last instant was `frame`: this camera then takes the next instants as that
    /// one, bit for bit. A memory that does not fit (another window or bay, or not of instant
    /// `frame`) is refused by cause and leaves the camera as it was.
    pub fn set_memory(&mut self, memory: &EventCameraMemory, frame: i32) -> Result<(), String> {
        if memory.prev.len() != self.prev.len() {
            return Err(format!(
                "event camera: the saved memory holds {} bodies, but the bay has {}",
                memory.prev.len(),
                self.prev.len()
            ));
        }
        let index = u64::try_from(frame).map_err(|_| format!("event camera: frame {frame}"))?;
        let (t, t_us) = (index as f64 / self.rate_hz, instant_us(index, self.rate_hz));
        if memory.sensor.time() != t || memory.tracker.t_last_us() != t_us {
            return Err(format!(
                "event camera: the saved memory is of the instants at {} s (sensor) and {} us \
                 (tracker), not of the last frame {frame} at {t} s",
                memory.sensor.time(),
                memory.tracker.t_last_us()
            ));
        }
        let before = self.sensor.memory();
        self.sensor.set_memory(&memory.sensor)?;
        if let Err(e) = self.tracker.set_memory(&memory.tracker) {
            self.sensor.set_memory(&before)?;
            return Err(err(e));
        }
        for (p, (translation, angle)) in self.prev.iter_mut().zip(&memory.prev) {
            p.translation = *translation;
            p.angle = *angle;
        }
        self.events.clone_from(&memory.events);
        self.unsent.clone_from(&memory.unsent);
        self.stats = memory.stats;
        Ok(())
    }

    /// Frame `index` (> 0) of the bodies at `poses`, at `index / camera_rate`: the events since
    /// the last instant, tracked; the node's displacement [m] and rotation [rad].
    pub fn take(&mut self, poses: &[BodyPose], index: i32) -> Result<(f64, f64), String> {
        if poses.len() != self.prev.len() {
            return Err("event camera: the bay's bodies changed (internal error)".into());
        }
        let t1 = index as f64 / self.rate_hz;
        let t0 = self.sensor.time();
        if t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater) {
            return Err(format!(
                "event camera: frame {index} at {t1} s is not after the last sample at {t0} s"
            ));
        }
        self.events.clear();
        let Self {
            caster,
            cam,
            k,
            window,
            patch_half,
            sensor,
            prev,
            between,
            scene,
            events,
            stats,
            parts,
            ..
        } = self;
        let mut render = |t: f64, out: &mut Vec<f32>| -> Result<(), CameraError> {
            let s = ((t - t0) / (t1 - t0)).clamp(0.0, 1.0);
            for ((b, a), c) in between.iter_mut().zip(prev.iter()).zip(poses) {
                for i in 0..3 {
                    b.translation[i] = a.translation[i] + s * (c.translation[i] - a.translation[i]);
                }
                b.angle = a.angle + s * (c.angle - a.angle);
            }
            fill_scene(scene, between, *patch_half, window, cam, k);
            caster.render(scene, out)
        };
        for part in 1..=*parts {
            let end = if part == *parts {
                t1
            } else {
                t0 + (t1 - t0) * part as f64 / *parts as f64
            };
            sample_interval(
                sensor,
                end,
                MAX_THRESHOLDS_PER_RENDER,
                MIN_RENDER_INTERVAL_S,
                &mut render,
                events,
                stats,
            )
            .map_err(err)?;
        }
        for (p, c) in self.prev.iter_mut().zip(poses) {
            p.translation = c.translation;
            p.angle = c.angle;
        }
        let t_us = instant_us(index as u64, self.rate_hz);
        let m = self.tracker.track(&self.events, t_us).map_err(err)?;
        self.unsent.extend_from_slice(&self.events);
        if let Some(f) = self.file.as_mut() {
            f.write(&self.events)
                .map_err(|e| format!("events_file: {e}"))?;
        }
        Ok(node_reading(&m, self.lever))
    }
}

/// The event file `path` of a `width` x `height` sensor, its format by the extension.
fn open_file(path: &Path, width: u32, height: u32) -> Result<EventFile, String> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if !matches!(ext, "aedat4" | "raw") {
        return Err(format!(
            "events_file = {}: name it *.aedat4 (AEDAT4) or *.raw (Prophesee EVT 3.0)",
            path.display()
        ));
    }
    let f = File::create(path)
        .map_err(|e| format!("events_file = {}: cannot create it: {e}", path.display()))?;
    let out = BufWriter::new(f);
    let named = |e: String| format!("events_file = {}: {e}", path.display());
    Ok(if ext == "aedat4" {
        EventFile::Aedat4(Aedat4Writer::new(out, width, height).map_err(named)?)
    } else {
        EventFile::Evt3(Evt3Writer::new(out, width, height).map_err(named)?)
    })
}

impl Drop for EventCamera {
    fn drop(&mut self) {
        if let Some(f) = self.file.take() {
            let _ = f.finish();
        }
    }
}

/// The DVS parameters of the settings.
impl EventSettings {
    pub fn dvs(&self) -> DvsParams {
        DvsParams {
            threshold_on: self.threshold,
            threshold_off: self.threshold,
            threshold_sigma: self.threshold_sigma,
            refractory_s: self.refractory_s,
            cutoff_hz: self.cutoff_hz,
            ..DvsParams::default()
        }
    }
}
