//! Parameters of the virtual bay (docs/MODEL.md "Virtual plant",
//! docs/transform.md).
//!
//! The frame's lengths, sections and lumped masses are the feedback force model's
//! ([`FrameParams::benchmark`]: Lc = 641.35 mm, 0.7 Ic, Ib = 4.21372e-7 m^4, rho = 7850, masses
//! x 1.1), not the ideal model's (Lc = 635 mm, full Ic) that the numerical substructure subtracts:
//! the virtual specimen stands for the physical bay, and the feedback model is the benchmark's
//! description of that bay as the load cells see it. With the same frame on both sides, the
//! forces the plant returns and the specimen that produced them agree (mod.rs has the figures).
//!
//! The coupler is a steel plate bolted at joint 7, symmetric about the node's height: from the
//! node to `xv + margin` horizontally, `2 (yv + margin)` tall, `thickness` thick
//! (`xv` = 266.7 mm, `yv` = 127 mm from `marths_core::transform`). Defaults: 12.7 mm plate,
//! 25.4 mm margin, rho = 7850: 8.88 kg, 0.321 kg m^2 about the node.
//!
//! Each actuator is a rod (piston, load cell, swivel) on a horizontal slide, driven towards the
//! commanded stroke by a spring-damper `k (s_cmd - s) - c s'`, `c = 2 zeta sqrt(k m_rod)`: the
//! oil column under the servo valve's inner loop. The servo-hydraulic dynamics (valve, loop,
//! the identified plant) are upstream: the command the rod follows is their output, so `k` only
//! has to be stiff against the frame (2e8 N/m, 1 kHz with a 5 kg rod, versus the frame's
//! 1.6e6 N/m lateral stiffness).

use marths_core::force_model::{FrameModel, FrameParams};
use marths_core::transform::{XV, YV};
use serde::{Deserialize, Serialize};

/// How the columns meet the ground (joints 2 and 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Supports {
    /// Free hinges (the benchmark's bay).
    Pinned,
    /// Clamped: an end spring to the ground (mod.rs: the 5-DOF model with its base rotations
    /// restrained is then the reference).
    Fixed,
}

/// The coupler plate bolted at joint 7.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CouplerParams {
    /// Plate thickness [m].
    pub thickness: f64,
    /// Plate edge beyond the actuator pins [m].
    pub margin: f64,
    /// Density [kg/m^3].
    pub density: f64,
}

impl CouplerParams {
    /// Plate width (node to the far edge) and height [m].
    pub fn size(&self) -> (f64, f64) {
        (XV + self.margin, 2.0 * (YV[1] + self.margin))
    }

    /// Mass [kg].
    pub fn mass(&self) -> f64 {
        let (w, h) = self.size();
        self.density * w * h * self.thickness
    }

    /// Centre of mass: horizontal distance from the node [m] (the plate is level with it).
    pub fn com_offset(&self) -> f64 {
        self.size().0 / 2.0
    }

    /// Rotational inertia about the node (joint 7) [kg m^2]: `m (w^2 + h^2) / 12 + m (w/2)^2`.
    pub fn inertia_about_node(&self) -> f64 {
        let (w, h) = self.size();
        let m = self.mass();
        m * (w * w + h * h) / 12.0 + m * self.com_offset().powi(2)
    }
}

/// The two actuator rods and their servo springs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ServoParams {
    /// Spring from the commanded stroke to the rod [N/m].
    pub stiffness: f64,
    /// Rod, piston and load cell [kg].
    pub rod_mass: f64,
    /// Damping ratio of the rod on its spring alone.
    pub damping_ratio: f64,
}

impl ServoParams {
    /// Damper [N s/m]: `2 zeta sqrt(k m)`.
    pub fn damping(&self) -> f64 {
        2.0 * self.damping_ratio * (self.stiffness * self.rod_mass).sqrt()
    }
}

/// Everything that defines a [`VirtualBay`](super::VirtualBay).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BayParams {
    /// Lengths, sections, E, density and the lumped masses of the 5-DOF feedback model
    /// (its `zeta` and coupler fields are not used: the bay's coupler is [`Self::coupler`]).
    pub frame: FrameParams,
    /// Rigid segments per column (the seed study's 8).
    pub column_segments: usize,
    /// Rigid segments of the beam (any `N >= 2` is statically exact, chain.rs; an even `N` puts
    /// the weld at midspan, assembly.rs).
    pub beam_segments: usize,
    pub supports: Supports,
    /// Mass of each member segment as a fraction of its steel (`rho A l`): the frame's mass is
    /// lumped at the joints as the feedback model lumps it; the segments keep a small share so
    /// no body is massless.
    pub member_mass_fraction: f64,
    /// Extra stiffness-proportional damping `c = beta k` on every joint spring [s] (mod.rs: the
    /// integrator already damps the first mode by about `pi f1 h / substeps`).
    pub stiffness_damping: f64,
    pub coupler: CouplerParams,
    pub servo: ServoParams,
    /// Attach the two actuators (false: the bare frame, for static and modal checks).
    pub actuators: bool,
    /// Largest commanded stroke magnitude [mm].
    pub stroke_limit_mm: f64,
    /// Gravity [m/s^2] (downwards, -y).
    pub gravity: f64,
    /// Engine substeps per step (each an implicit multibody solve).
    pub substeps: usize,
    /// Solver iterations per substep for the midspan weld and the rod pins (mod.rs).
    pub solver_iterations: usize,
}

impl Default for BayParams {
    fn default() -> Self {
        BayParams {
            frame: FrameParams::benchmark(),
            column_segments: 8,
            beam_segments: 2,
            supports: Supports::Pinned,
            member_mass_fraction: 0.01,
            stiffness_damping: 0.0,
            coupler: CouplerParams {
                thickness: 0.0127,
                margin: 0.0254,
                density: 7850.0,
            },
            servo: ServoParams {
                stiffness: 2e8,
                rod_mass: 5.0,
                damping_ratio: 1.0,
            },
            actuators: true,
            stroke_limit_mm: 50.0,
            gravity: 9.81,
            substeps: 2,
            solver_iterations: 8,
        }
    }
}

impl BayParams {
    /// The bare frame (no actuators), otherwise the defaults.
    pub fn bare_frame() -> Self {
        BayParams {
            actuators: false,
            ..BayParams::default()
        }
    }

    /// The 5-DOF frame model of this bay: the feedback model with this coupler's mass on `x`
    /// and its rotational inertia about joint 7 on `theta_a` (the reference for the bay's
    /// stiffness and first frequency).
    pub fn equivalent_frame(&self) -> FrameParams {
        FrameParams {
            coupler_mass: self.coupler.mass(),
            coupler_inertia: self.coupler.inertia_about_node(),
            ..self.frame.clone()
        }
    }

    /// Check every parameter; the message names the field and the remedy.
    pub fn validate(&self) -> Result<(), String> {
        // the frame's own checks (positive sections, lengths, masses)
        FrameModel::new(self.frame.clone()).map_err(|e| format!("bay frame: {e}"))?;
        if self.column_segments < 2 || self.beam_segments < 2 {
            return Err(format!(
                "column_segments = {} and beam_segments = {} must be at least 2 (exact spring \
                 chains need two segments)",
                self.column_segments, self.beam_segments
            ));
        }
        if self.column_segments > 64 || self.beam_segments > 64 {
            return Err("at most 64 segments per member (the engine's cost grows as n^3)".into());
        }
        if !(self.member_mass_fraction > 0.0 && self.member_mass_fraction <= 1.0) {
            return Err(format!(
                "member_mass_fraction = {} must be in (0, 1]",
                self.member_mass_fraction
            ));
        }
        let nonneg = [
            ("stiffness_damping [s]", self.stiffness_damping),
            ("gravity [m/s^2]", self.gravity),
            ("servo damping_ratio", self.servo.damping_ratio),
        ];
        for (name, v) in nonneg {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("{name} = {v} must be finite and >= 0"));
            }
        }
        let positive = [
            ("coupler thickness [m]", self.coupler.thickness),
            ("coupler margin [m]", self.coupler.margin),
            ("coupler density [kg/m^3]", self.coupler.density),
            ("servo stiffness [N/m]", self.servo.stiffness),
            ("servo rod_mass [kg]", self.servo.rod_mass),
            ("stroke_limit_mm", self.stroke_limit_mm),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!("{name} = {v} must be finite and positive"));
            }
        }
        if !(1..=64).contains(&self.substeps) || !(1..=256).contains(&self.solver_iterations) {
            return Err(format!(
                "substeps = {} must be in 1..=64 and solver_iterations = {} in 1..=256",
                self.substeps, self.solver_iterations
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coupler_plate_figures() {
        let c = BayParams::default().coupler;
        // 0.2921 m x 0.3048 m x 12.7 mm steel
        assert!((c.mass() - 7850.0 * 0.2921 * 0.3048 * 0.0127).abs() < 1e-9);
        let (w, h) = c.size();
        let about_com = c.mass() * (w * w + h * h) / 12.0;
        let steiner = c.inertia_about_node() - about_com;
        assert!((steiner - c.mass() * (w / 2.0).powi(2)).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_name_the_field() {
        let bad = |f: fn(&mut BayParams)| {
            let mut p = BayParams::default();
            f(&mut p);
            p.validate().unwrap_err()
        };
        assert!(bad(|p| p.column_segments = 1).contains("column_segments"));
        assert!(bad(|p| p.member_mass_fraction = 0.0).contains("member_mass_fraction"));
        assert!(bad(|p| p.servo.stiffness = f64::NAN).contains("servo stiffness"));
        assert!(bad(|p| p.substeps = 0).contains("substeps"));
        assert!(bad(|p| p.frame.lc = -1.0).contains("Lc"));
        assert!(bad(|p| p.gravity = -9.81).contains("gravity"));
        BayParams::default().validate().unwrap();
    }
}
