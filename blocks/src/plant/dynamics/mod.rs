//! Rigid-body dynamics of a serial arm loaded from a URDF, on nalgebra: the pure
//! core of the [`robot`](super::robot) block. One idea per file:
//! - [`spatial`]: spatial vectors, rigid transforms, spatial inertias;
//! - [`model`]: URDF -> [`Chain`] (revolute joints, lumped fixed links);
//! - [`kinematics`]: forward kinematics, geometric Jacobians;
//! - [`rnea`]: recursive Newton-Euler (`C q̇ + g`, `g`);
//! - [`crba`]: composite-rigid-body mass matrix `M`;
//! - [`coriolis`]: `C(q, q̇)^T q̇` for the momentum observer;
//! - [`contact`]: penalty contact of the tool tip with a plane;
//! - [`slow_history`]: `M`, `g`, `C q̇ + g` at the last sub-step boundaries, extrapolated to the midpoint;
//! - [`cholesky`]: in-place Cholesky factor and solves of `M` (unrolled for 6 and 7 joints; also the controller's);
//! - [`step_size`]: how many RK4 sub-steps the contact's stiffness needs;
//! - [`integrate`]: the adaptively sub-stepped RK4 integrator with limits and contact ([`ArmSim`]);
//! - [`ik`]: damped-least-squares inverse kinematics of the tip (set-up only).
//!
//! Everything is in the base frame {B} (z up, gravity along -z). After set-up,
//! nothing here allocates except [`ik`].

pub mod cholesky;
pub mod contact;
pub mod coriolis;
pub mod crba;
pub mod ik;
pub mod integrate;
pub mod kinematics;
pub mod model;
pub mod rnea;
pub mod slow_history;
pub mod spatial;
pub mod step_size;

#[cfg(test)]
mod pinocchio_tests;

pub use contact::Surface;
pub use integrate::{ArmSim, Observation};
pub use kinematics::Kinematics;
pub use model::{Chain, Joint, ModelError};
