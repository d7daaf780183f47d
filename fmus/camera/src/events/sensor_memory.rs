//! What a [`DvsSensor`](super::DvsSensor) carries from one sample to the next, as a value: per
//! window pixel (row-major) its unfiltered and filtered log intensity at the last sample, its
//! reference level and the end of its refractory period; the last sample's time, the noise
//! generator's state and the ON and OFF counts. Everything else in the sensor (the parameters,
//! the window, the per-pixel thresholds drawn from the seed) follows from its constructor's
//! arguments.
//!
//! The rule: a sensor built with the same arguments as the one whose memory this is, and given
//! the memory (`DvsSensor::set_memory`), is that sensor bit for bit: it samples on to the same
//! events and the same memory. It is what an FMU state holds of the sensor (serde, 32 bytes a
//! pixel: 387 kB for the plant's 168 x 72 px window).

use serde::{Deserialize, Serialize};

/// The evolving memory of a DVS sensor (module doc).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DvsSensorMemory {
    /// Per pixel: unfiltered log intensity at the last sample.
    pub(super) input: Vec<f64>,
    /// Per pixel: filtered log intensity at the last sample.
    pub(super) filtered: Vec<f64>,
    /// Per pixel: the reference level (unshifted by the leak).
    pub(super) reference: Vec<f64>,
    /// Per pixel: end of its refractory period [s] (-inf: never fired).
    pub(super) ready_at: Vec<f64>,
    /// Time of the last sample [s].
    pub(super) t: f64,
    /// The shot noise's generator.
    pub(super) rng: u64,
    /// ON and OFF events emitted so far.
    pub(super) on: u64,
    pub(super) off: u64,
}

impl DvsSensorMemory {
    /// Time of the last sample [s].
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Why this memory cannot be that of a sensor of a `width` x `height` px window, if it
    /// cannot: a per-pixel list of another length, a level or time that is not finite, or an end
    /// of refractory period that is NaN or +inf (which the sensor never holds).
    pub(super) fn misfit(&self, width: u32, height: u32) -> Option<String> {
        let pixels = width as usize * height as usize;
        for (name, values) in [
            ("input", &self.input),
            ("filtered", &self.filtered),
            ("reference", &self.reference),
            ("ready_at", &self.ready_at),
        ] {
            if values.len() != pixels {
                return Some(format!(
                    "its {name} levels are of {} pixels, but the sensor's {width} x {height} px \
                     window has {pixels}: restore the memory of a sensor of the same window",
                    values.len()
                ));
            }
        }
        for (name, values) in [
            ("input", &self.input),
            ("filtered", &self.filtered),
            ("reference", &self.reference),
        ] {
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Some(format!(
                    "pixel {i}'s {name} level {} is not finite",
                    values[i]
                ));
            }
        }
        if let Some(i) = self
            .ready_at
            .iter()
            .position(|v| v.is_nan() || *v == f64::INFINITY)
        {
            return Some(format!(
                "pixel {i}'s end of refractory period {} s is not finite or -inf",
                self.ready_at[i]
            ));
        }
        if !self.t.is_finite() {
            return Some(format!("its last sample's time {} s is not finite", self.t));
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::super::{DvsParams, DvsSensor, Event};
    use super::*;
    use crate::frame::PixelRect;

    const RECT: PixelRect = PixelRect {
        x: 10,
        y: 20,
        width: 24,
        height: 16,
    };

    /// A moving pattern over `RECT` at `t` [s].
    fn scene(t: f64) -> Vec<f32> {
        let dx = 3.0 * (std::f64::consts::TAU * 8.0 * t).sin();
        (0..RECT.width * RECT.height)
            .map(|i| {
                let (x, y) = ((i % RECT.width) as f64 - dx, (i / RECT.width) as f64);
                (0.5 + 0.3 * (0.7 * x).sin() * (0.9 * y).cos()) as f32
            })
            .collect()
    }

    /// A sensor with a low-pass, a refractory period, shot noise and leak (all the state).
    fn sensor() -> DvsSensor {
        let params = DvsParams {
            cutoff_hz: 300.0,
            shot_noise_hz: 5.0,
            leak_hz: 0.5,
            ..DvsParams::default()
        };
        DvsSensor::new(params, RECT, &scene(0.0), 0.0).unwrap()
    }

    fn run(s: &mut DvsSensor, from: u32, to: u32) -> Vec<Event> {
        let mut out = Vec::new();
        for k in from..to {
            let t = (k + 1) as f64 / 4096.0;
            s.step(&scene(t), t, &mut out).unwrap();
        }
        out
    }

    #[test]
    fn a_sensor_given_another_sensors_memory_samples_on_bit_for_bit() {
        let mut a = sensor();
        assert!(!run(&mut a, 0, 200).is_empty(), "the pattern fires");
        let memory = a.memory();
        assert_eq!(memory.time(), 200.0 / 4096.0);
        let mut b = sensor();
        b.set_memory(&memory).unwrap();
        assert_eq!(b.memory(), memory);
        let (ea, eb) = (run(&mut a, 200, 400), run(&mut b, 200, 400));
        assert!(ea.len() > 100, "{} events", ea.len());
        assert_eq!(ea, eb);
        assert_eq!(a.memory(), b.memory());
        assert_eq!(a.counts(), b.counts());
        let mut fresh = sensor();
        assert_ne!(run(&mut fresh, 200, 400), ea, "the memory matters");
    }

    #[test]
    fn a_memory_that_does_not_fit_is_refused_by_cause() {
        let mut a = sensor();
        run(&mut a, 0, 50);
        let memory = a.memory();
        let narrow = PixelRect {
            width: RECT.width - 1,
            ..RECT
        };
        let mut n = DvsSensor::new(DvsParams::default(), narrow, &[0.5; 23 * 16], 0.0).unwrap();
        assert_eq!(
            n.set_memory(&memory).unwrap_err(),
            "event camera: the saved DVS sensor memory does not fit: its input levels are of 384 \
             pixels, but the sensor's 23 x 16 px window has 368: restore the memory of a sensor \
             of the same window"
        );
        let mut s = sensor();
        let before = s.memory();
        let mut bad = |f: &dyn Fn(&mut DvsSensorMemory)| {
            let mut m = memory.clone();
            f(&mut m);
            s.set_memory(&m).unwrap_err()
        };
        assert!(bad(&|m| {
            m.ready_at.pop();
        })
        .contains("its ready_at levels are of 383 pixels"));
        assert!(bad(&|m| m.filtered[5] = f64::NAN).contains("pixel 5's filtered level NaN"));
        assert!(bad(&|m| m.ready_at[2] = f64::INFINITY).contains("pixel 2's end of refractory"));
        assert!(bad(&|m| m.t = f64::INFINITY).contains("last sample's time inf s"));
        assert_eq!(
            s.memory(),
            before,
            "a refused memory leaves the sensor as it was"
        );
    }
}
