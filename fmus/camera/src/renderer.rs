//! Headless wgpu renderer of the virtual camera (BENCHMARK.md, "The seed study's
//! virtual-realistic experimental substructure": black background, one point light, pinhole
//! camera with Brown-Conrady distortion, anti-aliased).
//!
//! Choices:
//! - Lens distortion is applied in the vertex shader to finely tessellated faces (see
//!   `mesh.rs` for the chord error bound): it costs no extra pass and no resampling blur, and
//!   it is exactly the model of `intrinsics.rs` at every vertex.
//! - Anti-aliasing: the surface patterns are band-limited (speckle blurred below the camera's
//!   Nyquist frequency, sampled bilinearly; checkerboard tent-filtered over the pixel footprint), so what the trackers and
//!   the calibration look at does not alias; 4x MSAA (`msaa = 4`) also smooths the silhouette
//!   edges of the boxes, at 3-5x the cost on a software renderer, so it is off by default.
//! - Only the faces turned towards the camera are drawn.
//! - Monochrome 8-bit target (R8Unorm), read back each frame; only the render window (the
//!   whole sensor or a small window around the ROI) is drawn.
//! - Adapter: a real GPU when present (discrete > integrated > virtual > CPU), else Mesa's
//!   software renderers (GL llvmpipe preferred, Vulkan lavapipe otherwise).

use std::collections::HashMap;
use std::sync::{mpsc, Arc, Mutex};

use bytemuck::{Pod, Zeroable};
use nalgebra::{Isometry3, Matrix4};
use wgpu::util::DeviceExt;

use crate::camera::{Backend, CameraParams};
use crate::error::CameraError;
use crate::frame::PixelRect;
use crate::mesh::{box_mesh, face_visible, Vertex};
use crate::scene::{Material, SceneBox};
use crate::speckle::speckle_tile;

const TARGET_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;
const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;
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

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Object {
    model_view: [[f32; 4]; 4],
    material: [f32; 4],
    offset: [f32; 4],
}

struct GpuMesh {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    faces: Vec<(usize, f64, std::ops::Range<u32>)>,
}

/// GPU state of one camera.
pub(crate) struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    adapter: String,
    objects: wgpu::Buffer,
    object_capacity: usize,
    object_stride: usize,
    object_layout: wgpu::BindGroupLayout,
    object_group: wgpu::BindGroup,
    frame_group: wgpu::BindGroup,
    globals: Globals,
    globals_buf: wgpu::Buffer,
    pipelines: [wgpu::RenderPipeline; 3],
    msaa_view: Option<wgpu::TextureView>,
    target: wgpu::Texture,
    target_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    readback: wgpu::Buffer,
    padded_row: u32,
    window: PixelRect,
    max_cell_m: f64,
    meshes: HashMap<[u64; 3], GpuMesh>,
    staging: Vec<u8>,
    errors: Arc<Mutex<Option<String>>>,
}

fn rank(kind: wgpu::DeviceType) -> u8 {
    match kind {
        wgpu::DeviceType::DiscreteGpu => 4,
        wgpu::DeviceType::IntegratedGpu => 3,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Cpu => 1,
        wgpu::DeviceType::Other => 0,
    }
}

/// `auto`: the platform's own backends (Vulkan; Direct3D 12 on Windows, Metal on macOS) and GL,
/// or those `WGPU_BACKEND` names.
fn backends_of(b: Backend) -> wgpu::Backends {
    let native =
        (wgpu::Backends::PRIMARY | wgpu::Backends::GL) & wgpu::Instance::enabled_backend_features();
    match b {
        Backend::Auto => match std::env::var("WGPU_BACKEND") {
            Ok(_) => wgpu::Backends::from_env().unwrap_or(native),
            Err(_) => native,
        },
        Backend::Vulkan => wgpu::Backends::VULKAN,
        Backend::Gl => wgpu::Backends::GL,
    }
}

/// Mesa's Vulkan device-select layer asks the display server which GPU drives the screen and,
/// on a machine without one (no `XDG_RUNTIME_DIR`, `WAYLAND_DISPLAY` or `DISPLAY`: a headless
/// server, CI), prints "error: XDG_RUNTIME_DIR is invalid or not set" on every instance. There
/// is no screen to follow then, so the layer is switched off (`NODEVICE_SELECT=1`, read by the
/// layer when the Vulkan instance is created); the adapter choice below does not depend on it.
fn quiet_headless_vulkan() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let headless = ["XDG_RUNTIME_DIR", "WAYLAND_DISPLAY", "DISPLAY"]
            .iter()
            .all(|v| std::env::var_os(v).is_none());
        if headless && std::env::var_os("NODEVICE_SELECT").is_none() {
            std::env::set_var("NODEVICE_SELECT", "1");
        }
    });
}

/// Keeps one graphics instance of `backends` for the rest of the process, so that the EGL
/// display is never terminated under a live camera. wgpu-hal's GL instance counts the
/// references to the EGL display and terminates it with the last, but the count lives in
/// this library while the display is the process's: a host that loads the FMU's library twice
/// (fmpy extracts each instance's archive apart) has two counts, and freeing a camera-on plant
/// terminated the display the other copy's camera still drew with (that camera then failed,
/// and freeing it aborted in wgpu-hal: `BadDisplay` making its EGL context current). The kept
/// instance holds a reference in this copy's count; each camera still opens its own instance
/// (its own EGL context, so cameras on other threads do not share one).
fn keep_display(backends: wgpu::Backends) {
    static KEPT: Mutex<Vec<(wgpu::Backends, wgpu::Instance)>> = Mutex::new(Vec::new());
    let mut kept = KEPT.lock().unwrap_or_else(|e| e.into_inner());
    if !kept.iter().any(|(b, _)| *b == backends) {
        let i = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends,
            flags: wgpu::InstanceFlags::empty(),
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        kept.push((backends, i));
    }
}

impl Renderer {
    pub(crate) fn new(p: &CameraParams, window: PixelRect) -> Result<Self, CameraError> {
        let backends = backends_of(p.backend);
        quiet_headless_vulkan();
        keep_display(backends);
        let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
            backends,
            flags: wgpu::InstanceFlags::empty(),
            ..wgpu::InstanceDescriptor::new_without_display_handle()
        });
        let adapters = pollster::block_on(instance.enumerate_adapters(backends));
        // Highest device class first; on a GPU Vulkan first, on the CPU GL (llvmpipe drew a
        // 116 px window in 0.50 ms against lavapipe's 0.54 ms, best of 4, loaded 2-core machine).
        let adapter = adapters
            .into_iter()
            .max_by_key(|a| {
                let info = a.get_info();
                let preferred = if info.device_type == wgpu::DeviceType::Cpu {
                    wgpu::Backend::Gl
                } else {
                    wgpu::Backend::Vulkan
                };
                (rank(info.device_type), info.backend == preferred)
            })
            .ok_or_else(|| CameraError::NoAdapter {
                tried: format!("{backends:?}"),
                remedy: crate::error::NO_ADAPTER_REMEDY,
            })?;
        let info = adapter.get_info();
        let name = format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type);
        let samples = p.msaa;
        let features = adapter.get_texture_format_features(TARGET_FORMAT);
        if samples > 1
            && !(features.flags.sample_count_supported(samples)
                && features
                    .flags
                    .contains(wgpu::TextureFormatFeatureFlags::MULTISAMPLE_RESOLVE))
        {
            return Err(CameraError::Adapter {
                adapter: name,
                cause: format!("{samples}x multisampling of R8Unorm is not supported"),
                remedy: "set msaa = 1".into(),
            });
        }
        let limits = adapter.limits();
        if window.width > limits.max_texture_dimension_2d
            || window.height > limits.max_texture_dimension_2d
        {
            return Err(CameraError::Parameter {
                name: "width/height",
                cause: format!(
                    "render target {}x{} exceeds the adapter's maximum texture size {}",
                    window.width, window.height, limits.max_texture_dimension_2d
                ),
            });
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("marths camera"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(limits.clone()),
            ..Default::default()
        }))
        .map_err(|e| CameraError::Adapter {
            adapter: name.clone(),
            cause: e.to_string(),
            remedy: "update the graphics driver or Mesa (apt-get install -y mesa-vulkan-drivers libgl1-mesa-dri)"
                .into(),
        })?;
        let errors: Arc<Mutex<Option<String>>> = Arc::default();
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut slot) = sink.lock() {
                slot.get_or_insert_with(|| e.to_string());
            }
        }));

        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("camera shader"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shader.wgsl").into()),
        });

        // Frame-wide uniforms and the speckle texture.
        let globals = globals_of(p, window);
        let globals_buf = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("globals"),
            contents: bytemuck::bytes_of(&globals),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        // RGBA8 (grey in every channel): the format every backend filters on its common path
        // (on llvmpipe it measured faster than R8, noisily, on a loaded machine).
        let tile = p.speckle.tile_texels;
        let texels: Vec<u8> = speckle_tile(&p.speckle)
            .iter()
            .flat_map(|&v| [v, v, v, 255])
            .collect();
        let speckle = device.create_texture_with_data(
            &queue,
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
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("speckle sampler"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Nearest,
            ..Default::default()
        });
        let frame_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
        });
        let speckle_view = speckle.create_view(&Default::default());
        let frame_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("frame group"),
            layout: &frame_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: globals_buf.as_entire_binding(),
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
        let object_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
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
        let object_stride = std::mem::size_of::<Object>().div_ceil(align) * align;
        let object_capacity = 16;
        let (objects, object_group) =
            object_buffer(&device, &object_layout, object_stride, object_capacity);

        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("camera layout"),
            bind_group_layouts: &[Some(&frame_layout), Some(&object_layout)],
            immediate_size: 0,
        });
        let attributes =
            wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32];
        let pipeline = |entry: &str| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(entry),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &shader,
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
                    module: &shader,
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
        };
        let pipelines = [
            pipeline("fs_plain"),
            pipeline("fs_speckle"),
            pipeline("fs_checker"),
        ];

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
        let renderer = Self {
            device,
            queue,
            adapter: name,
            objects,
            object_capacity,
            object_stride,
            object_layout,
            object_group,
            frame_group,
            globals,
            globals_buf,
            pipelines,
            msaa_view,
            target,
            target_view,
            depth_view,
            readback,
            padded_row,
            window,
            max_cell_m: p.max_cell_m,
            meshes: HashMap::new(),
            staging: Vec::new(),
            errors,
        };
        renderer.check_errors()?;
        Ok(renderer)
    }

    /// Moves the render window's origin to full-image pixel (x, y); its size stays (the
    /// caller checks that it lies inside the sensor).
    pub(crate) fn move_window(&mut self, x: u32, y: u32) {
        self.window.x = x;
        self.window.y = y;
        self.globals.window[0] = x as f32;
        self.globals.window[1] = y as f32;
        self.queue
            .write_buffer(&self.globals_buf, 0, bytemuck::bytes_of(&self.globals));
    }

    /// Adapter name, backend and device type.
    pub(crate) fn adapter(&self) -> &str {
        &self.adapter
    }

    fn check_errors(&self) -> Result<(), CameraError> {
        let taken = self.errors.lock().ok().and_then(|mut e| e.take());
        match taken {
            Some(cause) => Err(CameraError::Render {
                adapter: self.adapter.clone(),
                cause,
            }),
            None => Ok(()),
        }
    }

    /// Draws `boxes` seen from `camera_from_world` and writes the grey levels, row-major and
    /// tightly packed, into `out`.
    pub(crate) fn render(
        &mut self,
        camera_from_world: &Isometry3<f64>,
        boxes: &[SceneBox],
        out: &mut Vec<u8>,
    ) -> Result<(), CameraError> {
        if boxes.len() > self.object_capacity {
            self.object_capacity = boxes.len().next_power_of_two();
            let (buf, group) = object_buffer(
                &self.device,
                &self.object_layout,
                self.object_stride,
                self.object_capacity,
            );
            self.objects = buf;
            self.object_group = group;
        }
        self.staging.clear();
        self.staging
            .resize(self.object_stride * boxes.len().max(1), 0);
        for (k, b) in boxes.iter().enumerate() {
            let key = [b.size.x.to_bits(), b.size.y.to_bits(), b.size.z.to_bits()];
            if !self.meshes.contains_key(&key) {
                let mesh = box_mesh([b.size.x, b.size.y, b.size.z], self.max_cell_m);
                let vertices = self
                    .device
                    .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("box vertices"),
                        contents: bytemuck::cast_slice(&mesh.vertices),
                        usage: wgpu::BufferUsages::VERTEX,
                    });
                let indices = self
                    .device
                    .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("box indices"),
                        contents: bytemuck::cast_slice(&mesh.indices),
                        usage: wgpu::BufferUsages::INDEX,
                    });
                self.meshes.insert(
                    key,
                    GpuMesh {
                        vertices,
                        indices,
                        faces: mesh.faces,
                    },
                );
            }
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
            let obj = Object {
                model_view,
                material,
                offset,
            };
            let at = k * self.object_stride;
            self.staging[at..at + std::mem::size_of::<Object>()]
                .copy_from_slice(bytemuck::bytes_of(&obj));
        }
        self.queue.write_buffer(&self.objects, 0, &self.staging);

        let mut encoder = self.device.create_command_encoder(&Default::default());
        {
            let (view, resolve) = match &self.msaa_view {
                Some(m) => (m, Some(&self.target_view)),
                None => (&self.target_view, None),
            };
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("camera pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    depth_slice: None,
                    resolve_target: resolve,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.frame_group, &[]);
            let eye_world = camera_from_world.inverse() * nalgebra::Point3::origin();
            for (k, b) in boxes.iter().enumerate() {
                let key = [b.size.x.to_bits(), b.size.y.to_bits(), b.size.z.to_bits()];
                let mesh = &self.meshes[&key];
                let pipeline = match b.material {
                    Material::Plain { .. } => 0,
                    Material::Speckle { .. } => 1,
                    Material::Checkerboard { .. } => 2,
                };
                pass.set_pipeline(&self.pipelines[pipeline]);
                pass.set_bind_group(1, &self.object_group, &[(k * self.object_stride) as u32]);
                pass.set_vertex_buffer(0, mesh.vertices.slice(..));
                pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
                // Only the faces turned towards the camera (at most three of six).
                let eye = b.pose.inverse() * eye_world;
                let half = [b.size.x / 2.0, b.size.y / 2.0, b.size.z / 2.0];
                for (axis, sign, range) in &mesh.faces {
                    if face_visible(half, *axis, *sign, [eye.x, eye.y, eye.z]) {
                        pass.draw_indexed(range.clone(), 0, 0..1);
                    }
                }
            }
        }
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
                    rows_per_image: Some(self.window.height),
                },
            },
            wgpu::Extent3d {
                width: self.window.width,
                height: self.window.height,
                depth_or_array_layers: 1,
            },
        );
        let index = self.queue.submit(Some(encoder.finish()));
        let (tx, rx) = mpsc::channel();
        self.readback.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        let render_err = |cause: String| CameraError::Render {
            adapter: self.adapter.clone(),
            cause,
        };
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: Some(index),
                timeout: None,
            })
            .map_err(|e| render_err(e.to_string()))?;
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
                self.window.width as usize,
                self.window.height as usize,
                self.padded_row as usize,
            );
            out.clear();
            out.reserve(w * h);
            for j in 0..h {
                out.extend_from_slice(&view[j * row..j * row + w]);
            }
        }
        self.readback.unmap();
        self.check_errors()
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
