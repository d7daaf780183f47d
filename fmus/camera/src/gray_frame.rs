//! A camera frame as bytes: the FMI 3.0 Binary `image` that the plant outputs with
//! `tracker = external` and a tracker FMU reads (docs/MODEL.md "Tracker", "The frame as
//! Binary").
//!
//! Layout, little-endian, a 20-byte header then the pixels:
//!
//! ```text
//! offset  size  field
//!  0      4     magic b"MGF1"
//!  4      4     u32 frame index (0 = the reference frame)
//!  8      2     u16 sensor width W [px]
//! 10      2     u16 sensor height H [px]
//! 12      2     u16 window x0 (left column) [px]
//! 14      2     u16 window y0 (top row) [px]
//! 16      2     u16 window width w [px]
//! 18      2     u16 window height h [px]
//! 20      w h   8-bit grey levels, row-major, top row first
//! ```
//!
//! Pixel (i, j) of the window, byte `20 + j w + i`, is centred at sensor coordinates
//! (x0 + i, y0 + j) in OpenCV's convention (the centre of the sensor's top-left pixel is
//! (0, 0)). The window lies inside the sensor (`x0 + w <= W`, `y0 + h <= H`) and is not empty;
//! the byte string is exactly `20 + w h` bytes long.
//!
//! Before the first frame (and whenever a plant outputs none) the value is [`NO_FRAME`]: the
//! header alone, magic `MGF1` and every other field 0 (a 0 x 0 window of a 0 x 0 sensor), so
//! that a Binary output is never zero bytes long (some hosts cannot record an empty Binary:
//! fmusim 0.0.39 crashes on one). [`is_no_frame`] tells it; [`decode`] refuses it.

use crate::error::CameraError;
use crate::frame::{Frame, PixelRect};

/// The first four bytes of a frame.
pub const MAGIC: [u8; 4] = *b"MGF1";

/// Bytes before the pixels.
pub const HEADER_LEN: usize = 20;

/// The value of an image with no frame in it: the header alone, every field after the magic 0.
pub const NO_FRAME: [u8; HEADER_LEN] = {
    let mut b = [0u8; HEADER_LEN];
    b[0] = MAGIC[0];
    b[1] = MAGIC[1];
    b[2] = MAGIC[2];
    b[3] = MAGIC[3];
    b
};

/// Whether `bytes` holds no frame: empty (an FMU that never wrote one) or [`NO_FRAME`].
pub fn is_no_frame(bytes: &[u8]) -> bool {
    bytes.is_empty() || bytes == NO_FRAME
}

fn bad(cause: String) -> CameraError {
    CameraError::FrameBytes(cause)
}

/// Write `frame` with frame index `index` into `out` (cleared first; its buffer is reused).
pub fn encode_into(frame: &Frame, index: u32, out: &mut Vec<u8>) -> Result<(), CameraError> {
    let r = frame.rect;
    let fields = [
        ("sensor width", frame.full_width),
        ("sensor height", frame.full_height),
        ("window x0", r.x),
        ("window y0", r.y),
        ("window width", r.width),
        ("window height", r.height),
    ];
    if frame.pixels.len() != r.width as usize * r.height as usize {
        return Err(bad(format!(
            "the frame holds {} pixels for a {} x {} px window",
            frame.pixels.len(),
            r.width,
            r.height
        )));
    }
    out.clear();
    out.reserve(HEADER_LEN + frame.pixels.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&index.to_le_bytes());
    for (name, v) in fields {
        let v = u16::try_from(v)
            .map_err(|_| bad(format!("{name} {v} px does not fit the header's 16 bits")))?;
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&frame.pixels);
    Ok(())
}

/// Read a frame written by [`encode_into`] (or by any writer of the module doc's layout): its
/// frame index and the frame (with `index` set to it). Errors name what is wrong: a short
/// header, the magic, an empty window, a window outside the sensor, a length that does not
/// match the window.
pub fn decode(bytes: &[u8]) -> Result<(u32, Frame), CameraError> {
    if bytes.len() < HEADER_LEN {
        return Err(bad(format!(
            "{} bytes are shorter than the {HEADER_LEN}-byte header (an empty image: no frame \
             was written yet)",
            bytes.len()
        )));
    }
    if bytes[..4] != MAGIC {
        return Err(bad(format!(
            "magic {:?} is not {:?}: not a camera frame of this layout",
            String::from_utf8_lossy(&bytes[..4]),
            String::from_utf8_lossy(&MAGIC)
        )));
    }
    let index = u32::from_le_bytes([bytes[4], bytes[5], bytes[6], bytes[7]]);
    let u16_at = |o: usize| u16::from_le_bytes([bytes[o], bytes[o + 1]]) as u32;
    let (full_width, full_height) = (u16_at(8), u16_at(10));
    let rect = PixelRect {
        x: u16_at(12),
        y: u16_at(14),
        width: u16_at(16),
        height: u16_at(18),
    };
    let sensor = PixelRect {
        x: 0,
        y: 0,
        width: full_width,
        height: full_height,
    };
    if rect.width == 0 || rect.height == 0 || !sensor.contains(&rect) {
        return Err(bad(format!(
            "frame {index}: window {} x {} px at ({}, {}) is empty or outside the {} x {} px \
             sensor",
            rect.width, rect.height, rect.x, rect.y, full_width, full_height
        )));
    }
    let n = rect.width as usize * rect.height as usize;
    if bytes.len() != HEADER_LEN + n {
        return Err(bad(format!(
            "frame {index}: {} bytes, but a {} x {} px window takes {HEADER_LEN} + {n} bytes",
            bytes.len(),
            rect.width,
            rect.height
        )));
    }
    Ok((
        index,
        Frame {
            rect,
            full_width,
            full_height,
            pixels: bytes[HEADER_LEN..].to_vec(),
            index: index as u64,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Frame {
        Frame {
            rect: PixelRect {
                x: 3,
                y: 2,
                width: 4,
                height: 3,
            },
            full_width: 10,
            full_height: 8,
            pixels: (0..12).map(|k| 20 * k as u8).collect(),
            index: 0,
        }
    }

    #[test]
    fn bytes_follow_the_documented_layout_and_read_back() {
        let f = frame();
        let mut b = vec![9; 3];
        encode_into(&f, 7, &mut b).unwrap();
        assert_eq!(&b[..4], b"MGF1");
        let le16 = |o: usize| u16::from_le_bytes([b[o], b[o + 1]]);
        assert_eq!(u32::from_le_bytes([b[4], b[5], b[6], b[7]]), 7);
        assert_eq!(
            [le16(8), le16(10), le16(12), le16(14), le16(16), le16(18)],
            [10, 8, 3, 2, 4, 3]
        );
        // pixel (i, j) = (1, 2) of the window is sensor pixel (4, 4)
        assert_eq!(b[HEADER_LEN + 2 * 4 + 1], f.get(4, 4).unwrap());
        let (index, back) = decode(&b).unwrap();
        assert_eq!(index, 7);
        assert_eq!(back, Frame { index: 7, ..f });
    }

    #[test]
    fn bad_bytes_are_errors_naming_the_cause() {
        let mut b = Vec::new();
        encode_into(&frame(), 1, &mut b).unwrap();
        let err = |b: &[u8]| decode(b).unwrap_err().to_string();
        assert!(err(&[]).contains("no frame was written"), "{}", err(&[]));
        let mut m = b.clone();
        m[0] = b'X';
        assert!(err(&m).contains("magic"), "{}", err(&m));
        assert!(err(&b[..b.len() - 1]).contains("takes 20 + 12 bytes"));
        let mut outside = b.clone();
        outside[12] = 7; // x0 = 7: 7 + 4 > 10
        assert!(
            err(&outside).contains("outside the 10 x 8 px sensor"),
            "{}",
            err(&outside)
        );
        let mut empty = b.clone();
        empty[16] = 0;
        assert!(err(&empty).contains("empty"));
        let short = Frame {
            pixels: vec![0; 5],
            ..frame()
        };
        assert!(encode_into(&short, 0, &mut b).is_err());
    }
}
