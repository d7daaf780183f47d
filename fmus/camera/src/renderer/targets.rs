//! The render targets of the window and the read-back of its grey levels.
//!
//! A monochrome 8-bit colour target (R8Unorm) of the window's size, a multisampled one resolved
//! into it when `msaa > 1`, a 32-bit float depth target, and a mappable buffer whose rows are
//! padded to wgpu's copy alignment (256 bytes); the read-back unpacks them into tightly packed
//! rows.

use std::sync::mpsc;
use std::time::{Duration, Instant};

use crate::error::CameraError;
use crate::frame::PixelRect;

/// How long a frame's read-back waits for its render in all before it is an error.
const READBACK_WAIT: Duration = Duration::from_secs(120);

pub(super) const TARGET_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;
pub(super) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The window's targets and its read-back buffer.
pub(super) struct Targets {
    target: wgpu::Texture,
    pub target_view: wgpu::TextureView,
    pub msaa_view: Option<wgpu::TextureView>,
    pub depth_view: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row: u32,
}

impl Targets {
    pub(super) fn new(device: &wgpu::Device, window: PixelRect, samples: u32) -> Self {
        let extent = wgpu::Extent3d {
            width: window.width,
            height: window.height,
            depth_or_array_layers: 1,
        };
        let texture = |label: &str, format, sample_count, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent,
                mip_level_count: 1,
                sample_count,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let target = texture(
            "target",
            TARGET_FORMAT,
            1,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let target_view = target.create_view(&Default::default());
        let msaa_view = (samples > 1).then(|| {
            texture(
                "msaa",
                TARGET_FORMAT,
                samples,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
            .create_view(&Default::default())
        });
        let depth_view = texture(
            "depth",
            DEPTH_FORMAT,
            samples,
            wgpu::TextureUsages::RENDER_ATTACHMENT,
        )
        .create_view(&Default::default());
        let padded_row = window.width.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded_row as u64 * window.height as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Targets {
            target,
            target_view,
            msaa_view,
            depth_view,
            readback,
            padded_row,
        }
    }

    /// Records the copy of the colour target (`window`'s size) into the read-back buffer.
    pub(super) fn copy_to_readback(&self, encoder: &mut wgpu::CommandEncoder, window: PixelRect) {
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.target,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(window.height),
                },
            },
            wgpu::Extent3d {
                width: window.width,
                height: window.height,
                depth_or_array_layers: 1,
            },
        );
    }

    /// Waits for submission `index`, maps the read-back buffer and writes the grey levels of
    /// `window`, row-major and tightly packed, into `out`; `render_err` names the adapter in an
    /// error.
    pub(super) fn read(
        &self,
        device: &wgpu::Device,
        index: wgpu::SubmissionIndex,
        window: PixelRect,
        out: &mut Vec<u8>,
        render_err: impl Fn(String) -> CameraError,
    ) -> Result<(), CameraError> {
        let (tx, rx) = mpsc::channel();
        self.readback.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        // `timeout: None` is a wait without end, but the GL backend caps one wait at
        // i32::MAX ns (2.1 s): a software render slowed by a loaded machine is waited for
        // again, up to READBACK_WAIT
        let start = Instant::now();
        loop {
            match device.poll(wgpu::PollType::Wait {
                submission_index: Some(index.clone()),
                timeout: None,
            }) {
                Ok(_) => break,
                Err(wgpu::PollError::Timeout) if start.elapsed() < READBACK_WAIT => continue,
                Err(e) => {
                    return Err(render_err(format!(
                        "{e} (waited {:.1} s)",
                        start.elapsed().as_secs_f64()
                    )))
                }
            }
        }
        match rx.try_recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => return Err(render_err(e.to_string())),
            Err(_) => return Err(render_err("frame readback did not complete".into())),
        }
        {
            let view = self
                .readback
                .get_mapped_range(..)
                .map_err(|e| render_err(e.to_string()))?;
            let (w, h, row) = (
                window.width as usize,
                window.height as usize,
                self.padded_row as usize,
            );
            out.clear();
            out.reserve(w * h);
            for j in 0..h {
                out.extend_from_slice(&view[j * row..j * row + w]);
            }
        }
        self.readback.unmap();
        Ok(())
    }
}
