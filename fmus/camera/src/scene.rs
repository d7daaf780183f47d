//! What the virtual camera sees: boxes (columns, beam, coupler, validation block, calibration
//! board) at rigid poses, each with a material (docs/MODEL.md "Camera and calibration": black
//! background, a patterned coupler face).
//!
//! World frame: X horizontal (the node's displacement, positive to the right on the image),
//! Y up, Z out of the frame's plane towards the camera. A box is centred on its pose's origin
//! with full extents `size` along its local axes; its local +Z face is the one that carries
//! the speckle or checkerboard pattern (the face turned towards the camera).

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// Surface of a box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Material {
    /// Uniform grey of reflectance `albedo` (0..1) on every face.
    Plain {
        /// Reflectance, 0 (black) to 1 (white).
        albedo: f32,
    },
    /// Band-limited random speckle (as painted on a specimen) on the +Z face, reflectance
    /// between `dark` and `bright`; the other faces are plain `dark`-`bright` mid grey.
    /// `offset` [m] shifts the pattern so that different boxes show different speckle.
    Speckle {
        /// Reflectance of the darkest speckle.
        dark: f32,
        /// Reflectance of the brightest speckle.
        bright: f32,
        /// Pattern shift on the face [m].
        offset: [f32; 2],
    },
    /// Checkerboard of `squares` x `squares` squares of side `square_m` [m] centred on the +Z
    /// face (the square at the face's -X,-Y corner is bright); the rest of the face is a
    /// bright margin. Edges are filtered by a tent of half-width one pixel (anti-aliased).
    Checkerboard {
        /// Side of one square [m].
        square_m: f32,
        /// Number of squares along each side.
        squares: u32,
    },
}

/// One box of the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneBox {
    /// Full extents along the box's local x, y, z [m].
    pub size: Vector3<f64>,
    /// World from box: where the box centre is and how it is turned.
    pub pose: Isometry3<f64>,
    /// Its surface.
    pub material: Material,
}

impl SceneBox {
    /// A box at `centre`, turned by `angle_z` [rad] counterclockwise about the world Z axis.
    pub fn planar(
        size: Vector3<f64>,
        centre: Point3<f64>,
        angle_z: f64,
        material: Material,
    ) -> Self {
        Self {
            size,
            pose: Isometry3::from_parts(
                Translation3::from(centre.coords),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle_z),
            ),
            material,
        }
    }

    /// Checks sizes, pose and material for values the renderer cannot draw.
    pub fn validate(&self) -> Result<(), String> {
        if self.size.iter().any(|s| !s.is_finite() || *s <= 0.0) {
            return Err(format!(
                "box size must be positive and finite, got {:?}",
                self.size
            ));
        }
        let p = self.pose.translation.vector;
        let q = self.pose.rotation.coords;
        if p.iter().chain(q.iter()).any(|v| !v.is_finite()) {
            return Err(format!("box pose is not finite: {:?}", self.pose));
        }
        match self.material {
            Material::Plain { albedo } if !(0.0..=1.0).contains(&albedo) => {
                Err(format!("albedo must lie in 0..1, got {albedo}"))
            }
            Material::Speckle { dark, bright, offset }
                if !(0.0..=1.0).contains(&dark)
                    || !(0.0..=1.0).contains(&bright)
                    || offset.iter().any(|o| !o.is_finite()) =>
            {
                Err(format!(
                    "speckle reflectances must lie in 0..1 and the offset be finite, got dark {dark}, bright {bright}, offset {offset:?}"
                ))
            }
            Material::Checkerboard { square_m, squares }
                if !(square_m.is_finite() && square_m > 0.0) || squares == 0 =>
            {
                Err(format!(
                    "checkerboard needs a positive square size and at least one square, got {square_m} m x {squares}"
                ))
            }
            _ => Ok(()),
        }
    }
}
