//! Triangle mesh of a box, each face tessellated into a grid of cells no larger than
//! `max_cell` [m].
//!
//! The lens distortion is applied per vertex (see `shader.wgsl`), so a straight triangle edge
//! stands for a slightly curved image line. The chord of a curve of second derivative D'' over
//! a segment of h pixels deviates by h^2 D'' / 8; for the seed's lens D'' < 1.5e-4 / px at the
//! corner of a 640x480 image and < 3e-5 / px within 200 px of the centre, so 10 mm cells
//! (about 25 px at 375 mm) keep the error below 0.012 px at the corner and 0.003 px near the
//! centre, where the tracked coupler is.

use bytemuck::{Pod, Zeroable};

/// One vertex as the vertex shader reads it (36 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct Vertex {
    /// Position in the box frame [m].
    pub position: [f32; 3],
    /// Outward face normal in the box frame.
    pub normal: [f32; 3],
    /// Face coordinates [m] (the +Z face: local x, y), used by the patterns.
    pub uv: [f32; 2],
    /// 1 on the +Z (patterned) face, 0 elsewhere.
    pub patterned: f32,
}

/// Vertices and triangle indices of one box.
pub struct BoxMesh {
    /// Vertices of all faces.
    pub vertices: Vec<Vertex>,
    /// Triangle list indices into `vertices`.
    pub indices: Vec<u32>,
    /// Per face: (normal axis, outward sign, range of `indices`), so that a renderer can skip
    /// the faces turned away from the camera.
    pub faces: Vec<(usize, f64, std::ops::Range<u32>)>,
}

/// True when a face of a box of half extents `half`, normal `axis` and outward `sign`, is
/// turned towards an eye at `eye` (box coordinates).
pub fn face_visible(half: [f64; 3], axis: usize, sign: f64, eye: [f64; 3]) -> bool {
    sign * eye[axis] > half[axis]
}

/// Builds the tessellated mesh of a box of full extents `size` [m].
pub fn box_mesh(size: [f64; 3], max_cell: f64) -> BoxMesh {
    let h = [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0];
    let mut mesh = BoxMesh {
        vertices: Vec::new(),
        indices: Vec::new(),
        faces: Vec::new(),
    };
    // (normal axis, sign, u axis, v axis), u x v = sign * normal, so triangles wind
    // counterclockwise seen from outside.
    let faces: [(usize, f64, usize, usize); 6] = [
        (2, 1.0, 0, 1),
        (2, -1.0, 1, 0),
        (0, 1.0, 1, 2),
        (0, -1.0, 2, 1),
        (1, 1.0, 2, 0),
        (1, -1.0, 0, 2),
    ];
    for (n_axis, sign, u_axis, v_axis) in faces {
        let nu = ((size[u_axis] / max_cell).ceil() as usize).max(1);
        let nv = ((size[v_axis] / max_cell).ceil() as usize).max(1);
        let base = mesh.vertices.len() as u32;
        let mut normal = [0.0f32; 3];
        normal[n_axis] = sign as f32;
        let patterned = if n_axis == 2 && sign > 0.0 { 1.0 } else { 0.0 };
        for j in 0..=nv {
            for i in 0..=nu {
                let u = -h[u_axis] + size[u_axis] * i as f64 / nu as f64;
                let v = -h[v_axis] + size[v_axis] * j as f64 / nv as f64;
                let mut p = [0.0f32; 3];
                p[n_axis] = (sign * h[n_axis]) as f32;
                p[u_axis] = u as f32;
                p[v_axis] = v as f32;
                mesh.vertices.push(Vertex {
                    position: p,
                    normal,
                    uv: [p[0], p[1]],
                    patterned,
                });
            }
        }
        let row = nu as u32 + 1;
        let first = mesh.indices.len() as u32;
        for j in 0..nv as u32 {
            for i in 0..nu as u32 {
                let a = base + j * row + i;
                let (b, c, d) = (a + 1, a + row + 1, a + row);
                mesh.indices.extend_from_slice(&[a, b, c, a, c, d]);
            }
        }
        mesh.faces
            .push((n_axis, sign, first..mesh.indices.len() as u32));
    }
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faces_wind_outwards_and_cells_respect_the_size() {
        let m = box_mesh([0.1, 0.05, 0.02], 0.006);
        for t in m.indices.chunks(3) {
            let p = |k: u32| {
                let v = m.vertices[k as usize].position;
                nalgebra::Vector3::new(v[0] as f64, v[1] as f64, v[2] as f64)
            };
            let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
            let n = (b - a).cross(&(c - a));
            let nn = m.vertices[t[0] as usize].normal;
            let dot = n.dot(&nalgebra::Vector3::new(
                nn[0] as f64,
                nn[1] as f64,
                nn[2] as f64,
            ));
            assert!(dot > 0.0, "triangle winds inwards");
            // Every edge is a cell side or a cell diagonal.
            let longest = (b - a).norm().max((c - b).norm()).max((a - c).norm());
            assert!(longest <= 0.006 * 2f64.sqrt() + 1e-6, "edge {longest}");
        }
        // +Z face: 17 x 9 cells
        let patterned = m.vertices.iter().filter(|v| v.patterned > 0.5).count();
        assert_eq!(patterned, 18 * 10);
    }
}
