//! The event tracker's reference as bytes: the FMI 3.0 Binary `event_reference` that the plant
//! outputs with `tracker = events` from initialization on and an event tracker FMU reads
//! (docs/MODEL.md "Event tracker FMU"): the linear intensities of the event sensor's window
//! with the bay at rest (time 0), what `EventTracker::new` takes as `reference` over `rect`.
//!
//! Layout, little-endian, a 16-byte header then the intensities:
//!
//! ```text
//! offset  size   field
//!  0      4      magic b"MER1"
//!  4      2      u16 sensor width W [px]
//!  6      2      u16 sensor height H [px]
//!  8      2      u16 window x0 (left column) [px]
//! 10      2      u16 window y0 (top row) [px]
//! 12      2      u16 window width w [px]
//! 14      2      u16 window height h [px]
//! 16      4 w h  f32 linear intensities (0: black, 1: white), row-major, top row first
//! ```
//!
//! Intensity (i, j), bytes `16 + 4 (j w + i)`, is sensor pixel (x0 + i, y0 + j). The window
//! lies inside the sensor and is not empty; the intensities are finite; the byte string is
//! exactly `16 + 4 w h` bytes long. With another tracker the value is [`NO_REFERENCE`], the
//! header alone with every field after the magic 0 (never an empty Binary, as `image`).

use crate::frame::PixelRect;

/// The first four bytes of a reference.
pub const REFERENCE_MAGIC: [u8; 4] = *b"MER1";

/// Bytes before the intensities.
pub const REFERENCE_HEADER_LEN: usize = 16;

/// The value with no reference: the header alone, every field after the magic 0.
pub const NO_REFERENCE: [u8; REFERENCE_HEADER_LEN] = {
    let mut b = [0u8; REFERENCE_HEADER_LEN];
    b[0] = REFERENCE_MAGIC[0];
    b[1] = REFERENCE_MAGIC[1];
    b[2] = REFERENCE_MAGIC[2];
    b[3] = REFERENCE_MAGIC[3];
    b
};

/// The reference of an event sensor's window.
#[derive(Clone, Debug, PartialEq)]
pub struct EventReference {
    /// Sensor width and height [px].
    pub sensor: [u32; 2],
    /// The event sensor's window on it.
    pub rect: PixelRect,
    /// Linear intensities over `rect`, row-major.
    pub intensities: Vec<f32>,
}

/// Whether `bytes` holds no reference: empty (an FMU that never wrote one) or [`NO_REFERENCE`].
pub fn is_no_reference(bytes: &[u8]) -> bool {
    bytes.is_empty() || bytes == NO_REFERENCE
}

impl EventReference {
    /// The bytes (module doc) in `out` (cleared first); an error names a field that does not
    /// fit its u16 or a pixel count that does not fit the window.
    pub fn encode_into(&self, out: &mut Vec<u8>) -> Result<(), String> {
        let r = self.rect;
        let fields = [
            ("sensor width", self.sensor[0]),
            ("sensor height", self.sensor[1]),
            ("window x0", r.x),
            ("window y0", r.y),
            ("window width", r.width),
            ("window height", r.height),
        ];
        if self.intensities.len() != r.width as usize * r.height as usize {
            return Err(format!(
                "the reference holds {} intensities for a {} x {} px window",
                self.intensities.len(),
                r.width,
                r.height
            ));
        }
        out.clear();
        out.reserve(REFERENCE_HEADER_LEN + 4 * self.intensities.len());
        out.extend_from_slice(&REFERENCE_MAGIC);
        for (name, v) in fields {
            let v = u16::try_from(v).map_err(|_| format!("{name} {v} px exceeds 65535"))?;
            out.extend_from_slice(&v.to_le_bytes());
        }
        for i in &self.intensities {
            out.extend_from_slice(&i.to_le_bytes());
        }
        Ok(())
    }

    /// The reference of `bytes` (module doc); an error names what is wrong (the magic, the
    /// length against the window, a window outside the sensor, a non-finite intensity).
    pub fn decode(bytes: &[u8]) -> Result<EventReference, String> {
        if bytes.len() < REFERENCE_HEADER_LEN || bytes[..4] != REFERENCE_MAGIC {
            return Err(format!(
                "{} bytes without the 16-byte header of magic MER1 (docs/MODEL.md \"Event \
                 tracker FMU\")",
                bytes.len()
            ));
        }
        let u = |i: usize| u16::from_le_bytes([bytes[4 + 2 * i], bytes[5 + 2 * i]]) as u32;
        let sensor = [u(0), u(1)];
        let rect = PixelRect {
            x: u(2),
            y: u(3),
            width: u(4),
            height: u(5),
        };
        let n = rect.width as usize * rect.height as usize;
        let sensor_rect = PixelRect {
            x: 0,
            y: 0,
            width: sensor[0],
            height: sensor[1],
        };
        if n == 0 || !sensor_rect.contains(&rect) {
            return Err(format!(
                "the window {} x {} px at ({}, {}) is empty or not inside the {} x {} px sensor",
                rect.width, rect.height, rect.x, rect.y, sensor[0], sensor[1]
            ));
        }
        if bytes.len() != REFERENCE_HEADER_LEN + 4 * n {
            return Err(format!(
                "{} bytes for a {} x {} px window, which takes 16 + 4 x {n} = {} bytes",
                bytes.len(),
                rect.width,
                rect.height,
                REFERENCE_HEADER_LEN + 4 * n
            ));
        }
        let intensities: Vec<f32> = bytes[REFERENCE_HEADER_LEN..]
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes(b.try_into().expect("4 bytes")))
            .collect();
        if let Some(k) = intensities.iter().position(|i| !i.is_finite()) {
            return Err(format!(
                "intensity {} at window pixel ({}, {}) is not finite",
                intensities[k],
                k % rect.width as usize,
                k / rect.width as usize
            ));
        }
        Ok(EventReference {
            sensor,
            rect,
            intensities,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference() -> EventReference {
        EventReference {
            sensor: [320, 240],
            rect: PixelRect {
                x: 10,
                y: 20,
                width: 3,
                height: 2,
            },
            intensities: vec![0.0, 0.25, 0.5, 0.75, 1.0, 0.125],
        }
    }

    #[test]
    fn a_reference_decodes_to_itself_and_bad_bytes_are_named() {
        let r = reference();
        let mut b = Vec::new();
        r.encode_into(&mut b).unwrap();
        assert_eq!(b.len(), 16 + 4 * 6);
        assert_eq!(EventReference::decode(&b).unwrap(), r);
        assert!(is_no_reference(&NO_REFERENCE) && is_no_reference(&[]) && !is_no_reference(&b));
        let e = EventReference::decode(&b[..b.len() - 4]).unwrap_err();
        assert_eq!(
            e,
            "36 bytes for a 3 x 2 px window, which takes 16 + 4 x 6 = 40 bytes"
        );
        let e = EventReference::decode(&NO_REFERENCE).unwrap_err();
        assert!(e.contains("empty or not inside"), "{e}");
        let e = EventReference::decode(b"MGF1 and more bytes").unwrap_err();
        assert!(e.contains("magic MER1"), "{e}");
        let mut nan = r.clone();
        nan.intensities[4] = f32::NAN;
        nan.encode_into(&mut b).unwrap();
        let e = EventReference::decode(&b).unwrap_err();
        assert_eq!(e, "intensity NaN at window pixel (1, 1) is not finite");
        let mut short = r;
        short.intensities.pop();
        assert!(short.encode_into(&mut b).is_err());
    }
}
