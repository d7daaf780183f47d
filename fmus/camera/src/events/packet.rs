//! The events of a communication step as bytes: the FMI 3.0 Binary `events` that the plant
//! outputs with `tracker = events` and an event tracker FMU reads (docs/MODEL.md "Event
//! camera", "Event tracker FMU"), and the time base of its camera instants.
//!
//! Layout, little-endian, unpadded, `4 + 13 n` bytes:
//!
//! ```text
//! offset      size  field
//!  0          4     u32 count n
//!  4 + 13 i   2     u16 x of event i [px, full sensor]
//!  6 + 13 i   2     u16 y [px, full sensor]
//!  8 + 13 i   8     i64 t [us from the start]
//! 16 + 13 i   1     u8 polarity (1 ON, 0 OFF)
//! ```
//!
//! No events is the count 0 alone (4 zero bytes, never an empty Binary). Camera instant `k`
//! (`k / camera_rate` s after the start) is at [`instant_us`]`(k, camera_rate)` =
//! `round(1e6 k / camera_rate)` us, the time the plant's event tracker is given for it.

use super::Event;

/// Bytes of one event in a packet.
pub const PACKET_EVENT_BYTES: usize = 13;

/// Bytes before the events.
pub const PACKET_HEADER_BYTES: usize = 4;

/// `events` as a packet (module doc) in `out` (cleared first; its buffer is reused).
pub fn encode_packet(events: &[Event], out: &mut Vec<u8>) {
    out.clear();
    out.reserve(PACKET_HEADER_BYTES + PACKET_EVENT_BYTES * events.len());
    out.extend_from_slice(&(events.len() as u32).to_le_bytes());
    for e in events {
        out.extend_from_slice(&e.x.to_le_bytes());
        out.extend_from_slice(&e.y.to_le_bytes());
        out.extend_from_slice(&e.t_us.to_le_bytes());
        out.push(e.on as u8);
    }
}

/// The events of packet `bytes` into `out` (cleared first). An error names what is wrong: a
/// length that is not `4 + 13 n`, a count that disagrees with it, a polarity other than 0 or 1.
pub fn decode_packet(bytes: &[u8], out: &mut Vec<Event>) -> Result<(), String> {
    out.clear();
    let body = bytes.len().checked_sub(PACKET_HEADER_BYTES);
    let Some(body) = body.filter(|b| b % PACKET_EVENT_BYTES == 0) else {
        return Err(format!(
            "{} bytes is not 4 + 13 n (a u32 count n, then 13 bytes per event: u16 x, u16 y, \
             i64 t [us], u8 polarity; docs/MODEL.md \"Event camera\")",
            bytes.len()
        ));
    };
    let n = body / PACKET_EVENT_BYTES;
    let count = u32::from_le_bytes(bytes[..4].try_into().expect("4 bytes")) as usize;
    if count != n {
        return Err(format!(
            "the count says {count} events but the {} bytes hold {n}",
            bytes.len()
        ));
    }
    out.reserve(n);
    for (i, e) in bytes[PACKET_HEADER_BYTES..]
        .chunks_exact(PACKET_EVENT_BYTES)
        .enumerate()
    {
        let on = match e[12] {
            0 => false,
            1 => true,
            p => return Err(format!("event {i} has polarity {p}, not 0 (OFF) or 1 (ON)")),
        };
        out.push(Event {
            x: u16::from_le_bytes([e[0], e[1]]),
            y: u16::from_le_bytes([e[2], e[3]]),
            t_us: i64::from_le_bytes(e[4..12].try_into().expect("8 bytes")),
            on,
        });
    }
    Ok(())
}

/// The time of camera instant `k` of a camera at `rate_hz` [us from the start]:
/// `round(1e6 k / rate_hz)` (module doc).
pub fn instant_us(k: u64, rate_hz: f64) -> i64 {
    (k as f64 / rate_hz * 1e6).round() as i64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_packet_decodes_to_its_events_and_bad_lengths_are_named() {
        let events = [
            Event {
                t_us: 976,
                x: 3,
                y: 400,
                on: true,
            },
            Event {
                t_us: -1,
                x: 65535,
                y: 0,
                on: false,
            },
        ];
        let mut bytes = Vec::new();
        encode_packet(&events, &mut bytes);
        assert_eq!(bytes.len(), 4 + 13 * 2);
        let mut back = vec![events[0]];
        decode_packet(&bytes, &mut back).unwrap();
        assert_eq!(back, events);
        encode_packet(&[], &mut bytes);
        assert_eq!(bytes, [0, 0, 0, 0]);
        decode_packet(&bytes, &mut back).unwrap();
        assert!(back.is_empty());
        let e = decode_packet(&[0; 3], &mut back).unwrap_err();
        assert!(e.starts_with("3 bytes is not 4 + 13 n"), "{e}");
        let e = decode_packet(&[1, 0, 0, 0], &mut back).unwrap_err();
        assert_eq!(e, "the count says 1 events but the 4 bytes hold 0");
        let mut bad = vec![1, 0, 0, 0];
        bad.extend([0; 12]);
        bad.push(2);
        let e = decode_packet(&bad, &mut back).unwrap_err();
        assert_eq!(e, "event 0 has polarity 2, not 0 (OFF) or 1 (ON)");
    }

    #[test]
    fn instants_are_the_rounded_microseconds() {
        assert_eq!(instant_us(1, 1024.0), 977); // 976.5625 us
        assert_eq!(instant_us(2, 1024.0), 1953); // 1953.125 us
        assert_eq!(instant_us(1024, 1024.0), 1_000_000);
    }
}
