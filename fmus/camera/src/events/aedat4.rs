//! Events as an AEDAT4 file (iniVation's DV format, `.aedat4`), as the PyPI decoder `aedat`
//! (2.3.0) and DV read it (docs/MODEL.md "Event camera"; tests/python/test_event_file.py decodes
//! the plant's file with `aedat` and compares it with the plant's counters).
//!
//! The file: the magic `#!AER-DAT4.0\r\n`; a u32 length and the IOHeader, a FlatBuffers table
//! (file identifier `IOHE`) whose `compression` (None) and `file_data_position` (-1: no data
//! table, packets to the end of the file) are left at their schema defaults and whose
//! `description` is the DV XML naming stream 0, type `EVTS`, of `sizeX` x `sizeY` px; then one
//! packet per [`Aedat4Writer::write`] call with events: u32 stream id (0), u32 length and a
//! size-prefixed FlatBuffers `EventPacket` (identifier `EVTS`), uncompressed:
//!
//! ```text
//! offset  bytes                  field
//! 0       u32 = length - 4       size prefix
//! 4       u32 = 16               root table at 20
//! 8       "EVTS"                 file identifier
//! 12      u16 6, u16 8, u16 4    vtable: its size, the table's size, field 0 (elements) at +4
//! 18      2 zero bytes           padding
//! 20      i32 = 8                the table; its vtable at 20 - 8 = 12
//! 24      u32 = 4                elements: the vector at 28
//! 28      u32 = n                vector length
//! 32      n x 16 bytes           struct Event { t: i64 [us], x: i16, y: i16, on: bool, 3 pad }
//! ```
//!
//! (FlatBuffers' little-endian layout, offsets relative to where they are stored; the events
//! start on an 8-byte boundary of the packet, as the struct's i64 needs.) No FlatBuffers crate
//! is used: the two fixed layouts above are all the writer needs, written by hand; the
//! independent decoder checks them. Times are microseconds from the start of the run (DV
//! writes Unix time; both are i64 us).

use std::io::Write;

use super::sink::EventSink;
use super::Event;

const MAGIC: &[u8] = b"#!AER-DAT4.0\r\n";

/// An AEDAT4 writer over any byte sink (module doc).
pub struct Aedat4Writer<W: Write> {
    sink: EventSink<W>,
    last_t: i64,
    packet: Vec<u8>,
}

/// The IOHeader table of a `width` x `height` event stream (module doc).
fn io_header(width: u32, height: u32) -> Vec<u8> {
    let description = format!(
        "<dv version=\"2.0\"><node name=\"outInfo\" path=\"/mainloop/Recorder/outInfo/\">\
         <node name=\"0\" path=\"/mainloop/Recorder/outInfo/0/\">\
         <attr key=\"compression\" type=\"string\">NONE</attr>\
         <attr key=\"originalModuleName\" type=\"string\">marths</attr>\
         <attr key=\"originalOutputName\" type=\"string\">events</attr>\
         <attr key=\"typeDescription\" type=\"string\">Array of events (polarity ON/OFF).</attr>\
         <attr key=\"typeIdentifier\" type=\"string\">EVTS</attr>\
         <node name=\"info\" path=\"/mainloop/Recorder/outInfo/0/info/\">\
         <attr key=\"sizeX\" type=\"int\">{width}</attr>\
         <attr key=\"sizeY\" type=\"int\">{height}</attr>\
         <attr key=\"source\" type=\"string\">marths virtual event camera</attr>\
         </node></node></node></dv>"
    );
    let mut b = Vec::with_capacity(40 + description.len());
    b.extend_from_slice(&20u32.to_le_bytes()); // root table at 20
    b.extend_from_slice(b"IOHE");
    // vtable at 8: 3 fields; compression and file_data_position absent (defaults None, -1),
    // description at +4 of the table
    for v in [10u16, 8, 0, 0, 4] {
        b.extend_from_slice(&v.to_le_bytes());
    }
    b.extend_from_slice(&[0, 0]); // to 20
    b.extend_from_slice(&12i32.to_le_bytes()); // table at 20, vtable at 20 - 12 = 8
    b.extend_from_slice(&4u32.to_le_bytes()); // description: the string at 24 + 4 = 28
    b.extend_from_slice(&(description.len() as u32).to_le_bytes());
    b.extend_from_slice(description.as_bytes());
    b.push(0); // strings end with a NUL
    while b.len() % 4 != 0 {
        b.push(0);
    }
    b
}

impl<W: Write> Aedat4Writer<W> {
    /// Writes the magic and the IOHeader of a `width` x `height` sensor.
    pub fn new(mut out: W, width: u32, height: u32) -> Result<Self, String> {
        if width == 0 || height == 0 || width > 32767 || height > 32767 {
            return Err(format!(
                "AEDAT4 events address 32767 x 32767 px at most (i16), the sensor is {width} x {height}"
            ));
        }
        let header = io_header(width, height);
        out.write_all(MAGIC)
            .and_then(|()| out.write_all(&(header.len() as u32).to_le_bytes()))
            .and_then(|()| out.write_all(&header))
            .map_err(|e| format!("cannot write the AEDAT4 header: {e}"))?;
        Ok(Self {
            sink: EventSink::new(out, "AEDAT4"),
            last_t: 0,
            packet: Vec::new(),
        })
    }

    /// Appends `events` (time-ordered, t >= 0, after those written before) as one packet; none
    /// writes nothing.
    pub fn write(&mut self, events: &[Event]) -> Result<(), String> {
        if events.is_empty() {
            return Ok(());
        }
        let n = u32::try_from(events.len())
            .ok()
            .filter(|&n| n <= (u32::MAX - 32) / 16)
            .ok_or("an AEDAT4 packet holds fewer than 2^28 events")?;
        let p = &mut self.packet;
        p.clear();
        let length = 32 + 16 * n; // the flatbuffer with its size prefix
        p.extend_from_slice(&0u32.to_le_bytes()); // stream id
        p.extend_from_slice(&length.to_le_bytes());
        p.extend_from_slice(&(length - 4).to_le_bytes()); // size prefix
        p.extend_from_slice(&16u32.to_le_bytes()); // root table at 4 + 16 = 20
        p.extend_from_slice(b"EVTS");
        for v in [6u16, 8, 4] {
            p.extend_from_slice(&v.to_le_bytes());
        }
        p.extend_from_slice(&[0, 0]);
        p.extend_from_slice(&8i32.to_le_bytes()); // vtable at 20 - 8 = 12
        p.extend_from_slice(&4u32.to_le_bytes()); // elements at 24 + 4 = 28
        p.extend_from_slice(&n.to_le_bytes());
        for e in events {
            if e.t_us < self.last_t {
                return Err(format!(
                    "AEDAT4 events must come in time order: {} us after {} us",
                    e.t_us, self.last_t
                ));
            }
            if e.x > 32767 || e.y > 32767 {
                return Err(format!(
                    "event at ({}, {}) is outside AEDAT4's i16 coordinates",
                    e.x, e.y
                ));
            }
            self.last_t = e.t_us;
            p.extend_from_slice(&e.t_us.to_le_bytes());
            p.extend_from_slice(&(e.x as i16).to_le_bytes());
            p.extend_from_slice(&(e.y as i16).to_le_bytes());
            p.extend_from_slice(&[e.on as u8, 0, 0, 0]);
        }
        debug_assert_eq!(p.len(), 8 + length as usize);
        self.sink.write(p, events.len())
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

    fn u32_at(b: &[u8], i: usize) -> u32 {
        u32::from_le_bytes(b[i..i + 4].try_into().unwrap())
    }

    #[test]
    fn packets_follow_the_flatbuffers_layout() {
        let ev = |t_us, x, y, on| Event { t_us, x, y, on };
        let mut w = Aedat4Writer::new(Vec::new(), 320, 240).unwrap();
        w.write(&[]).unwrap();
        w.write(&[ev(5000, 7, 3, true), ev(5001, 300, 239, false)])
            .unwrap();
        let bytes = w.finish().unwrap();
        assert!(bytes.starts_with(MAGIC));
        let h = MAGIC.len();
        let len = u32_at(&bytes, h) as usize;
        let header = &bytes[h + 4..h + 4 + len];
        // root -> table; table - soffset -> vtable; description field -> string
        let table = u32_at(header, 0) as usize;
        assert_eq!(&header[4..8], b"IOHE");
        let vtable =
            table - i32::from_le_bytes(header[table..table + 4].try_into().unwrap()) as usize;
        let field = u16::from_le_bytes([header[vtable + 8], header[vtable + 9]]) as usize;
        let s = table + field + u32_at(header, table + field) as usize;
        let text = std::str::from_utf8(&header[s + 4..s + 4 + u32_at(header, s) as usize]).unwrap();
        assert!(text.starts_with("<dv"), "{text}");
        assert!(text.contains(">EVTS<") && text.contains("sizeX\" type=\"int\">320<"));
        // one packet (the empty write wrote none): stream 0, the size-prefixed EventPacket
        let p = &bytes[h + 4 + len..];
        assert_eq!(u32_at(p, 0), 0);
        let fb = &p[8..];
        assert_eq!(u32_at(p, 4) as usize, fb.len());
        assert_eq!(u32_at(fb, 0) as usize, fb.len() - 4);
        assert_eq!(&fb[8..12], b"EVTS");
        let table = 4 + u32_at(fb, 4) as usize;
        let vtable = table - i32::from_le_bytes(fb[table..table + 4].try_into().unwrap()) as usize;
        let field = u16::from_le_bytes([fb[vtable + 4], fb[vtable + 5]]) as usize;
        let vector = table + field + u32_at(fb, table + field) as usize;
        assert_eq!(u32_at(fb, vector), 2);
        let e = &fb[vector + 4..];
        assert_eq!((vector + 4) % 8, 0, "the i64 events are 8-byte aligned");
        assert_eq!(i64::from_le_bytes(e[0..8].try_into().unwrap()), 5000);
        assert_eq!(&e[8..13], &[7, 0, 3, 0, 1]);
        assert_eq!(i64::from_le_bytes(e[16..24].try_into().unwrap()), 5001);
        assert_eq!(&e[24..29], &[44, 1, 239, 0, 0]);
        assert_eq!(e.len(), 32);
        let mut w = Aedat4Writer::new(Vec::new(), 320, 240).unwrap();
        w.write(&[ev(10, 1, 1, true)]).unwrap();
        assert!(w
            .write(&[ev(9, 1, 1, true)])
            .unwrap_err()
            .contains("time order"));
    }
}
