//! The render pass of one frame: clear to black (depth to 1), then each box with its
//! material's pipeline, its uniforms' slot and its mesh, drawing only the faces turned towards
//! the camera (at most three of six, `mesh::face_visible` on the eye in the box's frame). With
//! `msaa > 1` the pass draws into the multisampled target and resolves into the colour target.

use nalgebra::{Isometry3, Point3};

use crate::mesh::face_visible;
use crate::scene::SceneBox;

use super::Renderer;

impl Renderer {
    /// Records the pass that draws `boxes` seen from `camera_from_world` (module doc); their
    /// uniforms and meshes are ready.
    pub(super) fn encode_pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        camera_from_world: &Isometry3<f64>,
        boxes: &[SceneBox],
    ) {
        let t = &self.targets;
        let (view, resolve) = match &t.msaa_view {
            Some(m) => (m, Some(&t.target_view)),
            None => (&t.target_view, None),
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
                view: &t.depth_view,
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
        pass.set_bind_group(0, &self.frame.group, &[]);
        let eye_world = camera_from_world.inverse() * Point3::origin();
        for (k, b) in boxes.iter().enumerate() {
            let mesh = self.meshes.get(b);
            pass.set_pipeline(self.pipelines.of(&b.material));
            pass.set_bind_group(1, &self.objects.group, &[self.objects.offset(k)]);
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
}
