//! Reachability of a wiping pattern with the tool normal to the surface, within the arm's
//! joint limits (set-up and tests only: it allocates).
//!
//! A pattern point `p` on a plane of inward normal `n` is *reachable* when some posture `q`
//! puts the tool tip at `p` with the tool axis (tip +z) along `n`, every joint at least
//! `margin` inside its limits and, when an elbow joint is named, the elbow at least `margin`
//! from straight (the arm's reach boundary, where the tool cannot move outward). Postures are
//! searched with [`ik::solve`](super::dynamics::ik::solve) from several rest postures (joint 1
//! turned toward the point, the elbow swivelled by joint 3) and from the previous point's
//! solution, and the posture with the largest margin is kept.

use super::dynamics::ik;
use super::dynamics::model::Chain;
use nalgebra::{DVector, Vector3};

/// Position error (m) and axis error (rad) under which an IK solution counts as exact.
const EXACT: (f64, f64) = (1e-6, 1e-6);

/// The best posture found for one point.
#[derive(Clone, Debug, PartialEq)]
pub struct Reach {
    /// Joint positions (rad).
    pub q: DVector<f64>,
    /// Remaining tip position error (m); above 1e-6 m: the point is out of reach.
    pub position_error: f64,
    /// Remaining angle between the tool axis and the normal (rad).
    pub axis_error: f64,
    /// Smallest distance of a joint to its limits, or of the elbow to straight (rad).
    pub margin: f64,
    /// The joint of that smallest distance (index).
    pub joint: usize,
}

impl Reach {
    /// The posture is exact and at least `margin` inside the limits.
    pub fn ok(&self, margin: f64) -> bool {
        self.position_error < EXACT.0 && self.axis_error < EXACT.1 && self.margin >= margin
    }

    /// Exact solutions first, then the larger margin.
    fn better_than(&self, other: &Reach) -> bool {
        let exact = |r: &Reach| r.position_error < EXACT.0 && r.axis_error < EXACT.1;
        match (exact(self), exact(other)) {
            (true, false) => true,
            (false, true) => false,
            (true, true) => self.margin > other.margin,
            (false, false) => self.position_error < other.position_error,
        }
    }
}

/// Smallest distance of `q` to the chain's joint limits and, if `elbow` names a joint, of
/// that joint to 0 (straight).
pub fn margin(chain: &Chain, q: &DVector<f64>, elbow: Option<usize>) -> f64 {
    binding(chain, q, elbow).0
}

/// [`margin`] and the joint it is measured at.
pub fn binding(chain: &Chain, q: &DVector<f64>, elbow: Option<usize>) -> (f64, usize) {
    let mut best = (f64::INFINITY, 0);
    for (i, (j, q)) in chain.joints.iter().zip(q.iter()).enumerate() {
        let mut m = (q - j.lower).min(j.upper - q);
        if elbow == Some(i) {
            m = m.min(q.abs());
        }
        if m < best.0 {
            best = (m, i);
        }
    }
    best
}

/// Rest postures for a target `p`: `base` with joint 1 turned toward `p` and joint 3 (the
/// elbow's swivel) at -0.6, 0, 0.6 rad.
pub fn seeds(base: &DVector<f64>, p: &Vector3<f64>) -> Vec<DVector<f64>> {
    let mut out = vec![base.clone()];
    if base.len() >= 3 {
        for swivel in [-0.6, 0.0, 0.6] {
            let mut s = base.clone();
            s[0] = p.y.atan2(p.x);
            s[2] = swivel;
            out.push(s);
        }
    }
    out
}

/// The best posture for the tip at `p` with the tool axis along `z`, from each seed (as
/// start and rest posture).
pub fn posture(
    chain: &Chain,
    p: &Vector3<f64>,
    z: &Vector3<f64>,
    seeds: &[DVector<f64>],
    elbow: Option<usize>,
) -> Reach {
    let mut best: Option<Reach> = None;
    for s in seeds {
        let sol = ik::solve(chain, p, z, s, s, 400);
        let (margin, joint) = binding(chain, &sol.q, elbow);
        let r = Reach { margin, joint, q: sol.q, position_error: sol.position_error, axis_error: sol.axis_error };
        if best.as_ref().is_none_or(|b| r.better_than(b)) {
            best = Some(r);
        }
    }
    best.expect("at least one seed")
}

/// The best posture of every point in turn (tool axis `z`), each searched from
/// [`seeds`] of `base` and from the previous point's posture, as the arm moves along.
pub fn along(
    chain: &Chain,
    points: &[Vector3<f64>],
    z: &Vector3<f64>,
    base: &DVector<f64>,
    elbow: Option<usize>,
) -> Vec<Reach> {
    let mut out: Vec<Reach> = Vec::with_capacity(points.len());
    for p in points {
        let mut s = seeds(base, p);
        if let Some(prev) = out.last() {
            s.push(prev.q.clone());
        }
        out.push(posture(chain, p, z, &s, elbow));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plant::robot::DEFAULT_Q0;
    use std::path::Path;

    fn lwr() -> Chain {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../robots/kuka_lwr4plus.urdf");
        Chain::from_urdf_file(&path, "base_link", "tool_tip").unwrap()
    }

    #[test]
    fn the_default_start_is_reachable_and_far_from_limits() {
        let c = lwr();
        let q0 = DVector::from_column_slice(&DEFAULT_Q0);
        let r = posture(&c, &Vector3::new(0.55, 0.0, 0.35), &-Vector3::z(), &seeds(&q0, &Vector3::zeros()), Some(3));
        assert!(r.ok(0.6), "{r:?}");
    }

    #[test]
    fn a_point_beyond_the_arms_length_is_not() {
        // Shoulder at z = 0.3105 m, upper arm 0.4 m, forearm 0.39 m, wrist to tip 0.198 m: with
        // the tool down, the wrist of a tip at (0.80, 0, 0.25) is 0.82 m from the shoulder.
        let c = lwr();
        let q0 = DVector::from_column_slice(&DEFAULT_Q0);
        let p = Vector3::new(0.80, 0.0, 0.25);
        let r = posture(&c, &p, &-Vector3::z(), &seeds(&q0, &p), Some(3));
        assert!(!r.ok(0.0), "{r:?}");
        assert!(r.position_error > 1e-3, "{r:?}");
    }

    #[test]
    fn margin_counts_the_elbow() {
        let c = lwr();
        let mut q = DVector::from_column_slice(&DEFAULT_Q0);
        q[3] = 0.05;
        assert!((margin(&c, &q, Some(3)) - 0.05).abs() < 1e-12);
        assert!(margin(&c, &q, None) > 0.5);
    }
}
