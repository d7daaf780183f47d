//! Virtual camera, virtual calibration and Lucas-Kanade trackers of the v-maRTHS plant
//! (BENCHMARK.md, "The seed study's virtual-realistic experimental substructure" and "The seed
//! study's tracker").
//!
//! - [`Camera`]: headless wgpu renderer of boxes (columns, beam, coupler, blocks) with the
//!   seed's pinhole + Brown-Conrady lens, one point light, black background, 4x MSAA.
//! - [`calibration`]: checkerboard pictures, corner detection and Zhang's method.
//! - [`Tracker`]: the seed's frame-to-frame Lucas-Kanade (`seed-lk`) and the drift-free
//!   inverse-compositional rigid tracker (`improved`), both giving the node's horizontal
//!   displacement [m] and rotation [rad] through the calibration.

pub mod calibration;
pub mod camera;
pub mod checkerboard;
pub mod error;
pub mod frame;
pub mod intrinsics;
pub mod lucas_kanade;
pub mod mesh;
mod renderer;
pub mod scene;
pub mod speckle;
pub mod tracker;
pub mod validation;

pub use camera::{Backend, Camera, CameraParams};
pub use error::CameraError;
pub use frame::{Frame, PixelRect};
pub use intrinsics::Intrinsics;
pub use lucas_kanade::RigidMotion;
pub use scene::{Material, SceneBox};
pub use tracker::{Calibration, Measurement, Tracker, TrackerMode};
