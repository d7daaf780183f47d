//! What an [`EventTracker`](super::EventTracker) has learnt from the events it tracked, as a
//! value: per window pixel (row-major) its ON and OFF counts, its thresholds' estimate (Cp_x,
//! Cm_x), the two sums of their least squares and its refractory drift; the motion at the last
//! instant and that instant's time; the events used and the instants refused. Everything else
//! in the tracker (the reference's log intensities, the region, the prior, the calibration)
//! follows from its constructor's arguments, and its scratch from each call.
//!
//! The rule: a tracker built with the same arguments as the one whose memory this is, and
//! given the memory (`EventTracker::set_memory`), is that tracker bit for bit: it tracks on to the
//! same measurements and the same memory. It is what an FMU state holds of the tracker (serde,
//! a few hundred kB for the plant's 168 x 72 px window, whatever the events tracked).

use serde::{Deserialize, Serialize};

use super::motion_filter::MotionFilter;
use super::{DvsParams, MIN_THRESHOLD};
use crate::lucas_kanade::RigidMotion;

/// The evolving memory of an event tracker (module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EventTrackerMemory {
    /// Per window pixel: ON and OFF events so far.
    pub(super) counts: Vec<[i32; 2]>,
    /// Per window pixel: its thresholds' estimate (Cp_x, Cm_x).
    pub(super) thresholds: Vec<[f64; 2]>,
    /// Per window pixel: the sums (sum u^2, sum u z) of its thresholds' least squares.
    pub(super) sums: Vec<[f64; 2]>,
    /// Per window pixel: how far its reference has followed the log intensity in its
    /// refractory periods, `sum over its events of L(t_e + T_ref) - L(t_e)`.
    pub(super) refractory: Vec<f64>,
    /// The motion at the last instant.
    pub(super) last: RigidMotion,
    /// The last instant's time [us].
    pub(super) t_last_us: i64,
    /// Events used so far.
    pub(super) events: u64,
    /// Instants whose registration was refused (`tracker::MAX_JUMP_PX`).
    pub(super) rejected: u64,
    /// The motion model's state (motion_filter.rs), None: no motion model.
    pub(super) filter: Option<MotionFilter>,
}

impl EventTrackerMemory {
    /// The memory of a tracker of `pixels` window pixels that has seen nothing since `t0_us`:
    /// no count, the nominal thresholds of `params`, the motion at rest.
    pub(super) fn new(
        params: &DvsParams,
        pixels: usize,
        t0_us: i64,
        filter: Option<MotionFilter>,
    ) -> EventTrackerMemory {
        EventTrackerMemory {
            counts: vec![[0; 2]; pixels],
            thresholds: vec![[params.threshold_on, params.threshold_off]; pixels],
            sums: vec![[0.0; 2]; pixels],
            refractory: vec![0.0; pixels],
            last: RigidMotion::default(),
            t_last_us: t0_us,
            events: 0,
            rejected: 0,
            filter,
        }
    }

    /// The last instant's time [us] (the constructor's `t0_us` before the first).
    pub fn t_last_us(&self) -> i64 {
        self.t_last_us
    }

    /// Why this memory cannot be that of a tracker of `pixels` window pixels (`width` x
    /// `height`), if it cannot: a per-pixel list of another length, a value that is not finite
    /// or a threshold below [`MIN_THRESHOLD`] (which the tracker never holds).
    pub(super) fn misfit(&self, width: u32, height: u32) -> Option<String> {
        let pixels = width as usize * height as usize;
        for (name, len) in [
            ("counts", self.counts.len()),
            ("thresholds", self.thresholds.len()),
            ("sums", self.sums.len()),
            ("refractory drifts", self.refractory.len()),
        ] {
            if len != pixels {
                return Some(format!(
                    "its {name} are of {len} pixels, but the tracker's {width} x {height} px \
                     window has {pixels}: restore the memory of a tracker of the same window"
                ));
            }
        }
        if let Some(i) = self
            .thresholds
            .iter()
            .position(|t| t.iter().any(|&c| !(c.is_finite() && c >= MIN_THRESHOLD)))
        {
            let [cp, cm] = self.thresholds[i];
            return Some(format!(
                "pixel {i}'s thresholds ({cp}, {cm}) are not finite values of at least \
                 {MIN_THRESHOLD}"
            ));
        }
        if let Some(i) = self
            .sums
            .iter()
            .position(|s| s.iter().any(|v| !v.is_finite()))
        {
            return Some(format!(
                "pixel {i}'s sums {:?} are not finite",
                self.sums[i]
            ));
        }
        if let Some(i) = self.refractory.iter().position(|v| !v.is_finite()) {
            return Some(format!(
                "pixel {i}'s refractory drift {} is not finite",
                self.refractory[i]
            ));
        }
        let m = &self.last;
        if !(m.tx.is_finite() && m.ty.is_finite() && m.phi.is_finite()) {
            return Some(format!("its last motion {m:?} is not finite"));
        }
        if self.filter.as_ref().is_some_and(|f| !f.is_finite()) {
            return Some("its motion model's state is not finite".into());
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::super::{DvsParams, DvsSensor, Event, EventTracker, MotionModel};
    use super::*;
    use crate::frame::PixelRect;
    use crate::intrinsics::Intrinsics;
    use crate::tracker::{Calibration, Measurement};

    /// The plant's default event window (ROI + 20 px) and ROI on its 320 x 240 px sensor.
    const WINDOW: PixelRect = PixelRect {
        x: 76,
        y: 84,
        width: 168,
        height: 72,
    };
    const ROI: PixelRect = PixelRect {
        x: 96,
        y: 104,
        width: 128,
        height: 32,
    };

    /// A smooth pattern over `rect` moved by `dx` px along x and turned by `phi` rad.
    fn scene(rect: PixelRect, dx: f64, phi: f64) -> Vec<f32> {
        let (cx, cy) = (160.0, 120.0);
        let (s, c) = phi.sin_cos();
        (0..rect.width * rect.height)
            .map(|i| {
                let x = (rect.x + i % rect.width) as f64 - cx - dx;
                let y = (rect.y + i / rect.width) as f64 - cy;
                let (u, v) = (c * x + s * y, -s * x + c * y);
                (0.5 + 0.25 * (0.7 * u).sin() * (0.9 * v).cos()
                    + 0.15 * (0.31 * u + 0.47 * v).sin()) as f32
            })
            .collect()
    }

    /// The motion at `t` [s]: a 2 px, 8 Hz sway and a 5 mrad, 6 Hz turn.
    fn motion(t: f64) -> (f64, f64) {
        let tau = std::f64::consts::TAU;
        (2.0 * (tau * 8.0 * t).sin(), 5e-3 * (tau * 6.0 * t).sin())
    }

    /// An event tracker of `rect` on the scene at rest.
    fn tracker(rect: PixelRect) -> EventTracker {
        let calibration = Calibration {
            intrinsics: Intrinsics::seed(320, 240),
            distance_m: 0.375,
        };
        EventTracker::new(
            &DvsParams::default(),
            &scene(rect, 0.0, 0.0),
            rect,
            ROI,
            calibration,
            MotionModel::default(),
            0,
        )
        .unwrap()
    }

    /// The events of instants 1..=`n` at 1024 Hz (four DVS samples each), per instant.
    fn events(n: u32) -> Vec<(i64, Vec<Event>)> {
        let mut dvs =
            DvsSensor::new(DvsParams::default(), WINDOW, &scene(WINDOW, 0.0, 0.0), 0.0).unwrap();
        (1..=n)
            .map(|k| {
                let mut out = Vec::new();
                for j in 1..=4 {
                    let t = (k as f64 - 1.0 + j as f64 / 4.0) / 1024.0;
                    let (dx, phi) = motion(t);
                    dvs.step(&scene(WINDOW, dx, phi), t, &mut out).unwrap();
                }
                (super::super::instant_us(k as u64, 1024.0), out)
            })
            .collect()
    }

    fn bits(m: &Measurement) -> [u64; 5] {
        let r = &m.motion;
        [m.x_m, m.theta_rad, r.tx, r.ty, r.phi].map(f64::to_bits)
    }

    #[test]
    fn a_tracker_given_another_trackers_memory_tracks_on_bit_for_bit() {
        let instants = events(80);
        let mut a = tracker(WINDOW);
        for (t_us, e) in &instants[..40] {
            a.track(e, *t_us).unwrap();
        }
        let memory = a.memory();
        assert!(
            memory.last.tx.abs() > 0.1,
            "the tracker moved: {:?}",
            memory.last
        );
        assert!(
            memory.sums.iter().any(|s| s[1] != 0.0),
            "the thresholds were estimated"
        );
        assert_eq!(memory.t_last_us(), instants[39].0);
        let mut b = tracker(WINDOW);
        b.set_memory(&memory).unwrap();
        assert_eq!(b.memory(), memory);
        for (t_us, e) in &instants[40..] {
            let (ma, mb) = (a.track(e, *t_us).unwrap(), b.track(e, *t_us).unwrap());
            assert_eq!(bits(&ma), bits(&mb), "at {t_us} us");
        }
        assert_eq!(a.memory(), b.memory());
        assert_eq!(a.events(), b.events());
        assert!(a.events() > 1000, "{} events", a.events());
    }

    #[test]
    fn a_memory_that_does_not_fit_is_refused_by_cause() {
        let memory = tracker(WINDOW).memory();
        let narrow = PixelRect {
            width: WINDOW.width - 2,
            ..WINDOW
        };
        let mut t = tracker(narrow);
        assert_eq!(
            t.set_memory(&memory).unwrap_err().to_string(),
            "invalid camera parameter `event tracker memory`: its counts are of 12096 pixels, \
             but the tracker's 166 x 72 px window has 11952: restore the memory of a tracker of \
             the same window"
        );
        let mut t = tracker(WINDOW);
        let mut bad = |f: &dyn Fn(&mut EventTrackerMemory)| {
            let mut m = memory.clone();
            f(&mut m);
            t.set_memory(&m).unwrap_err().to_string()
        };
        assert!(bad(&|m| {
            m.sums.pop();
        })
        .contains("its sums are of 12095 pixels"));
        assert!(bad(&|m| m.thresholds[7][1] = f64::NAN)
            .contains("pixel 7's thresholds (0.2, NaN) are not finite values of at least 0.01"));
        assert!(bad(&|m| m.sums[3][0] = f64::INFINITY).contains("pixel 3's sums [inf, 0.0]"));
        assert!(bad(&|m| {
            m.refractory.pop();
        })
        .contains("its refractory drifts are of 12095 pixels"));
        assert!(bad(&|m| m.refractory[5] = f64::NAN)
            .contains("pixel 5's refractory drift NaN is not finite"));
        assert!(bad(&|m| m.last.phi = f64::NAN).contains("its last motion"));
        assert!(bad(&|m| m.filter = None).contains(
            "it is of a tracker with a motion model where this one has none, or the other way \
             round"
        ));
        assert_eq!(
            t.memory(),
            memory,
            "a refused memory leaves the tracker as it was"
        );
    }
}
