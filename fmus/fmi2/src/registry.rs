//! The pointers this library handed to hosts: live instances and live FMU-state snapshots,
//! kept apart so that one is never taken for the other. Every fmi2* entry checks its pointer
//! here before dereferencing it, so a NULL, foreign, already freed or wrong-kind pointer is
//! refused instead of followed.
//!
//! The check is on every call of the stepping loop, so it has a fast path: each thread
//! remembers the last few instance pointers it found live, tagged with the registry's
//! *removal generation* (a counter bumped under the lock on every removal, before the memory is
//! freed). A remembered pointer is live while the generation is unchanged, because nothing
//! was removed since it was seen; any removal invalidates every thread's memory and the next
//! check takes the lock. (A host that frees an instance while another thread is inside a call
//! on the same instance breaks FMI 2.0's one-thread-per-instance rule; the plain locked check
//! could not catch that either.) The thread-local memory is plain `Copy` data without a
//! destructor, so unloading the library leaves nothing registered with the thread.

use std::cell::Cell;
use std::collections::BTreeSet;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// What a registered pointer points to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A `Box<Instance<M>>` (an fmi2Component).
    Instance,
    /// A `Box<Snapshot>` (an fmi2FMUstate).
    State,
}

struct Live {
    instances: BTreeSet<usize>,
    states: BTreeSet<usize>,
}

impl Live {
    fn set(&mut self, kind: Kind) -> &mut BTreeSet<usize> {
        match kind {
            Kind::Instance => &mut self.instances,
            Kind::State => &mut self.states,
        }
    }
}

static LIVE: Mutex<Live> = Mutex::new(Live {
    instances: BTreeSet::new(),
    states: BTreeSet::new(),
});

/// Bumped on every removal; a thread's remembered pointers are valid for one generation.
static REMOVALS: AtomicU64 = AtomicU64::new(0);

/// How many instance pointers a thread remembers (a co-simulation loop alternates between a
/// few instances of one FMU: the numerical and the reference structure, for example).
const REMEMBERED: usize = 4;

thread_local! {
    static SEEN: Cell<[(usize, u64); REMEMBERED]> = const { Cell::new([(0, u64::MAX); REMEMBERED]) };
}

fn live() -> std::sync::MutexGuard<'static, Live> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Register `p` as a live pointer of `kind`.
pub fn insert(p: usize, kind: Kind) {
    live().set(kind).insert(p);
}

/// Unregister `p`; false if it was not a live pointer of `kind`. Call before freeing it.
pub fn remove(p: usize, kind: Kind) -> bool {
    let mut live = live();
    let removed = live.set(kind).remove(&p);
    if removed {
        REMOVALS.fetch_add(1, Ordering::AcqRel);
    }
    if live.instances.is_empty() && live.states.is_empty() {
        // release the trees' nodes: nothing of ours stays allocated once the last instance is
        // freed, so unloading the library leaks nothing
        *live = Live {
            instances: BTreeSet::new(),
            states: BTreeSet::new(),
        };
    }
    removed
}

/// Whether `p` is a live pointer of `kind`.
pub fn contains(p: usize, kind: Kind) -> bool {
    if kind == Kind::State {
        return live().states.contains(&p);
    }
    let generation = REMOVALS.load(Ordering::Acquire);
    // a thread being torn down has no memory left: take the locked path
    let seen = SEEN.try_with(Cell::get).ok();
    if seen.is_some_and(|s| s.contains(&(p, generation))) {
        return true;
    }
    let found = live().instances.contains(&p);
    if found {
        if let Some(mut s) = seen {
            // forget the oldest entry
            s.rotate_right(1);
            s[0] = (p, generation);
            let _ = SEEN.try_with(|c| c.set(s));
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_removed_pointer_is_no_longer_live_even_when_remembered() {
        let p = 0x1000_0008;
        insert(p, Kind::Instance);
        assert!(contains(p, Kind::Instance));
        assert!(contains(p, Kind::Instance)); // remembered now
        assert!(!contains(p, Kind::State));
        assert!(remove(p, Kind::Instance));
        assert!(!contains(p, Kind::Instance));
        assert!(!remove(p, Kind::Instance));
    }

    #[test]
    fn instances_and_states_are_kept_apart() {
        let (i, s) = (0x2000_0008, 0x2000_0010);
        insert(i, Kind::Instance);
        insert(s, Kind::State);
        assert!(!contains(s, Kind::Instance));
        assert!(!contains(i, Kind::State));
        assert!(!remove(s, Kind::Instance));
        assert!(remove(s, Kind::State));
        assert!(remove(i, Kind::Instance));
    }

    #[test]
    fn many_instances_from_one_thread_each_stay_live() {
        let ps: Vec<usize> = (0..10).map(|k| 0x3000_0000 + 8 * k).collect();
        for &p in &ps {
            insert(p, Kind::Instance);
        }
        for _ in 0..3 {
            for &p in &ps {
                assert!(contains(p, Kind::Instance));
            }
        }
        for &p in &ps {
            assert!(remove(p, Kind::Instance));
            assert!(!contains(p, Kind::Instance));
        }
    }
}
