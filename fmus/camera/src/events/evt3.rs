//! Events as a Prophesee EVT 3.0 stream (`.raw`), as OpenEB/Metavision read it (docs/MODEL.md
//! "Event camera"; evt3_reader.rs reads it back). Not yet read back by an independent decoder
//! in the tests: `expelliarmus` 1.1.12 adds 4096 us at every TIME_LOW that decreases even after
//! a TIME_HIGH (measured: words TIME_HIGH 0, TIME_LOW 100, x, TIME_HIGH 1, TIME_LOW 16, x decode
//! as 100 and 8208 us, not 4112), so it misreads any stream that carries TIME_HIGH words as the
//! format defines them.
//!
//! An ASCII header of lines starting with `%` (`% evt 3.0`, `% format EVT3;height=H;width=W`,
//! `% geometry WxH`, `% end`), then little-endian 16-bit words, the type in the top 4 bits:
//!
//! ```text
//! 0x8 TIME_HIGH  bits 11..0 = t bits 23..12 [us]
//! 0x6 TIME_LOW   bits 11..0 = t bits 11..0
//! 0x0 ADDR_Y     bits 10..0 = y (bit 11: 0, the master camera)
//! 0x2 ADDR_X     bits 10..0 = x, bit 11 = polarity (1 ON): one event at (x, y, t)
//! ```
//!
//! The writer emits TIME_HIGH, TIME_LOW and ADDR_Y only when they change, then ADDR_X per
//! event. Times run on 24 bits (16.777216 s) and wrap: a reader counts the wraps of TIME_HIGH,
//! as Metavision does; x and y must be below 2048.

use std::io::Write;

use super::sink::EventSink;
use super::Event;

/// An EVT 3.0 writer over any byte sink.
pub struct Evt3Writer<W: Write> {
    sink: EventSink<W>,
    time_high: Option<u16>,
    time_low: Option<u16>,
    y: Option<u16>,
    last_t: i64,
}

impl<W: Write> Evt3Writer<W> {
    /// Writes the header of a `width` x `height` sensor.
    pub fn new(mut out: W, width: u32, height: u32) -> Result<Self, String> {
        if width == 0 || height == 0 || width > 2048 || height > 2048 {
            return Err(format!(
                "EVT 3.0 addresses 2048 x 2048 px at most, the sensor is {width} x {height}"
            ));
        }
        write!(
            out,
            "% evt 3.0\n% format EVT3;height={height};width={width}\n% geometry {width}x{height}\n% integrator_name marths\n% end\n"
        )
        .map_err(|e| format!("cannot write the EVT 3.0 header: {e}"))?;
        Ok(Self {
            sink: EventSink::new(out, "EVT 3.0"),
            time_high: None,
            time_low: None,
            y: None,
            last_t: 0,
        })
    }

    /// Appends `events` (time-ordered, t >= 0, after those written before).
    pub fn write(&mut self, events: &[Event]) -> Result<(), String> {
        let mut words: Vec<u8> = Vec::with_capacity(4 * events.len());
        for e in events {
            if e.t_us < self.last_t {
                return Err(format!(
                    "EVT 3.0 events must come in time order: {} us after {} us",
                    e.t_us, self.last_t
                ));
            }
            if e.x >= 2048 || e.y >= 2048 {
                return Err(format!(
                    "event at ({}, {}) is outside EVT 3.0's 2048 x 2048 px",
                    e.x, e.y
                ));
            }
            self.last_t = e.t_us;
            let t = e.t_us as u64;
            let high = ((t >> 12) & 0xFFF) as u16;
            let low = (t & 0xFFF) as u16;
            let mut word = |w: u16| words.extend_from_slice(&w.to_le_bytes());
            if self.time_high != Some(high) {
                word(0x8000 | high);
                self.time_high = Some(high);
                self.time_low = None;
            }
            if self.time_low != Some(low) {
                word(0x6000 | low);
                self.time_low = Some(low);
            }
            if self.y != Some(e.y) {
                word(e.y);
                self.y = Some(e.y);
            }
            word(0x2000 | ((e.on as u16) << 11) | e.x);
        }
        self.sink.write(&words, events.len())
    }

    /// Events written so far.
    pub fn written(&self) -> u64 {
        self.sink.written()
    }

    /// Flushes and returns the sink.
    pub fn finish(self) -> Result<W, String> {
        self.sink.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_follow_the_evt3_layout() {
        let ev = |t_us, x, y, on| Event { t_us, x, y, on };
        let mut w = Evt3Writer::new(Vec::new(), 640, 480).unwrap();
        w.write(&[
            ev(5000, 7, 3, true),
            ev(5000, 9, 3, false),
            ev(5001, 9, 4, true),
        ])
        .unwrap();
        let bytes = w.finish().unwrap();
        let text = String::from_utf8_lossy(&bytes);
        let end = text.find("% end\n").unwrap() + 6;
        assert!(text.starts_with("% evt 3.0\n% format EVT3;height=480;width=640\n"));
        let words: Vec<u16> = bytes[end..]
            .chunks(2)
            .map(|c| u16::from_le_bytes([c[0], c[1]]))
            .collect();
        // 5000 us = 0x1388: high 0x001, low 0x388
        assert_eq!(
            words,
            [0x8001, 0x6388, 0x0003, 0x2807, 0x2009, 0x6389, 0x0004, 0x2809]
        );
        let mut w = Evt3Writer::new(Vec::new(), 640, 480).unwrap();
        w.write(&[ev(10, 1, 1, true)]).unwrap();
        assert!(w
            .write(&[ev(9, 1, 1, true)])
            .unwrap_err()
            .contains("time order"));
        assert!(Evt3Writer::new(Vec::new(), 4096, 480)
            .err()
            .unwrap()
            .contains("2048"));
    }
}
