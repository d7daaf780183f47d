//! The watchdog of a run with a per-call timeout ([`super::Config::step_timeout`]): a thread
//! beside the loop that ends a run whose FMU call does not return.
//!
//! Rule: the loop marks the start of every FMU call (instance, call, simulated time) with a
//! beat; when no beat comes for longer than the timeout, the call in progress is hung. A call
//! that does not return cannot be abandoned inside the process (its instance may hold locks
//! and its stack is in use), so the watchdog hands the rows recorded so far and a message
//! naming the instance, the call and the simulated time to the run's
//! [`super::Config::on_hang`] (or prints the message when there is none) and ends the process
//! with exit status [`EXIT_HUNG`].

use std::sync::atomic::{AtomicBool, AtomicU64, AtomicU8, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::recording::Recording;

/// The exit status of a process whose run hung (the status of coreutils' `timeout`).
pub const EXIT_HUNG: i32 = 124;

/// What a hung run leaves: the message and the rows recorded before the hung call.
pub struct Hang {
    pub message: String,
    pub recording: Recording,
}

/// The FMU calls the loop marks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub(super) enum Call {
    Initialize,
    SetInputs,
    DoStep,
    GetOutputs,
}

impl Call {
    const ALL: [Call; 4] = [
        Call::Initialize,
        Call::SetInputs,
        Call::DoStep,
        Call::GetOutputs,
    ];

    fn name(self) -> &'static str {
        match self {
            Call::Initialize => "initialization (enter/exit initialization mode)",
            Call::SetInputs => "setting the inputs",
            Call::DoStep => "doStep",
            Call::GetOutputs => "getting the outputs",
        }
    }
}

/// What the loop and the watchdog share: the number of beats and the call in progress
/// (instance index, call, simulated time), all atomics, so a beat costs no allocation.
pub(super) struct Shared {
    beats: AtomicU64,
    done: AtomicBool,
    instance: AtomicUsize,
    call: AtomicU8,
    time_bits: AtomicU64,
}

impl Shared {
    pub fn new() -> Shared {
        Shared {
            beats: AtomicU64::new(0),
            done: AtomicBool::new(false),
            instance: AtomicUsize::new(0),
            call: AtomicU8::new(Call::Initialize as u8),
            time_bits: AtomicU64::new(0),
        }
    }

    /// Mark the start of `call` of instance `i` at simulated time `t`.
    pub fn beat(&self, i: usize, call: Call, t: f64) {
        self.instance.store(i, Ordering::Relaxed);
        self.call.store(call as u8, Ordering::Relaxed);
        self.time_bits.store(t.to_bits(), Ordering::Relaxed);
        self.beats.fetch_add(1, Ordering::Release);
    }

    /// The run is over: the watchdog stops.
    pub fn finish(&self) {
        self.done.store(true, Ordering::Release);
    }

    fn current(&self) -> (usize, Call, f64) {
        let c = self.call.load(Ordering::Relaxed);
        let call = Call::ALL
            .into_iter()
            .find(|x| *x as u8 == c)
            .unwrap_or(Call::DoStep);
        (
            self.instance.load(Ordering::Relaxed),
            call,
            f64::from_bits(self.time_bits.load(Ordering::Relaxed)),
        )
    }
}

/// Watch `shared` until the run finishes; on a hang, hand over `rec`'s rows and end the
/// process (module doc).
pub(super) fn watch(
    shared: &Shared,
    timeout: Duration,
    rec: &Mutex<Recording>,
    site: &(dyn Fn(usize, f64) -> String + Sync),
    on_hang: Option<&(dyn Fn(Hang) + Sync)>,
) {
    let poll = (timeout / 10).clamp(Duration::from_millis(1), Duration::from_millis(50));
    let mut seen = shared.beats.load(Ordering::Acquire);
    let mut since = Instant::now();
    while !shared.done.load(Ordering::Acquire) {
        std::thread::park_timeout(poll);
        let now = shared.beats.load(Ordering::Acquire);
        if now != seen {
            seen = now;
            since = Instant::now();
            continue;
        }
        if since.elapsed() <= timeout || shared.done.load(Ordering::Acquire) {
            continue;
        }
        let (i, call, t) = shared.current();
        let recording = rec.lock().map(|r| r.clone()).unwrap_or_default();
        let message = format!(
            "{}: {} did not return within the step timeout of {} s; the FMU hangs (the run ends here, {} rows kept)",
            site(i, t),
            call.name(),
            timeout.as_secs_f64(),
            recording.rows()
        );
        match on_hang {
            Some(f) => f(Hang { message, recording }),
            None => eprintln!("error: {message}"),
        }
        std::process::exit(EXIT_HUNG);
    }
}
