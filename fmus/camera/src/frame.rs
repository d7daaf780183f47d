//! One monochrome 8-bit camera picture, possibly only a window of the full sensor (the "small
//! render target around the ROI"), and its PNG dump.
//!
//! Pixel (i, j) of the buffer is pixel (origin.0 + i, origin.1 + j) of the full image, so
//! trackers and the calibration work in full-image pixel coordinates whatever was rendered.

use std::path::Path;

use crate::error::CameraError;
/// The rectangle a frame's buffer covers (pixel_rect.rs), also reachable by this path.
pub use crate::pixel_rect::PixelRect;

/// A rendered picture.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Where the buffer lies in the full image.
    pub rect: PixelRect,
    /// Size of the full image (the sensor) [px].
    pub full_width: u32,
    /// Height of the full image [px].
    pub full_height: u32,
    /// Row-major grey levels, `rect.width * rect.height` bytes.
    pub pixels: Vec<u8>,
    /// Frame counter of the camera that made it (0 for the first).
    pub index: u64,
}

impl Frame {
    /// A full image of `width` x `height` px (the buffer is the whole sensor), frame 0;
    /// `pixels` row-major, `width * height` bytes.
    pub fn full(width: u32, height: u32, pixels: Vec<u8>) -> Frame {
        Frame {
            rect: PixelRect {
                x: 0,
                y: 0,
                width,
                height,
            },
            full_width: width,
            full_height: height,
            pixels,
            index: 0,
        }
    }

    /// Grey level at full-image pixel (x, y); None outside the buffer.
    pub fn get(&self, x: u32, y: u32) -> Option<u8> {
        let (i, j) = (x.checked_sub(self.rect.x)?, y.checked_sub(self.rect.y)?);
        if i >= self.rect.width || j >= self.rect.height {
            return None;
        }
        Some(self.pixels[(j * self.rect.width + i) as usize])
    }

    /// Writes the buffer as an 8-bit greyscale PNG.
    pub fn save_png(&self, path: &Path) -> Result<(), CameraError> {
        let io = |e: std::io::Error| CameraError::Io {
            path: path.to_path_buf(),
            cause: e.to_string(),
        };
        let file = std::fs::File::create(path).map_err(io)?;
        let mut enc = png::Encoder::new(
            std::io::BufWriter::new(file),
            self.rect.width,
            self.rect.height,
        );
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let png_err = |e: png::EncodingError| CameraError::Io {
            path: path.to_path_buf(),
            cause: e.to_string(),
        };
        let mut w = enc.write_header().map_err(png_err)?;
        w.write_image_data(&self.pixels).map_err(png_err)?;
        w.finish().map_err(png_err)
    }

    /// Reads an 8-bit greyscale PNG written by [`Frame::save_png`] as a full image.
    pub fn load_png(path: &Path) -> Result<Frame, CameraError> {
        let err = |cause: String| CameraError::Io {
            path: path.to_path_buf(),
            cause,
        };
        let file = std::fs::File::open(path).map_err(|e| err(e.to_string()))?;
        let mut dec = png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .map_err(|e| err(e.to_string()))?;
        let info = dec.info().clone();
        if info.color_type != png::ColorType::Grayscale || info.bit_depth != png::BitDepth::Eight {
            return Err(err(format!(
                "expected an 8-bit greyscale PNG, found {:?} {:?}",
                info.color_type, info.bit_depth
            )));
        }
        let mut pixels = vec![0; (info.width * info.height) as usize];
        dec.next_frame(&mut pixels)
            .map_err(|e| err(e.to_string()))?;
        Ok(Frame::full(info.width, info.height, pixels))
    }
}
