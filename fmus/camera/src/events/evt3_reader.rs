//! A Prophesee EVT 3.0 stream (`.raw`) read back into events: the reader of the files that
//! [`super::Evt3Writer`] writes (the master reads the plant's `events_file` for the event
//! figures of report.html, issue 30), and of the CD events of any EVT 3.0 stream.
//!
//! Rule, as Prophesee's format page and OpenEB's decoder define it: the ASCII header is the
//! lines that start with `%` (the sensor's size from `% format EVT3;height=H;width=W` or
//! `% geometry WxH`; one of `% evt 3.0` or `format EVT3` must say the stream is EVT 3.0); then
//! little-endian 16-bit words, the type in the top 4 bits:
//!
//! ```text
//! 0x0 ADDR_Y       y = bits 10..0 (bit 11, master/slave camera, ignored)
//! 0x2 ADDR_X       one event at x = bits 10..0, polarity bit 11 (1 ON), y and t the last ones
//! 0x3 VECT_BASE_X  base x = bits 10..0, polarity bit 11 of the vector words that follow
//! 0x4 VECT_12      an event at base x + i for each set bit i of bits 11..0; base x += 12
//! 0x5 VECT_8       an event at base x + i for each set bit i of bits 7..0; base x += 8
//! 0x6 TIME_LOW     t bits 11..0
//! 0x8 TIME_HIGH    t bits 23..12; a TIME_HIGH below the one before is a wrap of the 24-bit
//!                  time (16.777216 s): every later t gains 2^24 us
//! 0xA EXT_TRIGGER, 0x7 CONTINUED_4, 0xE OTHERS, 0xF CONTINUED_12: no CD event, skipped
//! ```
//!
//! Any other type (0x1, 0x9, 0xB, 0xC, 0xD), an odd byte at the end, an event before the first
//! TIME_HIGH, TIME_LOW and ADDR_Y, or an event outside the header's sensor is an error that
//! names the byte offset.

use super::Event;

/// An EVT 3.0 stream read back: the sensor's size and its CD events in stream order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Evt3Stream {
    /// Sensor width [px].
    pub width: u32,
    /// Sensor height [px].
    pub height: u32,
    /// The events, in the order of the stream (time-ordered when the writer was).
    pub events: Vec<Event>,
}

/// The sensor size of an EVT 3.0 header (module doc) and the offset of the first word.
fn header(bytes: &[u8]) -> Result<(u32, u32, usize), String> {
    let mut pos = 0;
    let (mut evt3, mut size) = (false, None);
    while bytes.get(pos) == Some(&b'%') {
        let end = bytes[pos..]
            .iter()
            .position(|b| *b == b'\n')
            .map(|n| pos + n)
            .ok_or("EVT 3.0 header: a `%` line has no end of line (a truncated file?)")?;
        let line = String::from_utf8_lossy(&bytes[pos + 1..end]);
        let line = line.trim();
        pos = end + 1;
        if line == "evt 3.0" {
            evt3 = true;
        }
        if let Some(format) = line.strip_prefix("format ") {
            let mut fields = format.split(';');
            evt3 |= fields.next() == Some("EVT3");
            let (mut w, mut h) = (None, None);
            for f in fields {
                match f.split_once('=') {
                    Some(("width", v)) => w = v.trim().parse::<u32>().ok(),
                    Some(("height", v)) => h = v.trim().parse::<u32>().ok(),
                    _ => {}
                }
            }
            if let (Some(w), Some(h)) = (w, h) {
                size = Some((w, h));
            }
        }
        if let Some(g) = line.strip_prefix("geometry ") {
            if let Some((w, h)) = g.split_once('x') {
                if let (Ok(w), Ok(h)) = (w.trim().parse(), h.trim().parse()) {
                    size = size.or(Some((w, h)));
                }
            }
        }
        if line == "end" {
            break;
        }
    }
    if !evt3 {
        return Err("not an EVT 3.0 stream: its header has neither `% evt 3.0` nor `% format EVT3;...` (an EVT 2.0 or DAT file? write it with events_file = *.raw from the plant)".into());
    }
    let (w, h) = size.ok_or(
        "EVT 3.0 header names no sensor size: add `% format EVT3;height=H;width=W` or `% geometry WxH`",
    )?;
    if w == 0 || h == 0 || w > 2048 || h > 2048 {
        return Err(format!(
            "EVT 3.0 header: sensor {w} x {h} px, EVT 3.0 addresses 1 to 2048 px a side"
        ));
    }
    Ok((w, h, pos))
}

/// Decodes an EVT 3.0 file's bytes (module doc).
pub fn read_evt3(bytes: &[u8]) -> Result<Evt3Stream, String> {
    let (width, height, start) = header(bytes)?;
    let body = &bytes[start..];
    if !body.len().is_multiple_of(2) {
        return Err(format!(
            "EVT 3.0 stream ends in half a word ({} bytes after the header, an odd number): the file is truncated",
            body.len()
        ));
    }
    let mut events = Vec::with_capacity(body.len() / 4);
    let (mut high, mut low, mut y): (Option<u64>, Option<u64>, Option<u16>) = (None, None, None);
    let mut wraps = 0u64;
    let (mut base_x, mut base_on): (Option<u16>, bool) = (None, false);
    for (k, c) in body.chunks_exact(2).enumerate() {
        let offset = start + 2 * k;
        let w = u16::from_le_bytes([c[0], c[1]]);
        let payload = w & 0x0FFF;
        let mut emit = |x: u16, on: bool| -> Result<(), String> {
            let (Some(h), Some(l), Some(y)) = (high, low, y) else {
                return Err(format!(
                    "EVT 3.0 event at byte {offset} comes before the first TIME_HIGH, TIME_LOW and ADDR_Y: the stream is cut at its start"
                ));
            };
            if u32::from(x) >= width || u32::from(y) >= height {
                return Err(format!(
                    "EVT 3.0 event at byte {offset}: pixel ({x}, {y}) is outside the header's {width} x {height} px sensor"
                ));
            }
            events.push(Event {
                t_us: ((wraps << 24) | (h << 12) | l) as i64,
                x,
                y,
                on,
            });
            Ok(())
        };
        match w >> 12 {
            0x0 => y = Some(payload & 0x7FF),
            0x2 => emit(payload & 0x7FF, payload & 0x800 != 0)?,
            0x3 => {
                base_x = Some(payload & 0x7FF);
                base_on = payload & 0x800 != 0;
            }
            t @ (0x4 | 0x5) => {
                let (bits, mask) = if t == 0x4 { (12, 0xFFF) } else { (8, 0xFF) };
                let b = base_x.ok_or_else(|| {
                    format!("EVT 3.0 vector word at byte {offset} comes before any VECT_BASE_X")
                })?;
                let valid = payload & mask;
                for i in 0..bits {
                    if valid & (1 << i) != 0 {
                        emit(b + i, base_on)?;
                    }
                }
                base_x = Some(b + bits);
            }
            0x6 => low = Some(u64::from(payload)),
            0x8 => {
                let h = u64::from(payload);
                if high.is_some_and(|before| h < before) {
                    wraps += 1;
                }
                high = Some(h);
            }
            0x7 | 0xA | 0xE | 0xF => {}
            t => {
                return Err(format!(
                    "EVT 3.0 word 0x{w:04X} at byte {offset}: type 0x{t:X} is not an EVT 3.0 word type (0x0, 0x2..0x8, 0xA, 0xE, 0xF): not an EVT 3.0 stream, or a corrupt one"
                ))
            }
        }
    }
    Ok(Evt3Stream {
        width,
        height,
        events,
    })
}

#[cfg(test)]
mod tests {
    use super::super::Evt3Writer;
    use super::*;

    fn ev(t_us: i64, x: u16, y: u16, on: bool) -> Event {
        Event { t_us, x, y, on }
    }

    /// Header and the little-endian `words`.
    fn stream(header: &str, words: &[u16]) -> Vec<u8> {
        let mut b = header.as_bytes().to_vec();
        for w in words {
            b.extend_from_slice(&w.to_le_bytes());
        }
        b
    }

    #[test]
    fn what_the_writer_writes_reads_back_across_a_time_wrap() {
        let events = vec![
            ev(0, 0, 0, true),
            ev(5000, 7, 3, true),
            ev(5000, 9, 3, false),
            ev(5001, 9, 4, true),
            ev(8191, 1, 1, false),
            ev((1 << 24) - 1, 639, 479, true),
            ev((1 << 24) + 17, 2, 5, false), // after the 24-bit wrap
            ev(3 << 24, 100, 200, true),     // two wraps later, with no event between
        ];
        let mut w = Evt3Writer::new(Vec::new(), 640, 480).unwrap();
        w.write(&events[..4]).unwrap();
        w.write(&events[4..]).unwrap();
        let s = read_evt3(&w.finish().unwrap()).unwrap();
        assert_eq!((s.width, s.height), (640, 480));
        // 3 << 24 has the TIME_HIGH (0) of (1 << 24) + 17, so the writer emits none and the
        // two wraps between them are invisible: it reads as 1 << 24 (a stream is read back
        // exactly when no 16.777216 s pass without an event, as in a run of the plant)
        let mut want = events.clone();
        want[7].t_us = 1 << 24;
        assert_eq!(s.events, want);
    }

    #[test]
    fn words_of_the_evt3_format_decode_as_the_format_defines_them() {
        // hand-made from the format's table (module doc), Metavision's header lines
        let bytes = stream(
            "% camera_integrator_name Prophesee\n% evt 3.0\n% format EVT3;height=720;width=1280\n% end\n",
            &[
                0x8001, // TIME_HIGH 1: t = 4096
                0x6388, // TIME_LOW 0x388: t = 4096 + 904 = 5000
                0x0803, // ADDR_Y 3 (bit 11, the slave camera, ignored)
                0x2807, // ADDR_X 7 ON
                0x300A, // VECT_BASE_X 10 OFF
                0x4805, // VECT_12 bits 0, 2, 11: base 10 -> 10, 12, 21
                0x5081, // VECT_8 bits 0, 7: base 22 -> 22, 29
                0xA001, // EXT_TRIGGER: no CD event
                0xE123, // OTHERS
                0xF000, // CONTINUED_12
                0x6000, // TIME_LOW 0: t = 4096
                0x2005, // ADDR_X 5 OFF
                0x8FFF, // TIME_HIGH 0xFFF
                0x8000, // TIME_HIGH 0: a wrap
                0x6002, // TIME_LOW 2: t = 2^24 + 2
                0x0004, // ADDR_Y 4
                0x2801, // ADDR_X 1 ON
            ],
        );
        let s = read_evt3(&bytes).unwrap();
        assert_eq!((s.width, s.height), (1280, 720));
        assert_eq!(
            s.events,
            [
                ev(5000, 7, 3, true),
                ev(5000, 10, 3, false),
                ev(5000, 12, 3, false),
                ev(5000, 21, 3, false),
                ev(5000, 22, 3, false),
                ev(5000, 29, 3, false),
                ev(4096, 5, 3, false),
                ev((1 << 24) + 2, 1, 4, true),
            ]
        );
    }

    #[test]
    fn a_bad_stream_is_an_error_that_says_where() {
        let head = "% evt 3.0\n% format EVT3;height=480;width=640\n% end\n";
        let err = |b: &[u8]| read_evt3(b).unwrap_err();
        assert!(err(b"% evt 2.0\n% end\n").contains("not an EVT 3.0 stream"));
        assert!(err(b"% evt 3.0\n% end\n").contains("no sensor size"));
        assert!(err(b"% evt 3.0\n% geom").contains("no end of line"));
        let mut odd = stream(head, &[0x8000]);
        odd.push(0);
        assert!(err(&odd).contains("half a word"));
        let e = err(&stream(head, &[0x8000, 0x2001]));
        assert!(
            e.contains("before the first TIME_HIGH") && e.contains("byte 53"),
            "{e}"
        );
        assert!(err(&stream(head, &[0x8000, 0x6000, 0x0000, 0x4001])).contains("VECT_BASE_X"));
        assert!(err(&stream(head, &[0x9000])).contains("type 0x9"));
        assert!(err(&stream(head, &[0x8000, 0x6000, 0x01E0, 0x2001])).contains("outside"));
        // `% geometry` alone gives the size
        let g = read_evt3(&stream("% evt 3.0\n% geometry 32x16\n% end\n", &[])).unwrap();
        assert_eq!((g.width, g.height, g.events.len()), (32, 16, 0));
    }
}
