//! A CPU render path of the camera's scene (issue 30: renders fast enough for the event
//! camera's adaptive sampling): each pixel of the window casts the ray of the seed's lens
//! (the pixel centre undistorted by `Intrinsics::undistort`, cached per window) into the boxes,
//! takes the nearest face, and shades it as `shader.wgsl` does: the speckle tile repeated and
//! sampled bilinearly at `(uv + offset) / tile` on the +Z face, the speckle's mid grey on the
//! other faces, plain albedo, Lambertian light with inverse-square falloff normalised at the
//! reference distance plus the ambient fraction, black background.
//!
//! It differs from the wgpu render only where the GPU approximates: the shading is evaluated
//! per pixel here and per vertex there (Gouraud, within 0.1 % over a 10 mm cell), the lens is
//! exact per pixel here and per vertex there (chord error below 0.003 px near the centre,
//! mesh.rs), the GPU samples the texture with fixed-point weights and rounds to 8 bits; the
//! test `tests/raycast.rs` bounds the difference pixel by pixel. Checkerboards are not drawn
//! (the calibration uses the wgpu camera).
//!
//! Output: linear intensity in 0..1 (f32, not quantised: what the event camera's log needs),
//! or 8-bit grey levels rounded as a unorm target is.

use nalgebra::{Point3, Vector3};

use crate::camera::CameraParams;
use crate::error::CameraError;
use crate::frame::PixelRect;
use crate::scene::{Material, SceneBox};
use crate::speckle::speckle_tile;

/// The CPU renderer of one camera window.
pub struct RayCaster {
    params: CameraParams,
    window: PixelRect,
    /// Undistorted ray directions (x_n, y_n, 1) of the window's pixel centres, camera frame.
    rays: Vec<[f64; 2]>,
    tile: Vec<f32>,
    tile_n: usize,
    /// Tiles per metre.
    per_m: f64,
}

impl RayCaster {
    /// A ray caster for `params` drawing `window` (None: `params.window` or the whole sensor).
    pub fn new(params: CameraParams, window: Option<PixelRect>) -> Result<Self, CameraError> {
        let full = PixelRect {
            x: 0,
            y: 0,
            width: params.width,
            height: params.height,
        };
        let window = window.or(params.window).unwrap_or(full);
        if window.width == 0 || window.height == 0 || !full.contains(&window) {
            return Err(CameraError::Parameter {
                name: "window",
                cause: format!(
                    "ray-cast window {window:?} must be non-empty and inside the {}x{} sensor",
                    params.width, params.height
                ),
            });
        }
        params
            .intrinsics
            .validate()
            .map_err(|cause| CameraError::Parameter {
                name: "intrinsics",
                cause,
            })?;
        let s = &params.speckle;
        if !s.tile_texels.is_power_of_two() || !(2..=4096).contains(&s.tile_texels) {
            return Err(CameraError::Parameter {
                name: "speckle.tile_texels",
                cause: format!("must be a power of two in 2..4096, got {}", s.tile_texels),
            });
        }
        let tile = speckle_tile(s).iter().map(|&b| b as f32 / 255.0).collect();
        let per_m = 1.0 / (s.texel_m * s.tile_texels as f64);
        let mut caster = Self {
            tile_n: s.tile_texels as usize,
            params,
            window,
            rays: Vec::new(),
            tile,
            per_m,
        };
        caster.cache_rays();
        Ok(caster)
    }

    fn cache_rays(&mut self) {
        let k = self.params.intrinsics;
        let w = self.window;
        self.rays.clear();
        for j in 0..w.height {
            for i in 0..w.width {
                let n = k.undistort(nalgebra::Point2::new((w.x + i) as f64, (w.y + j) as f64));
                self.rays.push([n.x, n.y]);
            }
        }
    }

    /// The window it draws.
    pub fn window(&self) -> PixelRect {
        self.window
    }

    /// Linear intensity (0..1) of every window pixel, row-major, into `out`.
    pub fn render(&self, boxes: &[SceneBox], out: &mut Vec<f32>) -> Result<(), CameraError> {
        self.cast(boxes, out, None)
    }

    /// As [`RayCaster::render`], and which face each pixel sees into `hits`: `8 k + 2 axis +
    /// (sign > 0)` for the face of normal axis `axis` (0..3) and outward `sign` of box `k`;
    /// -1: the background.
    pub fn render_with_hits(
        &self,
        boxes: &[SceneBox],
        out: &mut Vec<f32>,
        hits: &mut Vec<i32>,
    ) -> Result<(), CameraError> {
        hits.clear();
        self.cast(boxes, out, Some(hits))
    }

    fn cast(
        &self,
        boxes: &[SceneBox],
        out: &mut Vec<f32>,
        mut hits: Option<&mut Vec<i32>>,
    ) -> Result<(), CameraError> {
        for (index, b) in boxes.iter().enumerate() {
            b.validate()
                .map_err(|cause| CameraError::Scene { index, cause })?;
            if matches!(b.material, Material::Checkerboard { .. }) {
                return Err(CameraError::Scene {
                    index,
                    cause: "the CPU ray caster draws plain and speckle boxes only; render \
                            checkerboards with the wgpu camera (Camera::render)"
                        .into(),
                });
            }
        }
        let p = &self.params;
        let light = p.camera_from_world * p.light_position;
        let ref_d2 = (light - p.camera_from_world * p.light_reference).norm_squared();
        let prepared: Vec<Prepared> = boxes
            .iter()
            .map(|b| {
                let box_from_camera = (p.camera_from_world * b.pose).inverse();
                let eye = box_from_camera * Point3::origin();
                let r = box_from_camera.rotation.to_rotation_matrix().into_inner();
                Prepared {
                    r,
                    eye: eye.coords,
                    half: [b.size.x / 2.0, b.size.y / 2.0, b.size.z / 2.0],
                    material: b.material,
                }
            })
            .collect();
        out.clear();
        out.reserve(self.rays.len());
        for ray in &self.rays {
            let d_cam = Vector3::new(ray[0], ray[1], 1.0);
            let mut best: Option<(f64, usize, usize, f64)> = None; // (s, box, axis, sign)
            for (k, b) in prepared.iter().enumerate() {
                let d = b.r * d_cam;
                if let Some((s, axis, sign)) = slab_entry(&b.eye, &d, &b.half) {
                    // Depth along the optical axis: the ray parameter s is the camera z.
                    if (NEAR_M..FAR_M).contains(&s) && best.is_none_or(|b| s < b.0) {
                        best = Some((s, k, axis, sign));
                    }
                }
            }
            let value = match best {
                None => 0.0,
                Some((s, k, axis, sign)) => {
                    let b = &prepared[k];
                    let hit_box = b.eye + (b.r * d_cam) * s;
                    // the face normal in the camera frame: row `axis` of R (R^T e_axis)
                    let normal_cam =
                        Vector3::new(b.r[(axis, 0)], b.r[(axis, 1)], b.r[(axis, 2)]) * sign;
                    let albedo = self.albedo(&b.material, axis, sign, &hit_box);
                    let to_light = light.coords - d_cam * s;
                    let d2 = to_light.norm_squared();
                    let diffuse = (normal_cam.dot(&to_light) / d2.sqrt()).max(0.0) * ref_d2 / d2;
                    let shade = p.ambient + (1.0 - p.ambient) * diffuse;
                    (albedo * shade).clamp(0.0, 1.0)
                }
            };
            if let Some(h) = hits.as_deref_mut() {
                h.push(best.map_or(-1, |b| (8 * b.1 + 2 * b.2 + (b.3 > 0.0) as usize) as i32));
            }
            out.push(value as f32);
        }
        Ok(())
    }

    /// 8-bit grey levels as an R8Unorm target stores them (round to nearest).
    pub fn render_u8(&self, boxes: &[SceneBox], out: &mut Vec<u8>) -> Result<(), CameraError> {
        let mut linear = Vec::new();
        self.render(boxes, &mut linear)?;
        out.clear();
        out.extend(linear.iter().map(|&v| (v * 255.0).round() as u8));
        Ok(())
    }

    fn albedo(&self, material: &Material, axis: usize, sign: f64, hit: &Vector3<f64>) -> f64 {
        match *material {
            Material::Plain { albedo } => albedo as f64,
            Material::Speckle {
                dark,
                bright,
                offset,
            } => {
                let (dark, bright) = (dark as f64, bright as f64);
                if axis == 2 && sign > 0.0 {
                    // uv: the vertex's local x, y as f32 (mesh.rs), then + offset, x tiles/m
                    let u = (hit.x + offset[0] as f64) * self.per_m;
                    let v = (hit.y + offset[1] as f64) * self.per_m;
                    let t = self.bilinear(u, v);
                    dark + (bright - dark) * t
                } else {
                    0.5 * (dark + bright)
                }
            }
            Material::Checkerboard { .. } => unreachable!("refused in render"),
        }
    }

    /// The tile at texture coordinates (u, v) (1 = one tile), repeated, bilinear between texel
    /// centres ((i + 0.5) / N).
    fn bilinear(&self, u: f64, v: f64) -> f64 {
        let n = self.tile_n;
        let (su, sv) = (u * n as f64 - 0.5, v * n as f64 - 0.5);
        let (fu, fv) = (floor(su), floor(sv));
        let (au, av) = (su - fu, sv - fv);
        let wrap = |k: f64| (k as i64 & (n as i64 - 1)) as usize; // n is a power of two
        let (i0, j0) = (wrap(fu), wrap(fv));
        let (i1, j1) = ((i0 + 1) & (n - 1), (j0 + 1) & (n - 1));
        let t = |i: usize, j: usize| self.tile[j * n + i] as f64;
        let top = t(i0, j0) * (1.0 - au) + t(i1, j0) * au;
        let bottom = t(i0, j1) * (1.0 - au) + t(i1, j1) * au;
        top * (1.0 - av) + bottom * av
    }
}

/// A box as the caster needs it: box-from-camera rotation, the eye in the box frame.
struct Prepared {
    r: nalgebra::Matrix3<f64>,
    eye: Vector3<f64>,
    half: [f64; 3],
    material: Material,
}

/// The renderer's near and far planes [m] (frame_bindings.rs).
const NEAR_M: f64 = 0.01;
const FAR_M: f64 = 20.0;

/// Entry of the ray `eye + s d` (s > 0) into the box of half extents `half` centred at the
/// origin: (s, axis of the entry face, its outward sign), or None if it misses or starts
/// inside.
fn slab_entry(eye: &Vector3<f64>, d: &Vector3<f64>, half: &[f64; 3]) -> Option<(f64, usize, f64)> {
    let mut enter = f64::NEG_INFINITY;
    let mut exit = f64::INFINITY;
    let mut face = (0, 0.0);
    for a in 0..3 {
        if d[a].abs() < 1e-300 {
            if eye[a].abs() > half[a] {
                return None;
            }
            continue;
        }
        let inv = 1.0 / d[a];
        let (s1, s2) = ((-half[a] - eye[a]) * inv, (half[a] - eye[a]) * inv);
        let (near, far, sign) = if s1 < s2 {
            (s1, s2, -1.0)
        } else {
            (s2, s1, 1.0)
        };
        if near > enter {
            enter = near;
            face = (a, sign);
        }
        exit = exit.min(far);
    }
    (enter <= exit && enter > 0.0).then_some((enter, face.0, face.1))
}

/// `x.floor()` for |x| < 2^63 (texture coordinates) without the call of `floor` that the
/// baseline x86-64 target makes (no SSE4.1 rounding): the conversion truncates towards 0, one
/// less where that rounded a negative value up.
fn floor(x: f64) -> f64 {
    let t = x as i64 as f64;
    if t > x {
        t - 1.0
    } else {
        t
    }
}
