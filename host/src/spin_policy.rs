//! How long a paced loop spins before each deadline instead of sleeping to it
//! (crate::monotonic_clock spins the last `spin` ns of each wait).
//!
//! The rule:
//! - A spin given ([`crate::Realtime::spin_us`], crate::cosim::Pace::spin_ns): that spin.
//! - Left out: the whole wait (the loop never sleeps and holds its core). A sleeping thread
//!   wakes when the kernel gets to it, and on a kernel without preemption or in a virtual
//!   machine whose idle vCPU is halted that can be milliseconds later; a thread that never
//!   sleeps is not woken at all.
//! - Left out, at SCHED_FIFO, with the kernel's RT throttling on (`kernel.sched_rt_runtime_us`
//!   R below `kernel.sched_rt_period_us` T): a FIFO thread that never sleeps would be stopped
//!   for T - R of every T, so the loop spins [`THROTTLED_SPIN_NS`] and sleeps the rest, with a
//!   note naming the two ways out (`sysctl kernel.sched_rt_runtime_us=-1`, or normal priority).

/// The spin under SCHED_FIFO with RT throttling \[ns\]: longer than the wake-up latency of an
/// idle, preemptible kernel, short against the period of 1/1024 s.
pub const THROTTLED_SPIN_NS: u64 = 50_000;

/// The kernel's RT bandwidth limit: FIFO threads may run `runtime_us` of every `period_us`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RtThrottle {
    pub runtime_us: i64,
    pub period_us: i64,
}

impl RtThrottle {
    /// The kernel's setting, None when it cannot be read (not Linux); whether it limits is
    /// [`RtThrottle::limits`].
    pub fn current() -> Option<RtThrottle> {
        let read = |name: &str| -> Option<i64> {
            std::fs::read_to_string(format!("/proc/sys/kernel/{name}"))
                .ok()?
                .trim()
                .parse()
                .ok()
        };
        Some(RtThrottle {
            runtime_us: read("sched_rt_runtime_us")?,
            period_us: read("sched_rt_period_us")?,
        })
    }

    /// Whether a FIFO thread that never sleeps would be stopped.
    pub fn limits(&self) -> bool {
        self.runtime_us >= 0 && self.runtime_us < self.period_us
    }
}

/// The spin of a run \[ns\] and the note when the asked one is not used (module doc): `asked`
/// the spin given (None: the whole wait), the wall period \[ns\], whether SCHED_FIFO is in
/// force and the kernel's RT setting (None: unknown). The whole wait is the period rounded up (no wait is
/// longer).
pub fn spin_ns(
    asked: Option<u64>,
    period_ns: f64,
    fifo: bool,
    throttle: Option<RtThrottle>,
) -> (u64, Option<String>) {
    if let Some(s) = asked {
        return (s, None);
    }
    match throttle.filter(|t| fifo && t.limits()) {
        Some(t) => (
            THROTTLED_SPIN_NS,
            Some(format!(
                "note: the loop sleeps to {} us before each deadline instead of spinning the \
                 whole wait: at SCHED_FIFO the kernel's RT throttling (kernel.sched_rt_runtime_us \
                 = {} of kernel.sched_rt_period_us = {}) would stop a thread that never sleeps \
                 for {} ms of every {} ms; spin with `sudo sysctl kernel.sched_rt_runtime_us=-1` \
                 (on an isolated core) or by asking for no SCHED_FIFO priority",
                THROTTLED_SPIN_NS / 1000,
                t.runtime_us,
                t.period_us,
                (t.period_us - t.runtime_us) / 1000,
                t.period_us / 1000
            )),
        ),
        None => (period_ns.ceil().max(0.0) as u64, None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: f64 = 976_562.5;
    const DEBIAN: RtThrottle = RtThrottle {
        runtime_us: 950_000,
        period_us: 1_000_000,
    };

    #[test]
    fn an_asked_spin_is_kept() {
        for fifo in [false, true] {
            assert_eq!(spin_ns(Some(0), P, fifo, Some(DEBIAN)), (0, None));
            assert_eq!(spin_ns(Some(20_000), P, fifo, None), (20_000, None));
        }
    }

    #[test]
    fn by_default_the_loop_spins_the_whole_wait() {
        assert_eq!(spin_ns(None, P, false, Some(DEBIAN)), (976_563, None));
        assert_eq!(spin_ns(None, 2.0 * P, true, None), (1_953_125, None));
        let unlimited = RtThrottle {
            runtime_us: -1,
            ..DEBIAN
        };
        assert!(!unlimited.limits());
        assert_eq!(spin_ns(None, P, true, Some(unlimited)), (976_563, None));
    }

    #[test]
    fn a_throttled_fifo_loop_sleeps_and_says_why() {
        let (s, note) = spin_ns(None, P, true, Some(DEBIAN));
        assert_eq!(s, THROTTLED_SPIN_NS);
        let note = note.unwrap();
        assert!(
            note.contains("sched_rt_runtime_us = 950000")
                && note.contains("50 ms of every 1000 ms")
        );
        assert!(note.contains("sysctl kernel.sched_rt_runtime_us=-1") && !note.contains('\n'));
    }
}
