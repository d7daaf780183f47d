//! The wall clock of a paced run: CLOCK_MONOTONIC, absolute sleeps (`clock_nanosleep` with
//! `TIMER_ABSTIME`, resumed after a signal) and a spin over the last `spin` ns before each
//! deadline (the sleep ends `spin` early, the loop then reads the clock until the deadline:
//! the OS's wake-up latency is absorbed when it is shorter than `spin`). Elsewhere than Linux
//! it is `std::time::Instant` and `std::thread::sleep`.

use crate::pacing::{Clock, Nanos};

/// CLOCK_MONOTONIC with a spin of `spin` ns before each deadline.
pub struct MonotonicClock {
    spin: Nanos,
    #[cfg(not(target_os = "linux"))]
    origin: std::time::Instant,
}

impl MonotonicClock {
    pub fn new(spin: Nanos) -> MonotonicClock {
        MonotonicClock {
            spin,
            #[cfg(not(target_os = "linux"))]
            origin: std::time::Instant::now(),
        }
    }

    #[cfg(target_os = "linux")]
    fn sleep_to(&mut self, t: Nanos) {
        let ts = libc::timespec {
            tv_sec: (t / 1_000_000_000) as libc::time_t,
            tv_nsec: (t % 1_000_000_000) as libc::c_long,
        };
        loop {
            // SAFETY: `ts` is a valid timespec; the remainder is not used with TIMER_ABSTIME
            let r = unsafe {
                libc::clock_nanosleep(
                    libc::CLOCK_MONOTONIC,
                    libc::TIMER_ABSTIME,
                    &ts,
                    std::ptr::null_mut(),
                )
            };
            if r != libc::EINTR {
                break;
            }
        }
    }

    #[cfg(not(target_os = "linux"))]
    fn sleep_to(&mut self, t: Nanos) {
        let now = self.now();
        if t > now {
            std::thread::sleep(std::time::Duration::from_nanos(t - now));
        }
    }
}

impl Clock for MonotonicClock {
    #[cfg(target_os = "linux")]
    fn now(&mut self) -> Nanos {
        let mut ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `ts` is a valid out-pointer; CLOCK_MONOTONIC always exists on Linux
        unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
        ts.tv_sec as Nanos * 1_000_000_000 + ts.tv_nsec as Nanos
    }

    #[cfg(not(target_os = "linux"))]
    fn now(&mut self) -> Nanos {
        self.origin.elapsed().as_nanos() as Nanos
    }

    fn sleep_until(&mut self, deadline: Nanos) {
        let wake = deadline.saturating_sub(self.spin);
        if wake > self.now() {
            self.sleep_to(wake);
        }
        while self.now() < deadline {
            std::hint::spin_loop();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn it_is_monotonic_and_sleeps_to_the_deadline() {
        for spin in [0, 50_000] {
            let mut c = MonotonicClock::new(spin);
            let a = c.now();
            c.sleep_until(a + 2_000_000);
            let b = c.now();
            assert!(b >= a + 2_000_000, "woke at {b}, before {}", a + 2_000_000);
            // a deadline in the past returns at once without going back
            c.sleep_until(a);
            assert!(c.now() >= b);
        }
    }
}
