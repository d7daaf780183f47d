//! The per-box uniforms (bind group 1, at a dynamic offset per box): the model-view matrix
//! `camera_from_world * world_from_box` and the material's parameters (plain: albedo;
//! speckle: dark and bright levels and the pattern's offset; checkerboard: square side and
//! squares). One buffer holds a slot per box, each slot aligned to the device's uniform
//! offset alignment; it grows to the next power of two when a scene has more boxes.

use bytemuck::{Pod, Zeroable};
use nalgebra::{Isometry3, Matrix4};

use crate::scene::{Material, SceneBox};

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Object {
    model_view: [[f32; 4]; 4],
    material: [f32; 4],
    offset: [f32; 4],
}

/// The per-box uniform buffer, its bind group and layout, and the bytes staged for it.
pub(super) struct ObjectBuffer {
    buffer: wgpu::Buffer,
    capacity: usize,
    stride: usize,
    pub layout: wgpu::BindGroupLayout,
    pub group: wgpu::BindGroup,
    staging: Vec<u8>,
}

impl ObjectBuffer {
    pub(super) fn new(device: &wgpu::Device) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("object layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<Object>() as u64),
                },
                count: None,
            }],
        });
        let align = device.limits().min_uniform_buffer_offset_alignment as usize;
        let stride = std::mem::size_of::<Object>().div_ceil(align) * align;
        let capacity = 16;
        let (buffer, group) = object_buffer(device, &layout, stride, capacity);
        ObjectBuffer {
            buffer,
            capacity,
            stride,
            layout,
            group,
            staging: Vec::new(),
        }
    }

    /// The dynamic offset of box `k`'s slot.
    pub(super) fn offset(&self, k: usize) -> u32 {
        (k * self.stride) as u32
    }

    /// Writes the uniforms of `boxes` seen from `camera_from_world`, growing the buffer first
    /// when they do not fit.
    pub(super) fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        camera_from_world: &Isometry3<f64>,
        boxes: &[SceneBox],
    ) {
        if boxes.len() > self.capacity {
            self.capacity = boxes.len().next_power_of_two();
            let (buffer, group) = object_buffer(device, &self.layout, self.stride, self.capacity);
            self.buffer = buffer;
            self.group = group;
        }
        self.staging.clear();
        self.staging.resize(self.stride * boxes.len().max(1), 0);
        for (k, b) in boxes.iter().enumerate() {
            let obj = object_of(camera_from_world, b);
            let at = k * self.stride;
            self.staging[at..at + std::mem::size_of::<Object>()]
                .copy_from_slice(bytemuck::bytes_of(&obj));
        }
        queue.write_buffer(&self.buffer, 0, &self.staging);
    }
}

/// The uniforms of box `b` seen from `camera_from_world` (module doc).
fn object_of(camera_from_world: &Isometry3<f64>, b: &SceneBox) -> Object {
    let mv: Matrix4<f64> = (camera_from_world * b.pose).to_homogeneous();
    let mut model_view = [[0f32; 4]; 4];
    for (c, col) in model_view.iter_mut().enumerate() {
        for (r, v) in col.iter_mut().enumerate() {
            *v = mv[(r, c)] as f32;
        }
    }
    let (material, offset) = match b.material {
        Material::Plain { albedo } => ([albedo, 0.0, 0.0, 0.0], [0.0; 4]),
        Material::Speckle {
            dark,
            bright,
            offset,
        } => ([dark, bright, 0.0, 0.0], [offset[0], offset[1], 0.0, 0.0]),
        Material::Checkerboard { square_m, squares } => {
            ([square_m, squares as f32, 0.0, 0.0], [0.0; 4])
        }
    };
    Object {
        model_view,
        material,
        offset,
    }
}

fn object_buffer(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    stride: usize,
    capacity: usize,
) -> (wgpu::Buffer, wgpu::BindGroup) {
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("objects"),
        size: (stride * capacity) as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let group = device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("object group"),
        layout,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: &buffer,
                offset: 0,
                size: wgpu::BufferSize::new(std::mem::size_of::<Object>() as u64),
            }),
        }],
    });
    (buffer, group)
}
