//! Penalty contact between the tool tip and a plane.
//!
//! With the plane's inward unit normal `n` (pointing into the surface) through
//! `point`, the penetration is `d = (p - point) · n`. If `0 < d <= thickness`:
//! - normal force magnitude `f_n = max(0, k d + c ḋ)`, `ḋ = v · n` (a spring-damper
//!   that only pushes);
//! - regularised Coulomb friction `F_t = -mu f_n v_t / sqrt(|v_t|² + v_eps²)`,
//!   `v_t = v - (v · n) n`;
//! - force of the surface on the tool `F = -f_n n + F_t`.
//!
//! Otherwise `F = 0`. The surface is a plate of `thickness` (infinite: the half-space): a tool
//! deeper than that is under the plate, not in it (a table above the tool's start would
//! otherwise press it with `k d`, 3000 N for 15 cm at the first tick).

use nalgebra::Vector3;

/// A contact surface as the `surface` block outputs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// Inward unit normal (into the surface). A zero vector means "no surface".
    pub normal: Vector3<f64>,
    /// A point of the plane (m).
    pub point: Vector3<f64>,
    /// Stiffness `k` (N/m); `<= 0` means no contact.
    pub stiffness: f64,
    /// Damping `c` (N s/m).
    pub damping: f64,
    /// Coulomb friction coefficient `mu`.
    pub friction: f64,
    /// Friction regularisation speed `v_eps` (m/s).
    pub v_eps: f64,
    /// Thickness of the plate (m; infinite: a half-space): no contact deeper than that.
    pub thickness: f64,
}

impl Surface {
    /// No surface at all (zero force everywhere).
    pub fn none() -> Self {
        Self {
            normal: Vector3::zeros(),
            point: Vector3::zeros(),
            stiffness: 0.0,
            damping: 0.0,
            friction: 0.0,
            v_eps: 0.0,
            thickness: f64::INFINITY,
        }
    }

    /// From the `surface` block's signals: `normal`, `point` and
    /// `material = [stiffness, damping, friction, v_eps]`. The normal is normalised;
    /// a non-finite or zero normal, or a non-finite material, disables contact.
    pub fn from_signals(normal: &[f64], point: &[f64], material: &[f64]) -> Self {
        let n = Vector3::new(normal[0], normal[1], normal[2]);
        let p = Vector3::new(point[0], point[1], point[2]);
        let norm = n.norm();
        let finite = norm.is_finite() && p.iter().all(|x| x.is_finite()) && material.iter().all(|x| x.is_finite());
        if !finite || norm < 1e-12 {
            return Self::none();
        }
        Self {
            normal: n / norm,
            point: p,
            stiffness: material[0],
            damping: material[1],
            friction: material[2],
            v_eps: material[3],
            thickness: f64::INFINITY,
        }
    }

    /// Penetration depth of point `p` (m, > 0 inside the surface).
    pub fn penetration(&self, p: &Vector3<f64>) -> f64 {
        (p - self.point).dot(&self.normal)
    }

    /// A penetration `d` in contact: `0 < d <= thickness`.
    pub fn touches(&self, d: f64) -> bool {
        d > 0.0 && d <= self.thickness
    }

    /// Force of the surface on a tool tip at `p` moving with velocity `v` (N, base frame).
    pub fn force(&self, p: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
        let d = self.penetration(p);
        if !self.touches(d) || self.stiffness <= 0.0 {
            return Vector3::zeros();
        }
        let n = &self.normal;
        let d_dot = v.dot(n);
        let f_n = (self.stiffness * d + self.damping * d_dot).max(0.0);
        let v_t = v - n * d_dot;
        let denom = (v_t.norm_squared() + self.v_eps * self.v_eps).sqrt();
        let friction = if denom > 0.0 { v_t * (-self.friction * f_n / denom) } else { Vector3::zeros() };
        -n * f_n + friction
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Surface {
        Surface::from_signals(&[0.0, 0.0, -2.0], &[0.5, 0.0, 0.3], &[20000.0, 100.0, 0.2, 0.01])
    }

    #[test]
    fn spring_damper_pushes_out_of_a_table() {
        let s = table();
        // 1 mm into the table (below z = 0.3), moving down at 1 cm/s: f_n = k d + c ḋ = 20 + 1.
        let f = s.force(&Vector3::new(0.4, 0.1, 0.299), &Vector3::new(0.0, 0.0, -0.01));
        assert!((f - Vector3::new(0.0, 0.0, 21.0)).norm() < 1e-9, "{f}");
        // Leaving fast: k d + c ḋ < 0 gives no pull.
        let f = s.force(&Vector3::new(0.4, 0.1, 0.299), &Vector3::new(0.0, 0.0, 0.5));
        assert_eq!(f, Vector3::zeros());
        // Above the table: nothing.
        assert_eq!(s.force(&Vector3::new(0.4, 0.1, 0.301), &Vector3::zeros()), Vector3::zeros());
    }

    #[test]
    fn friction_opposes_sliding_and_saturates_at_mu_fn() {
        let s = table();
        let f = s.force(&Vector3::new(0.4, 0.1, 0.299), &Vector3::new(1.0, 0.0, 0.0));
        let mu_fn = 0.2 * 20.0;
        let expected = -mu_fn * 1.0 / (1.0f64 + 1e-4).sqrt();
        assert!((f.x - expected).abs() < 1e-12 && f.y == 0.0 && (f.z - 20.0).abs() < 1e-12, "{f}");
    }

    #[test]
    fn zero_normal_disables_contact() {
        let s = Surface::from_signals(&[0.0; 3], &[0.0; 3], &[0.0; 4]);
        assert_eq!(s.force(&Vector3::new(0.0, 0.0, -1.0), &Vector3::zeros()), Vector3::zeros());
    }

    #[test]
    fn a_plate_does_not_touch_a_tool_under_it() {
        let mut s = Surface::from_signals(&[0.0, 0.0, -1.0], &[0.5, 0.0, 0.3], &[20000.0, 100.0, 0.2, 0.01]);
        let deep = Vector3::new(0.5, 0.0, 0.15); // 15 cm below the top
        assert!(s.force(&deep, &Vector3::zeros())[2] > 2000.0, "half-space: pressed out");
        s.thickness = 0.05;
        assert_eq!(s.force(&deep, &Vector3::zeros()), Vector3::zeros());
        let shallow = Vector3::new(0.5, 0.0, 0.299);
        assert!((s.force(&shallow, &Vector3::zeros())[2] - 20.0).abs() < 1e-9);
    }
}
