//! The pointers this library handed to hosts: live instances and live FMU-state snapshots,
//! kept apart so that one is never taken for the other (instances of both FMI versions share
//! it; the instance itself says which version made it). Every fmi2*/fmi3* entry checks its pointer
//! here before dereferencing it, so a NULL, foreign, already freed or wrong-kind pointer is
//! refused instead of followed.
//!
//! The check is on every call of the stepping loop, so it has a lock-free fast path: the
//! first [`MIRRORED`] live instances are mirrored in an array of atomics, written under the
//! registry's lock (an instance's slot is set when it is registered and cleared when it is
//! removed, before its memory is freed) and read without it. A pointer found in a slot is
//! live: a removal that happened before the call cleared the slot first. (A host that frees
//! an instance while another thread is inside a call on the same instance breaks FMI 2.0's
//! one-thread-per-instance rule; the locked check could not catch that either.) Other
//! pointers take the locked path. Nothing is kept per thread, so unloading the library
//! leaves nothing behind.

use std::collections::BTreeSet;
use std::sync::atomic::{AtomicUsize, Ordering};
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

/// How many live instances are mirrored for the lock-free check (a co-simulation holds a few
/// instances of one FMU: the numerical and the reference structure, for example).
pub const MIRRORED: usize = 8;

/// The mirrored instance pointers; 0 is a free slot (NULL is never registered).
static MIRROR: [AtomicUsize; MIRRORED] = [const { AtomicUsize::new(0) }; MIRRORED];

fn live() -> std::sync::MutexGuard<'static, Live> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Register `p` as a live pointer of `kind`.
pub fn insert(p: usize, kind: Kind) {
    let mut live = live();
    live.set(kind).insert(p);
    if kind == Kind::Instance {
        if let Some(slot) = MIRROR.iter().find(|s| s.load(Ordering::Relaxed) == 0) {
            slot.store(p, Ordering::Release);
        }
    }
}

/// Unregister `p`; false if it was not a live pointer of `kind`. Call before freeing it.
pub fn remove(p: usize, kind: Kind) -> bool {
    let mut live = live();
    let removed = live.set(kind).remove(&p);
    if removed && kind == Kind::Instance {
        if let Some(slot) = MIRROR.iter().find(|s| s.load(Ordering::Relaxed) == p) {
            slot.store(0, Ordering::Release);
        }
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
    if kind == Kind::Instance && p != 0 && MIRROR.iter().any(|s| s.load(Ordering::Acquire) == p) {
        return true;
    }
    live().set(kind).contains(&p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_removed_pointer_is_no_longer_live_even_when_remembered() {
        let p = 0x1000_0008;
        insert(p, Kind::Instance);
        assert!(contains(p, Kind::Instance));
        assert!(
            MIRROR.iter().any(|s| s.load(Ordering::Acquire) == p),
            "mirrored"
        );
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
    fn more_instances_than_mirrored_each_stay_live() {
        let ps: Vec<usize> = (0..2 * MIRRORED).map(|k| 0x3000_0000 + 8 * k).collect();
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
