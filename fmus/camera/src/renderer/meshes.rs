//! The GPU meshes of the boxes, one per box size (the tessellation of `mesh.rs` depends on the
//! size only; the pose is the model-view uniform), made on first use and kept.

use std::collections::HashMap;

use wgpu::util::DeviceExt;

use crate::mesh::box_mesh;
use crate::scene::SceneBox;

/// One box size's vertex and index buffers and its faces (normal axis, outward sign, index
/// range), so that only the faces turned towards the camera are drawn.
pub(super) struct GpuMesh {
    pub vertices: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    pub faces: Vec<(usize, f64, std::ops::Range<u32>)>,
}

/// The meshes made so far, by the bits of the box size.
pub(super) struct MeshCache {
    max_cell_m: f64,
    meshes: HashMap<[u64; 3], GpuMesh>,
}

fn key(b: &SceneBox) -> [u64; 3] {
    [b.size.x.to_bits(), b.size.y.to_bits(), b.size.z.to_bits()]
}

impl MeshCache {
    /// An empty cache whose faces are tessellated into cells of at most `max_cell_m` [m].
    pub(super) fn new(max_cell_m: f64) -> Self {
        MeshCache {
            max_cell_m,
            meshes: HashMap::new(),
        }
    }

    /// Makes the meshes of `boxes` that are not made yet.
    pub(super) fn prepare(&mut self, device: &wgpu::Device, boxes: &[SceneBox]) {
        for b in boxes {
            if self.meshes.contains_key(&key(b)) {
                continue;
            }
            let mesh = box_mesh([b.size.x, b.size.y, b.size.z], self.max_cell_m);
            let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("box vertices"),
                contents: bytemuck::cast_slice(&mesh.vertices),
                usage: wgpu::BufferUsages::VERTEX,
            });
            let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("box indices"),
                contents: bytemuck::cast_slice(&mesh.indices),
                usage: wgpu::BufferUsages::INDEX,
            });
            self.meshes.insert(
                key(b),
                GpuMesh {
                    vertices,
                    indices,
                    faces: mesh.faces,
                },
            );
        }
    }

    /// The mesh of `b` (made by [`MeshCache::prepare`]).
    pub(super) fn get(&self, b: &SceneBox) -> &GpuMesh {
        &self.meshes[&key(b)]
    }
}
