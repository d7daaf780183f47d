//! A rectangle of pixels in full-image coordinates: a frame's window on the sensor, a
//! tracker's region of interest.

/// Axis-aligned rectangle of pixels in full-image coordinates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct PixelRect {
    /// Left column.
    pub x: u32,
    /// Top row.
    pub y: u32,
    /// Width [px].
    pub width: u32,
    /// Height [px].
    pub height: u32,
}

impl PixelRect {
    /// A rectangle of `width` x `height` centred on (cx, cy), rounded to whole pixels.
    pub fn centred(cx: f64, cy: f64, width: u32, height: u32) -> Self {
        Self {
            x: (cx - (width as f64 - 1.0) / 2.0).round().max(0.0) as u32,
            y: (cy - (height as f64 - 1.0) / 2.0).round().max(0.0) as u32,
            width,
            height,
        }
    }

    /// True when `inner` lies inside `self`.
    pub fn contains(&self, inner: &PixelRect) -> bool {
        inner.x >= self.x
            && inner.y >= self.y
            && inner.x as u64 + inner.width as u64 <= self.x as u64 + self.width as u64
            && inner.y as u64 + inner.height as u64 <= self.y as u64 + self.height as u64
    }

    /// True when pixel (x, y) lies inside `self`.
    pub fn contains_pixel(&self, x: u32, y: u32) -> bool {
        x >= self.x
            && y >= self.y
            && (x as u64) < self.x as u64 + self.width as u64
            && (y as u64) < self.y as u64 + self.height as u64
    }

    /// Centre in pixel-centre coordinates.
    pub fn centre(&self) -> (f64, f64) {
        (
            self.x as f64 + (self.width as f64 - 1.0) / 2.0,
            self.y as f64 + (self.height as f64 - 1.0) / 2.0,
        )
    }
}
