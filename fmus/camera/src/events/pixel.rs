//! The DVS pixel array (docs/MODEL.md "Event camera").
//!
//! Per pixel, with I the linear intensity (0..1) of the render:
//!
//! ```text
//! u(t)  = ln(I(t) + eps)                                  log intensity, linear between renders
//! tau dLf/dt = u - Lf,  tau = 1 / (2 pi f_c)              photoreceptor low-pass (f_c = 0: Lf = u)
//! h(t)  = Lf(t) + leak_hz Cp_i (t - t0)                   the leak lowers the reference instead
//! event ON  at the first t with h(t) > ref + Cp_i,   then ref += Cp_i
//! event OFF at the first t with h(t) < ref - Cm_i,   then ref -= Cm_i
//! refractory: no event before t_e + T_ref; the reference follows h during it (the pixel is
//! held in reset) and is h(t_e + T_ref) when it ends
//! ```
//!
//! Between two renders at t0 and t1 the filtered level is interpolated linearly (ESIM), so an
//! event's time is `t0 + (level - h0) / (h1 - h0) (t1 - t0)`; the filter's update from t0 to t1
//! is exact for an input linear in time. Cp_i = Cp + sigma_C n_i, Cm_i = Cm + sigma_C m_i with
//! n_i, m_i standard normal draws fixed per pixel by the seed (clamped to `MIN_THRESHOLD`).
//! Shot noise: in each interval a pixel fires with probability 1 - exp(-r dt) an event of random
//! polarity at a uniform time (a photon-noise spike across a threshold, v2e's shot noise), and is
//! reset by it as by any event: its reference becomes the noise-free level of that moment, so the
//! noise events come at the rate r and erase the pixel's sub-threshold change, as a real reset.

use super::{normal, uniform, DvsParams, DvsSensorMemory, Event, MIN_THRESHOLD};
use crate::frame::PixelRect;

/// A DVS pixel array over a window of the sensor: its parameters, window and per-pixel
/// thresholds (fixed by the constructor's arguments) and what it carries from one sample to the
/// next, [`DvsSensorMemory`] (sensor_memory.rs).
pub struct DvsSensor {
    params: DvsParams,
    rect: PixelRect,
    threshold_on: Vec<f64>,
    threshold_off: Vec<f64>,
    memory: DvsSensorMemory,
}

impl DvsSensor {
    /// A sensor over `rect` (full-sensor pixels) whose every pixel starts at rest on `intensity`
    /// (linear, 0..1, row-major over `rect`) at time `t0` [s]: its reference is its level.
    pub fn new(
        params: DvsParams,
        rect: PixelRect,
        intensity: &[f32],
        t0: f64,
    ) -> Result<Self, String> {
        params.validate()?;
        let n = rect.width as usize * rect.height as usize;
        if n == 0 || rect.x + rect.width > 65536 || rect.y + rect.height > 65536 {
            return Err(format!(
                "event camera window {rect:?} must be non-empty and inside 65536 x 65536 px (16-bit event coordinates)"
            ));
        }
        check_len(intensity.len(), n)?;
        if !t0.is_finite() {
            return Err(format!("event camera start time {t0} s is not finite"));
        }
        let mut rng = params.seed ^ 0x5DEE_CE66_D1CE_4E5B;
        let mut draw = |c: f64| (c + params.threshold_sigma * normal(&mut rng)).max(MIN_THRESHOLD);
        let threshold_on: Vec<f64> = (0..n).map(|_| draw(params.threshold_on)).collect();
        let threshold_off: Vec<f64> = (0..n).map(|_| draw(params.threshold_off)).collect();
        let input: Vec<f64> = intensity.iter().map(|&i| log_of(i, params.eps)).collect();
        Ok(Self {
            params,
            rect,
            threshold_on,
            threshold_off,
            memory: DvsSensorMemory {
                filtered: input.clone(),
                reference: input.clone(),
                input,
                ready_at: vec![f64::NEG_INFINITY; n],
                t: t0,
                rng,
                on: 0,
                off: 0,
            },
        })
    }

    /// Its parameters.
    pub fn params(&self) -> &DvsParams {
        &self.params
    }

    /// The window it covers (full-sensor pixels).
    pub fn rect(&self) -> PixelRect {
        self.rect
    }

    /// Time of the last sample [s].
    pub fn time(&self) -> f64 {
        self.memory.t
    }

    /// ON and OFF events emitted so far.
    pub fn counts(&self) -> (u64, u64) {
        (self.memory.on, self.memory.off)
    }

    /// What it carries to the next sample (see [`DvsSensorMemory`]).
    pub fn memory(&self) -> DvsSensorMemory {
        self.memory.clone()
    }

    /// Take up `memory` from [`DvsSensor::memory`] of a sensor built with the same arguments:
    /// this sensor then samples on as that one, bit for bit. A memory that cannot be such a
    /// sensor's (of another window's size, or with values it never holds) is refused by cause
    /// and leaves the sensor as it was.
    pub fn set_memory(&mut self, memory: &DvsSensorMemory) -> Result<(), String> {
        if let Some(why) = memory.misfit(self.rect.width, self.rect.height) {
            return Err(format!(
                "event camera: the saved DVS sensor memory does not fit: {why}"
            ));
        }
        self.memory = memory.clone();
        Ok(())
    }

    /// Pixel `i`'s (row-major in the window) ON and OFF thresholds.
    pub fn thresholds(&self, i: usize) -> (f64, f64) {
        (self.threshold_on[i], self.threshold_off[i])
    }

    /// The largest change of the unfiltered log intensity from the last sample to `intensity`,
    /// over the pixels (what the adaptive sampling bounds).
    pub fn max_log_change(&self, intensity: &[f32]) -> f64 {
        let eps = self.params.eps;
        intensity
            .iter()
            .zip(&self.memory.input)
            .map(|(&i, &u)| (log_of(i, eps) - u).abs())
            .fold(0.0, f64::max)
    }

    /// Advance to the sample `intensity` at time `t1` [s] (> the last sample's), appending the
    /// events of the interval to `out`, in time order. Returns how many it appended.
    pub fn step(
        &mut self,
        intensity: &[f32],
        t1: f64,
        out: &mut Vec<Event>,
    ) -> Result<usize, String> {
        check_len(intensity.len(), self.memory.input.len())?;
        let t0 = self.memory.t;
        let dt = t1 - t0;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(format!(
                "event camera sample at {t1} s does not follow the last one at {t0} s"
            ));
        }
        let p = self.params;
        let filter = (p.cutoff_hz > 0.0).then(|| {
            let tau = 1.0 / (std::f64::consts::TAU * p.cutoff_hz);
            (tau, (-dt / tau).exp())
        });
        let noise_p = 1.0 - (-p.shot_noise_hz * dt).exp();
        let first = out.len();
        let width = self.rect.width as usize;
        let m = &mut self.memory;
        for (i, &level) in intensity.iter().enumerate() {
            let u0 = m.input[i];
            let u1 = log_of(level, p.eps);
            let f0 = m.filtered[i];
            let f1 = match filter {
                // Exact for u linear in time: Lf(t1) = u1 - s tau + (Lf0 - u0 + s tau) e^(-dt/tau)
                Some((tau, a)) => {
                    let s = (u1 - u0) / dt;
                    u1 - s * tau + (f0 - u0 + s * tau) * a
                }
                None => u1,
            };
            m.input[i] = u1;
            m.filtered[i] = f1;
            let (cp, cm) = (self.threshold_on[i], self.threshold_off[i]);
            let drift = p.leak_hz * cp;
            let (h0, h1) = (f0, f1 + drift * dt);
            let at = |t: f64| h0 + (h1 - h0) * (t - t0) / dt;
            let mut reference = m.reference[i];
            let mut ready = m.ready_at[i];
            let mut now = t0;
            let (x, y) = (
                (self.rect.x as usize + i % width) as u16,
                (self.rect.y as usize + i / width) as u16,
            );
            loop {
                if ready > now {
                    if ready >= t1 {
                        reference = h1;
                        break;
                    }
                    reference = at(ready);
                    now = ready;
                }
                let (level, on) = if h1 > reference + cp {
                    (reference + cp, true)
                } else if h1 < reference - cm {
                    (reference - cm, false)
                } else {
                    break;
                };
                let te = (t0 + (level - h0) / (h1 - h0) * dt).clamp(now, t1);
                out.push(Event {
                    t_us: (te * 1e6).round() as i64,
                    x,
                    y,
                    on,
                });
                reference = level;
                now = te;
                if p.refractory_s > 0.0 {
                    ready = te + p.refractory_s;
                }
            }
            if noise_p > 0.0 && uniform(&mut m.rng) < noise_p {
                let te = t0 + dt * uniform(&mut m.rng);
                let on = uniform(&mut m.rng) < 0.5;
                if te >= ready {
                    out.push(Event {
                        t_us: (te * 1e6).round() as i64,
                        x,
                        y,
                        on,
                    });
                    // reset as after any event: to the (noise-free) level of the moment
                    reference = at(te);
                    if p.refractory_s > 0.0 {
                        ready = te + p.refractory_s;
                    }
                }
            }
            // Back to unshifted levels: the leak lowered the reference by drift dt.
            m.reference[i] = reference - drift * dt;
            m.ready_at[i] = ready;
        }
        m.t = t1;
        let new = &mut out[first..];
        new.sort_by_key(|e| e.t_us);
        let on = new.iter().filter(|e| e.on).count() as u64;
        m.on += on;
        m.off += new.len() as u64 - on;
        Ok(new.len())
    }
}

fn log_of(i: f32, eps: f64) -> f64 {
    (i.max(0.0) as f64 + eps).ln()
}

fn check_len(got: usize, want: usize) -> Result<(), String> {
    if got == want {
        Ok(())
    } else {
        Err(format!(
            "event camera sample holds {got} pixels for a window of {want}"
        ))
    }
}
