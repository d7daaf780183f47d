//! What every draw of a frame shares (bind group 0): the camera's uniforms (lens, window,
//! light, shading) and the speckle tile with its sampler.
//!
//! The uniforms carry the intrinsics `fx, fy, cx, cy, k1, k2, k3, p1, p2` (the vertex shader
//! projects with the model of `intrinsics.rs`), the near and far planes, the window's origin
//! and size in full-image pixels, the light's position in camera coordinates with the squared
//! distance at which it gives full intensity, the ambient level and the speckle's tiles per
//! metre. The tile is repeated (wrapping) and sampled bilinearly, without mip levels.

use bytemuck::{Pod, Zeroable};
use wgpu::util::DeviceExt;

use crate::camera_params::CameraParams;
use crate::frame::PixelRect;
use crate::speckle::speckle_tile;

const NEAR_M: f32 = 0.01;
const FAR_M: f32 = 20.0;

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Globals {
    focal: [f32; 4],
    radial: [f32; 4],
    tangential: [f32; 4],
    window: [f32; 4],
    light: [f32; 4],
    shading: [f32; 4],
}

/// The frame-wide uniforms, their buffer and bind group, and its layout (for the pipelines).
pub(super) struct FrameBindings {
    globals: Globals,
    buffer: wgpu::Buffer,
    pub layout: wgpu::BindGroupLayout,
    pub group: wgpu::BindGroup,
}

impl FrameBindings {
    pub(super) fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        p: &CameraParams,
        window: PixelRect,
    ) -> Self {
        let globals = globals_of(p, window);
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("globals"),
            contents: bytemuck::bytes_of(&globals),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let speckle_view = speckle_texture(device, queue, p).create_view(&Default::default());
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("speckle sampler"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Nearest,
            ..Default::default()
        });
        let layout = frame_layout(device);
        let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame group"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: buffer.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&speckle_view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&sampler),
                },
            ],
        });
        FrameBindings {
            globals,
            buffer,
            layout,
            group,
        }
    }

    /// Moves the window's origin to full-image pixel (x, y) in the uniforms.
    pub(super) fn move_window(&mut self, queue: &wgpu::Queue, x: u32, y: u32) {
        self.globals.window[0] = x as f32;
        self.globals.window[1] = y as f32;
        queue.write_buffer(&self.buffer, 0, bytemuck::bytes_of(&self.globals));
    }

    /// Sets the window's origin and size in the uniforms.
    pub(super) fn set_window(&mut self, queue: &wgpu::Queue, window: PixelRect) {
        self.globals.window[2] = window.width as f32;
        self.globals.window[3] = window.height as f32;
        self.move_window(queue, window.x, window.y);
    }
}

/// The speckle tile as a texture. RGBA8 (grey in every channel): the format every backend
/// filters on its common path (on llvmpipe it measured faster than R8, noisily, on a loaded
/// machine).
fn speckle_texture(device: &wgpu::Device, queue: &wgpu::Queue, p: &CameraParams) -> wgpu::Texture {
    let tile = p.speckle.tile_texels;
    let texels: Vec<u8> = speckle_tile(&p.speckle)
        .iter()
        .flat_map(|&v| [v, v, v, 255])
        .collect();
    device.create_texture_with_data(
        queue,
        &wgpu::TextureDescriptor {
            label: Some("speckle"),
            size: wgpu::Extent3d {
                width: tile,
                height: tile,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &texels,
    )
}

/// Bind group 0: the uniforms (binding 0), the speckle texture (1) and its sampler (2).
fn frame_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("frame layout"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 1,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: true },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            },
            wgpu::BindGroupLayoutEntry {
                binding: 2,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                count: None,
            },
        ],
    })
}

fn globals_of(p: &CameraParams, window: PixelRect) -> Globals {
    let k = &p.intrinsics;
    let light_cam = p.camera_from_world * p.light_position;
    let target_cam = p.camera_from_world * p.light_reference;
    let ref_d2 = (light_cam - target_cam).norm_squared();
    Globals {
        focal: [k.fx as f32, k.fy as f32, k.cx as f32, k.cy as f32],
        radial: [k.k1 as f32, k.k2 as f32, k.k3 as f32, k.p1 as f32],
        tangential: [k.p2 as f32, NEAR_M, FAR_M, 0.0],
        window: [
            window.x as f32,
            window.y as f32,
            window.width as f32,
            window.height as f32,
        ],
        light: [
            light_cam.x as f32,
            light_cam.y as f32,
            light_cam.z as f32,
            ref_d2 as f32,
        ],
        shading: [
            p.ambient as f32,
            (1.0 / (p.speckle.texel_m * p.speckle.tile_texels as f64)) as f32,
            0.0,
            0.0,
        ],
    }
}
