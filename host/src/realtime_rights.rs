//! What a paced run asks of the OS for its loop thread: memory locked (`mlockall`, current and
//! future pages), the `SCHED_FIFO` policy at [`Request::priority`] and the thread pinned to
//! [`Request::cpu`]. A request the user has no right to is not a failure: it is left out with a
//! one-line note naming the remedy (a laptop user still runs). Out-of-range values are errors
//! ([`check`]). The loop (crate::cosim) asks for memory and priority before it instantiates the FMUs, so
//! that the threads an FMU starts then (a render thread, a software rasterizer's workers)
//! inherit the priority, and pins the loop thread only when the loop starts ([`Granted::pin`]:
//! those threads stay free to run on the other cores). What was changed on the calling thread
//! is restored when the [`Granted`] guard is dropped, so the threads started after the run
//! (plots, indices) run as before.
//!
//! Memory is locked only where it cannot make a later allocation fail: as root, with
//! CAP_IPC_LOCK, or with an unlimited RLIMIT_MEMLOCK (with a finite limit, `MCL_FUTURE` makes
//! any allocation past it fail).

use serde::Serialize;

use crate::error::Error;

/// The rights a paced run asks for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Request {
    /// SCHED_FIFO priority (1..=99 on Linux).
    pub priority: Option<i32>,
    /// The CPU to pin the loop thread to.
    pub cpu: Option<usize>,
}

/// What was granted (serialized into a run's deadline report) and the notes on what was not.
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Rights {
    pub memory_locked: bool,
    /// The SCHED_FIFO priority in force, None at the normal policy.
    pub fifo_priority: Option<i32>,
    /// The CPU the loop was pinned to.
    pub cpu: Option<usize>,
    /// One line per request not granted.
    pub notes: Vec<String>,
}

/// Where to grant the rights (the end of each note).
pub const REMEDY: &str = "grant it with `sudo setcap cap_sys_nice,cap_ipc_lock+ep` on the \
                          program's executable or rtprio / memlock in \
                          /etc/security/limits.conf";

/// Check the values of a request (not the rights): the priority within SCHED_FIFO's range and
/// the CPU one this process may run on. The error ([`Error::Options`] of `priority` or `cpu`)
/// names the accepted values.
pub fn check(req: &Request) -> Result<(), Error> {
    if let Some(p) = req.priority {
        let (lo, hi) = priority_range();
        if p < lo || p > hi {
            return Err(Error::options(
                "priority",
                p,
                format!(
                    "SCHED_FIFO priorities are {lo}..={hi} on this system; pick one in that \
                     range (higher preempts lower)"
                ),
            ));
        }
    }
    if let Some(k) = req.cpu {
        let allowed = allowed_cpus();
        if !allowed.contains(&k) {
            return Err(Error::options(
                "cpu",
                k,
                format!(
                    "this process may run on CPUs {}; pick one of them",
                    list(&allowed)
                ),
            ));
        }
    }
    Ok(())
}

fn list(cpus: &[usize]) -> String {
    cpus.iter()
        .map(|c| c.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The guard of what was granted: dropping it restores the thread's policy, affinity and
/// unlocks memory.
pub struct Granted {
    pub rights: Rights,
    #[cfg(target_os = "linux")]
    restore: linux::Saved,
}

impl Granted {
    /// Pin the calling thread to `cpu` (a note when not granted); undone on drop.
    pub fn pin(&mut self, cpu: Option<usize>) {
        #[cfg(target_os = "linux")]
        if let Some(k) = cpu {
            linux::pin(k, &mut self.rights, &mut self.restore);
        }
        #[cfg(not(target_os = "linux"))]
        if cpu.is_some() {
            self.rights.notes.push(
                "note: pinning to a CPU is implemented on Linux only; the loop is not pinned"
                    .into(),
            );
        }
    }
}

impl Drop for Granted {
    fn drop(&mut self) {
        #[cfg(target_os = "linux")]
        linux::restore(&self.restore);
    }
}

/// Ask for memory locking and for `req` on the calling thread (module doc).
pub fn acquire(req: &Request) -> Granted {
    #[cfg(target_os = "linux")]
    {
        let (rights, restore) = linux::acquire(req);
        Granted { rights, restore }
    }
    #[cfg(not(target_os = "linux"))]
    {
        let mut rights = Rights::default();
        if req.priority.is_some() || req.cpu.is_some() {
            rights
                .notes
                .push("note: a SCHED_FIFO priority and CPU pinning are implemented on Linux only; the loop runs at normal priority".into());
        }
        Granted { rights }
    }
}

#[cfg(target_os = "linux")]
fn priority_range() -> (i32, i32) {
    // SAFETY: plain queries
    unsafe {
        (
            libc::sched_get_priority_min(libc::SCHED_FIFO),
            libc::sched_get_priority_max(libc::SCHED_FIFO),
        )
    }
}

#[cfg(not(target_os = "linux"))]
fn priority_range() -> (i32, i32) {
    (1, 99)
}

/// The CPUs this process may run on.
#[cfg(target_os = "linux")]
pub fn allowed_cpus() -> Vec<usize> {
    // SAFETY: `set` is a valid cpu_set_t for the call and the macros
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        if libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set) != 0 {
            return (0..std::thread::available_parallelism().map_or(1, |n| n.get())).collect();
        }
        (0..libc::CPU_SETSIZE as usize)
            .filter(|&c| libc::CPU_ISSET(c, &set))
            .collect()
    }
}

#[cfg(not(target_os = "linux"))]
pub fn allowed_cpus() -> Vec<usize> {
    (0..std::thread::available_parallelism().map_or(1, |n| n.get())).collect()
}

#[cfg(target_os = "linux")]
mod linux {
    use super::{Request, Rights, REMEDY};

    /// What to restore.
    pub struct Saved {
        locked: bool,
        policy: Option<(libc::c_int, libc::sched_param)>,
        affinity: Option<libc::cpu_set_t>,
    }

    fn os_error() -> String {
        std::io::Error::last_os_error().to_string()
    }

    /// True where locking all memory cannot make a later allocation fail (module doc).
    fn may_lock() -> (bool, String) {
        // SAFETY: plain queries
        let (euid, limit) = unsafe {
            let mut r = libc::rlimit {
                rlim_cur: 0,
                rlim_max: 0,
            };
            libc::getrlimit(libc::RLIMIT_MEMLOCK, &mut r);
            (libc::geteuid(), r.rlim_cur)
        };
        // CAP_IPC_LOCK is capability 14 of CapEff in /proc/self/status
        let cap = std::fs::read_to_string("/proc/self/status")
            .ok()
            .and_then(|s| {
                s.lines()
                    .find_map(|l| l.strip_prefix("CapEff:"))
                    .and_then(|v| u64::from_str_radix(v.trim(), 16).ok())
            })
            .is_some_and(|c| c & (1 << 14) != 0);
        let why = format!("RLIMIT_MEMLOCK is {} KiB", limit / 1024);
        (euid == 0 || cap || limit == libc::RLIM_INFINITY, why)
    }

    pub fn acquire(req: &Request) -> (Rights, Saved) {
        let mut rights = Rights::default();
        let mut saved = Saved {
            locked: false,
            policy: None,
            affinity: None,
        };
        let (may, why) = may_lock();
        if !may {
            rights.notes.push(format!(
                "note: memory not locked ({why}, and mlockall past it would make allocations \
                 fail); {REMEDY}"
            ));
        // SAFETY: mlockall takes flags only
        } else if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } == 0 {
            rights.memory_locked = true;
            saved.locked = true;
        } else {
            rights.notes.push(format!(
                "note: memory not locked (mlockall: {}); {REMEDY}",
                os_error()
            ));
        }
        if let Some(k) = req.cpu {
            pin(k, &mut rights, &mut saved);
        }
        if let Some(p) = req.priority {
            // SAFETY: pthread_self is the calling thread; the param structs are valid
            unsafe {
                let me = libc::pthread_self();
                let mut policy = 0;
                let mut old: libc::sched_param = std::mem::zeroed();
                let had = libc::pthread_getschedparam(me, &mut policy, &mut old) == 0;
                let param = libc::sched_param { sched_priority: p };
                let r = libc::pthread_setschedparam(me, libc::SCHED_FIFO, &param);
                if r == 0 {
                    rights.fifo_priority = Some(p);
                    saved.policy = had.then_some((policy, old));
                } else {
                    rights.notes.push(format!(
                        "note: SCHED_FIFO priority {p} not granted ({}); the loop runs at normal \
                         priority: {REMEDY}",
                        std::io::Error::from_raw_os_error(r)
                    ));
                }
            }
        }
        (rights, saved)
    }

    pub fn pin(k: usize, rights: &mut Rights, saved: &mut Saved) {
        // SAFETY: valid cpu_set_t values for the calls and macros; 0 = the calling thread
        unsafe {
            let size = std::mem::size_of::<libc::cpu_set_t>();
            let mut old: libc::cpu_set_t = std::mem::zeroed();
            let had = libc::sched_getaffinity(0, size, &mut old) == 0;
            let mut set: libc::cpu_set_t = std::mem::zeroed();
            libc::CPU_SET(k, &mut set);
            if libc::sched_setaffinity(0, size, &set) == 0 {
                rights.cpu = Some(k);
                if saved.affinity.is_none() {
                    saved.affinity = had.then_some(old);
                }
            } else {
                rights.notes.push(format!(
                    "note: the loop is not pinned to CPU {k} (sched_setaffinity: {})",
                    os_error()
                ));
            }
        }
    }

    pub fn restore(s: &Saved) {
        // SAFETY: restoring values read from the same calls on the same thread
        unsafe {
            if let Some((policy, param)) = s.policy {
                libc::pthread_setschedparam(libc::pthread_self(), policy, &param);
            }
            if let Some(set) = s.affinity {
                libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set);
            }
            if s.locked {
                libc::munlockall();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn out_of_range_values_are_errors_naming_the_option() {
        let e = check(&Request {
            priority: Some(0),
            cpu: None,
        })
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("priority = 0: ") && e.contains("..="), "{e}");
        let e = check(&Request {
            priority: Some(100),
            cpu: None,
        })
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("priority = 100: "), "{e}");
        let e = check(&Request {
            priority: None,
            cpu: Some(100_000),
        })
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("cpu = 100000: ") && e.contains("CPUs"), "{e}");
        let first = allowed_cpus()[0];
        check(&Request {
            priority: Some(10),
            cpu: Some(first),
        })
        .unwrap();
    }

    #[test]
    fn what_is_granted_is_restored() {
        let first = allowed_cpus()[0];
        let before = allowed_cpus();
        {
            let g = acquire(&Request {
                priority: None,
                cpu: Some(first),
            });
            // granted or noted, never both, never neither
            assert_eq!(
                g.rights.cpu.is_some(),
                !g.rights.notes.iter().any(|n| n.contains("pinned"))
            );
        }
        assert_eq!(allowed_cpus(), before);
    }
}
