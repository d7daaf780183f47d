//! Virtual camera, virtual calibration and Lucas-Kanade trackers of the v-maRTHS plant
//! (docs/MODEL.md "Camera and calibration" and "Tracker").
//!
//! - [`Camera`]: headless wgpu renderer of boxes (columns, beam, coupler, blocks) with the
//!   seed's pinhole + Brown-Conrady lens, one point light, black background, 4x MSAA.
//! - [`calibration`]: checkerboard pictures, corner detection and Zhang's method.
//! - [`Tracker`]: the seed's frame-to-frame Lucas-Kanade (`seed-lk`) and the drift-free
//!   inverse-compositional rigid tracker (`improved`), both giving the node's horizontal
//!   displacement [m] and rotation [rad] through the calibration.
//! - [`RoiLayout`] and [`NodeTracker`]: the ROI on the sensor, the window drawn around its
//!   predicted place and the node's motion from the tracked face point, shared by the plant's
//!   built-in tracker and the tracker FMU; [`gray_frame`]: a frame as the bytes of the FMI 3.0
//!   Binary `image` between them.
//!
//! What the plant FMU does each camera frame:
//!
//! ```no_run
//! use marths_camera::{Calibration, Camera, CameraParams, Material, PixelRect, SceneBox, Tracker, TrackerMode};
//! use nalgebra::{Point3, Vector3};
//!
//! # fn main() -> Result<(), marths_camera::CameraError> {
//! let coupler_face = Point3::new(0.0, 0.0, 0.0); // world point the camera looks at, 375 mm away
//! let mut params = CameraParams::seed(640, 480, coupler_face);
//! let roi = PixelRect::centred(319.5, 239.5, 96, 96);
//! params.window = Some(PixelRect::centred(319.5, 239.5, 160, 160)); // ROI + motion margin
//! let calibration = Calibration { intrinsics: params.intrinsics, distance_m: 0.375 };
//! let mut camera = Camera::new(params)?; // clear error (with the apt packages) if no adapter
//! let mut tracker = Tracker::new(TrackerMode::Improved, roi, calibration)?;
//! for step in 0..1024 {
//!     let x = 0.01 * (step as f64 / 1024.0 * std::f64::consts::TAU).sin();
//!     let coupler = SceneBox::planar(Vector3::new(0.3, 0.15, 0.05), Point3::new(x, 0.0, -0.025), 0.0,
//!         Material::Speckle { dark: 0.1, bright: 0.95, offset: [0.0, 0.0] });
//!     let frame = camera.render(&[coupler])?;
//!     let m = tracker.track(frame)?; // the first frame is the reference
//!     let (_x_camera, _theta_camera) = (m.x_m, m.theta_rad);
//! }
//! # Ok(())
//! # }
//! ```

pub mod calibration;
pub mod camera;
pub mod camera_params;
pub mod checkerboard;
pub mod error;
pub mod events;
pub mod frame;
pub mod gray_frame;
pub mod intrinsics;
pub mod lucas_kanade;
pub mod mesh;
pub mod node_tracker;
pub mod pixel_rect;
pub mod raycast;
mod renderer;
pub mod roi_layout;
pub mod scene;
pub mod speckle;
pub mod tracker;
pub mod validation;

pub use camera::{Backend, Camera, CameraParams};
pub use error::CameraError;
pub use frame::Frame;
pub use intrinsics::Intrinsics;
pub use lucas_kanade::RigidMotion;
pub use node_tracker::{node_reading, NodeTracker, NodeTrackerMemory};
pub use pixel_rect::PixelRect;
pub use raycast::RayCaster;
pub use roi_layout::{predicted_motion, RoiLayout, WINDOW_MARGIN_PX};
pub use scene::{Material, SceneBox};
pub use tracker::{Calibration, Measurement, Tracker, TrackerMemory, TrackerMode};
