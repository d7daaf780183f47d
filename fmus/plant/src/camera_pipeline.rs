//! The camera link run in step with the plant, or one communication step behind it on a
//! second thread (parameter `camera_pipeline`).
//!
//! Inline (the default): the frames due in a step are drawn and tracked in that step, and their
//! reading is output at its end (no delay at `camera_rate` = 1024 Hz).
//!
//! Pipelined: at the end of step n the frames due in it go to a render thread, which draws and
//! tracks them while the master runs the other FMUs, waits for the next release and steps the
//! plant's physics of step n + 1; at the end of step n + 1 the plant waits for that reading
//! and outputs it (the reading is one communication step late: one sample at 1024 Hz), then
//! sends the frames of step n + 1. The frames are the same, drawn in the same order from the
//! same poses, so a pipelined run's readings are those of the inline run one step later, bit
//! for bit. A camera error of step n surfaces as the error of step n + 1.
//!
//! The hand-offs spin: the render thread waits for its next job, and the plant for the reading
//! in flight, by polling the channel for up to [`HANDOFF_SPIN`] before blocking on it, and
//! between polls it yields its CPU (`sched_yield`), so that a waiter never holds the core of the
//! thread it waits for when the two share one. A thread blocked on a channel is woken by the
//! kernel when the other sends, which on a virtual machine whose idle vCPU was halted, or on a
//! kernel without preemption, can take longer than a period; a thread still polling is not
//! woken at all. The cost is the render thread's core, held while a paced run waits between
//! steps (at a real-time factor of at least `period / HANDOFF_SPIN`).
//!
//! FMU state: the camera's memory after the frames in flight and the reading in flight are part
//! of it ([`CameraPipeline::memory`] waits for the render thread); a restored state outputs
//! that reading at the next step and tracks on from that memory, as the uninterrupted run
//! would.

use std::sync::mpsc::{channel, Receiver, RecvError, Sender, TryRecvError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use marths_camera::PixelRect;

use crate::camera_link::{CameraLink, CameraMemory, CameraReading, CameraSettings};
use crate::virtual_bay::BodyPose;

/// Draw and track these frames in order; the reply is the last reading.
type Job = Vec<Vec<BodyPose>>;

type Reply = Result<CameraReading, String>;

/// How long a hand-off polls before it blocks (module doc): two periods at 1024 Hz.
pub const HANDOFF_SPIN: Duration = Duration::from_micros(2000);

/// The next message of `rx`: polled (yielding between polls) for up to `spin`, then waited for
/// (module doc).
fn recv_spinning<T>(rx: &Receiver<T>, spin: Duration) -> Result<T, RecvError> {
    let start = Instant::now();
    loop {
        match rx.try_recv() {
            Ok(v) => return Ok(v),
            Err(TryRecvError::Disconnected) => return Err(RecvError),
            Err(TryRecvError::Empty) if start.elapsed() >= spin => return rx.recv(),
            Err(TryRecvError::Empty) => std::thread::yield_now(),
        }
    }
}

/// The render thread and what is in flight.
struct Worker {
    /// The camera, locked by the render thread while it serves a job.
    link: Arc<Mutex<CameraLink>>,
    jobs: Option<Sender<Job>>,
    replies: Receiver<Reply>,
    handle: Option<JoinHandle<()>>,
    /// A job was sent and its reply not yet received.
    in_flight: bool,
    /// A reply received before it was due (by [`CameraPipeline::memory`]).
    ready: Option<Reply>,
}

impl Worker {
    fn send(&mut self, job: Job) -> Result<(), String> {
        self.jobs
            .as_ref()
            .and_then(|j| j.send(job).ok())
            .ok_or_else(|| "virtual camera: the render thread has stopped (internal error)".into())
            .map(|()| self.in_flight = true)
    }

    /// The reply of the job in flight (or the one received early), None when there is none.
    fn collect(&mut self) -> Option<Reply> {
        if let Some(r) = self.ready.take() {
            return Some(r);
        }
        if !self.in_flight {
            return None;
        }
        self.in_flight = false;
        Some(
            recv_spinning(&self.replies, HANDOFF_SPIN).unwrap_or_else(|_| {
                Err("virtual camera: the render thread has stopped (internal error)".into())
            }),
        )
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.jobs = None; // the thread ends at the closed channel
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

enum Run {
    Inline(Box<CameraLink>),
    Pipelined(Worker),
}

/// The camera of the virtual plant, inline or pipelined (module doc).
pub struct CameraPipeline {
    settings: CameraSettings,
    adapter: String,
    run: Mutex<Run>,
}

impl std::fmt::Debug for CameraPipeline {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CameraPipeline")
            .field("settings", &self.settings)
            .field("adapter", &self.adapter)
            .finish_non_exhaustive()
    }
}

/// Run one job on the camera; a panic is an error, not an unwind out of the thread.
fn serve(link: &Mutex<CameraLink>, frames: Job) -> Reply {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let mut link = link.lock().unwrap_or_else(|e| e.into_inner());
        let mut r = Ok(link.reading());
        for poses in &frames {
            r = link.capture(poses, None);
            if r.is_err() {
                break;
            }
        }
        r
    }))
    .unwrap_or_else(|_| Err("virtual camera: the render thread panicked (internal error)".into()))
}

/// The camera of a pipelined run once nothing is in flight (what was is kept as `ready`).
fn idle(w: &mut Worker) -> std::sync::MutexGuard<'_, CameraLink> {
    if w.ready.is_none() {
        w.ready = w.collect();
    }
    w.link.lock().unwrap_or_else(|e| e.into_inner())
}

impl CameraPipeline {
    /// Run `link` inline, or on a render thread when its settings ask for the pipeline.
    pub fn new(link: CameraLink) -> Result<CameraPipeline, String> {
        let settings = link.settings().clone();
        let adapter = link.adapter().to_string();
        let run = if settings.pipelined {
            let (jobs, inbox) = channel::<Job>();
            let (outbox, replies) = channel::<Reply>();
            let link = Arc::new(Mutex::new(link));
            let served = link.clone();
            let handle = std::thread::Builder::new()
                .name("plant-camera".into())
                .spawn(move || {
                    while let Ok(job) = recv_spinning(&inbox, HANDOFF_SPIN) {
                        if outbox.send(serve(&served, job)).is_err() {
                            break;
                        }
                    }
                })
                .map_err(|e| format!("virtual camera: cannot start the render thread: {e}"))?;
            Run::Pipelined(Worker {
                link,
                jobs: Some(jobs),
                replies,
                handle: Some(handle),
                in_flight: false,
                ready: None,
            })
        } else {
            Run::Inline(Box::new(link))
        };
        Ok(CameraPipeline {
            settings,
            adapter,
            run: Mutex::new(run),
        })
    }

    /// The settings it was built with.
    pub fn settings(&self) -> &CameraSettings {
        &self.settings
    }

    /// Adapter in use (name, backend, device type).
    pub fn adapter(&self) -> &str {
        &self.adapter
    }

    fn run(&mut self) -> &mut Run {
        // a poisoned lock only means a panic elsewhere while holding it; the data is plain
        self.run.get_mut().unwrap_or_else(|e| e.into_inner())
    }

    /// The end of a step whose due frames are `frames` (module doc), drawn in the window `aoi`
    /// with `tracker = external` (which runs inline only): the reading to output now, None to
    /// keep the last one.
    pub fn step(
        &mut self,
        frames: Vec<Vec<BodyPose>>,
        aoi: Option<PixelRect>,
    ) -> Result<Option<CameraReading>, String> {
        match self.run() {
            Run::Inline(link) => {
                let mut reading = None;
                for poses in &frames {
                    reading = Some(link.capture(poses, aoi)?);
                }
                Ok(reading)
            }
            Run::Pipelined(w) => {
                let out = w.collect().transpose()?;
                if !frames.is_empty() {
                    w.send(frames)?;
                }
                Ok(out)
            }
        }
    }

    /// The last frame encoded ([`CameraLink::image`]; `tracker = external` runs inline, a
    /// pipelined camera has none).
    pub fn image(&mut self) -> &[u8] {
        match self.run() {
            Run::Inline(link) => link.image(),
            Run::Pipelined(_) => &[],
        }
    }

    /// The event camera's ON and OFF events so far (`tracker = events`, which runs inline).
    pub fn event_counts(&mut self) -> Option<(u64, u64)> {
        match self.run() {
            Run::Inline(link) => link.event_camera().map(|e| e.counts()),
            Run::Pipelined(_) => None,
        }
    }

    /// The event camera's events since the last call as the Binary `events`
    /// ([`crate::camera_link::encode_packet`]; `tracker = events`, which runs inline).
    pub fn event_packet(&mut self) -> Option<&[u8]> {
        match self.run() {
            Run::Inline(link) => link.event_camera_mut().map(|e| e.packet()),
            Run::Pipelined(_) => None,
        }
    }

    /// The event camera's reference as the Binary `event_reference`
    /// ([`crate::camera_link::EventCamera::reference`]; `tracker = events`, which runs inline).
    pub fn event_reference(&mut self) -> Option<&[u8]> {
        match self.run() {
            Run::Inline(link) => link.event_camera().map(|e| e.reference()),
            Run::Pipelined(_) => None,
        }
    }

    /// Whether the camera was built with `settings` for the bay at rest in `rest`
    /// ([`CameraLink::fits`]).
    pub fn fits(&self, settings: &CameraSettings, rest: &[BodyPose]) -> bool {
        let mut run = self.run.lock().unwrap_or_else(|e| e.into_inner());
        match &mut *run {
            Run::Inline(link) => link.fits(settings, rest),
            Run::Pipelined(w) => idle(w).fits(settings, rest),
        }
    }

    /// What the camera carries to its next frame, after the frames in flight (waiting for
    /// them), and the reading in flight (None inline or when nothing is in flight).
    pub fn memory(&self) -> Result<(CameraMemory, Option<CameraReading>), String> {
        let mut run = self.run.lock().unwrap_or_else(|e| e.into_inner());
        match &mut *run {
            Run::Inline(link) => Ok((link.memory(), None)),
            Run::Pipelined(w) => {
                let memory = idle(w).memory();
                Ok((memory, w.ready.clone().transpose()?))
            }
        }
    }

    /// Take up a saved [`Self::memory`]: what was in flight is dropped, `pending` is output at
    /// the next step.
    pub fn set_memory(
        &mut self,
        memory: &CameraMemory,
        pending: Option<CameraReading>,
    ) -> Result<(), String> {
        match self.run() {
            Run::Inline(link) => link.set_memory(memory),
            Run::Pipelined(w) => {
                let _ = w.collect();
                w.ready = pending.map(Ok);
                let mut link = w.link.lock().unwrap_or_else(|e| e.into_inner());
                link.set_memory(memory)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spinning_receive_gets_every_message_in_order_and_sees_a_closed_channel() {
        for spin in [Duration::ZERO, Duration::from_millis(1), HANDOFF_SPIN] {
            let (tx, rx) = channel();
            tx.send(1).unwrap();
            assert_eq!(recv_spinning(&rx, spin), Ok(1));
            // sent after the spin has begun (or after it ended: then the blocking receive)
            let late = std::thread::spawn(move || {
                std::thread::sleep(Duration::from_millis(3));
                tx.send(2).unwrap();
                tx.send(3).unwrap();
            });
            assert_eq!(recv_spinning(&rx, spin), Ok(2));
            assert_eq!(recv_spinning(&rx, spin), Ok(3));
            late.join().unwrap();
            assert_eq!(recv_spinning(&rx, spin), Err(RecvError));
        }
    }
}
