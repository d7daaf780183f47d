//! The seed study's virtual-realistic experimental substructure: the physical bay (columns 2-6
//! and 3-7, beam 6-7, the coupler at joint 7 and the two actuators) as rigid bodies and joints in
//! the rapier physics engine (docs/MODEL.md "Virtual plant",
//! docs/transform.md).
//!
//! The plant's `mode = virtual` drives it: the servo-hydraulic dynamics (the identified plant)
//! turn the commands `u` into the strokes the rods are driven to; the bay returns the true
//! strokes, the node's motion and the load cells, which differ from the drive through the frame's
//! compliance and inertia. `body_poses()` feeds the camera.
//!
//! # Model
//! - Geometry and masses: the feedback force model's frame (params.rs says why: Lc = 641.35 mm,
//!   0.7 Ic, its beam, rho = 7850 and its lumped masses x 1.1), the coupler plate, pinned bases
//!   by default (fixed as an option).
//! - Members: each column in 8 rigid segments, the beam in 2 (the seed study's beam was rigid;
//!   here it bends, or the bay would be twice as stiff as the frame it stands for: rigid beam
//!   3.3e6 N/m against 1.64e6 N/m), joined by rotational springs with the exact chain rule of
//!   chain.rs, `k_int = (N^2 - 1) EI / (N^2 l)` between segments and `k_end = 2 (N + 1) EI /
//!   (N l)` at the ends, so that the discrete frame has the Euler frame's static stiffness (the
//!   5-DOF model's) to round-off.
//! - Actuators: rods on horizontal slides, each pulled towards its commanded stroke by a stiff
//!   servo spring-damper (params.rs), holding the coupler's pin through a joint that locks only
//!   the horizontal direction (a joint, so the rods push and pull without contacts).
//! - Load cells: the pin joints' constraint forces; the nodal force and moment follow from the
//!   coupler's geometry (state.rs).
//!
//! # Engine choices (measured while building it)
//! - Joint springs as *impulse-joint motors* (rapier's iterative soft constraints) do not hold a
//!   stiff chain: a 21-body bay came out 98 % too soft and creeping, and even 32 substeps left a
//!   cantilever chain 5x too flexible. The springs are therefore *multibody* joint springs, which
//!   rapier integrates implicitly with one direct (LU) solve per substep: statics exact, any
//!   stiffness stable.
//! - The bay is planar, so it is built in rapier's 2D engine (`rapier2d-f64`, the same API as
//!   `rapier3d`): a multibody's cost grows with the square of its degrees of freedom times six
//!   spatial rows in 3D against three in 2D; the 3D build stepped 2.2x slower. Poses are
//!   reported in 3D (z = 0, rotation about z) for the camera.
//! - Two multibodies (left column, node 6 and the beam's left half; right column, coupler and
//!   the beam's right half) welded at the beam's midspan step 35 % faster than one tree through
//!   the whole frame (a multibody's cost grows with the square of its size). The weld is an iterative constraint: at joint 7, where it carries the full
//!   joint moment, 16 solver iterations per substep still left the lateral stiffness 0.17 % low
//!   (8: 3 %); at midspan, the beam's inflection point in sway, 4 iterations give 0.017 %. The
//!   rod pins need 8 under the large moments of a turned coupler (4 let them slip by 4 um).
//! - Two substeps per 1/1024 s step: the implicit solve's frequency error is
//!   `atan(w h) / (w h) - 1` (-0.6 % at 44 Hz with two substeps, -2.3 % with one), and it damps
//!   the first mode by about `w h / 2` = 6.7 % (two substeps), more than the benchmark's 5 %:
//!   no physical damping is added by default (`stiffness_damping` adds `beta k` to every joint).
//!
//! # Figures (defaults, h = 1/1024 s; `cargo test -p plant --test 'virtual_bay*' --
//! --nocapture`, `cargo bench -p plant --bench virtual_bay`)
//! - Bare pinned frame against the 5-DOF model with the coupler (8.88 kg, 0.321 kg m^2):
//!   lateral stiffness 1.64083e6 N/m vs 1.64110e6 N/m (-0.017 %); first frequency 43.35 Hz vs
//!   43.60 Hz (-0.58 %; the implicit integrator's -0.6 %), damping 6.6 % (numerical). Fixed
//!   bases: 7.5492e6 vs 7.5495e6 N/m (-0.004 %).
//! - Held strokes [3.2, 2.8] mm: the load cells' nodal force and moment are the 5-DOF frame's
//!   `K T [x, theta]` to -0.04 % and +0.01 %; the strokes are the exact coupler transform of
//!   the node motion to 0.1 um; each load cell equals its servo spring's force.
//! - 1 Hz, 10 mm sine on both commands, driven through the identified plant: true strokes
//!   differ from the state-space mode's by 1.7 % and 1.05 % normalised RMS, the node's x by
//!   0.48 % (its rotation by 14 %: a small stroke difference against the joint's stiff
//!   rotation, where the servo springs give).
//! - One step: 79-92 us wall time on the 2 shared cores (load 3.5-6), 67-72 us of the thread's
//!   CPU time; with one substep 41-48 us, but then the first frequency is 2.3 % low from the
//!   integrator alone. The state: 52 kB, saved and restored in 90-110 us.
//!
//! See tests/virtual_bay_*.rs for the checks against the 5-DOF model and the identified plant,
//! benches/virtual_bay.rs for the cost of a step.

mod assembly;
pub mod bay;
pub mod chain;
pub mod params;
pub mod state;

pub use bay::VirtualBay;
pub use chain::{chain_springs, ChainSprings};
pub use params::{BayParams, CouplerParams, ServoParams, Supports};
pub use state::{BayState, BodyKind, BodyPose};
