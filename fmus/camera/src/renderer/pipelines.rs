//! The shader (`shader.wgsl`: the lens in the vertex stage, one fragment entry per material)
//! and the three render pipelines, one per material: triangle lists, no culling (the visible
//! faces are chosen per box, pass.rs), depth test `less` with depth writes, `msaa` samples,
//! one R8Unorm colour target without blending.

use crate::mesh::Vertex;
use crate::scene::Material;

use super::targets::{DEPTH_FORMAT, TARGET_FORMAT};

/// The pipelines of [`Material::Plain`], [`Material::Speckle`] and [`Material::Checkerboard`].
pub(super) struct Pipelines([wgpu::RenderPipeline; 3]);

impl Pipelines {
    pub(super) fn new(
        device: &wgpu::Device,
        frame_layout: &wgpu::BindGroupLayout,
        object_layout: &wgpu::BindGroupLayout,
        samples: u32,
    ) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("camera shader"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../shader.wgsl").into()),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("camera layout"),
            bind_group_layouts: &[Some(frame_layout), Some(object_layout)],
            immediate_size: 0,
        });
        let pipeline = |entry| pipeline(device, &shader, &layout, entry, samples);
        Pipelines([
            pipeline("fs_plain"),
            pipeline("fs_speckle"),
            pipeline("fs_checker"),
        ])
    }

    /// The pipeline that draws `material`.
    pub(super) fn of(&self, material: &Material) -> &wgpu::RenderPipeline {
        let index = match material {
            Material::Plain { .. } => 0,
            Material::Speckle { .. } => 1,
            Material::Checkerboard { .. } => 2,
        };
        &self.0[index]
    }
}

/// The pipeline of fragment entry point `entry` (module doc).
fn pipeline(
    device: &wgpu::Device,
    shader: &wgpu::ShaderModule,
    layout: &wgpu::PipelineLayout,
    entry: &str,
    samples: u32,
) -> wgpu::RenderPipeline {
    let attributes =
        wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32];
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(entry),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &attributes,
            })],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: samples,
            mask: !0,
            alpha_to_coverage_enabled: false,
        },
        fragment: Some(wgpu::FragmentState {
            module: shader,
            entry_point: Some(entry),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: TARGET_FORMAT,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}
