//! `plane_fit_normal`: the surface normal by a least-squares plane through the
//! recent contact points, an alternative to the adaptive law of eqs. (1)-(2)
//! with the same ports as `normal_estimator` (swap one `kind:` line).
//!
//! In contact the tool's path `x = integral of v dt` is sampled every
//! `sample_every` seconds into a window of the last `window` seconds. The
//! normal is the direction of least spread of those points: the eigenvector of
//! the smallest eigenvalue of their covariance `C = mean((x - x_bar)(x - x_bar)^T)`
//! (total least squares), signed like the previous estimate. Until the points
//! spread in two directions (second eigenvalue >= `min_spread`), the estimate
//! is the initial one, `n_c(0) = -F_c / |F_c|` (eq. (1)'s initialisation).
//! Contact detection, the initialisation, `n_0`, `R` and `R_rel` are those of
//! `normal_estimator` (its core runs alongside for them).
//!
//! Unlike eq. (1) the fit has no gain to tune and forgets the past completely
//! after `window` seconds; it needs the window to hold an arc of the path, not
//! a straight stroke (a line spans no plane).
//!
//! # Ports
//! As `normal_estimator`: inputs `v` (m/s), `F_c` (N), `kappa` (state);
//! outputs `n_c`, `R`, `R_rel`, `contact`, `n_0`.
//!
//! # Parameters
//! `window = 3 s`, `sample_every = 0.01 s`, `min_spread = 1e-5 m^2` (a 3 mm
//! standard deviation), and the contact thresholds of `normal_estimator`.

use super::normal_estimator::{NormalEstimator, NormalEstimatorConfig};
use super::rotation::{min_rotation, task_frame};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, Tick,
};

/// Pure core: a ring of recent points and their plane.
#[derive(Clone, Debug)]
pub struct PlaneFit {
    points: Vec<Vector3<f64>>,
    next: usize,
    len: usize,
    min_spread: f64,
}

impl PlaneFit {
    /// A window of `capacity` points (allocated once).
    pub fn new(capacity: usize, min_spread: f64) -> Self {
        Self { points: vec![Vector3::zeros(); capacity.max(3)], next: 0, len: 0, min_spread }
    }

    /// Forgets every point.
    pub fn clear(&mut self) {
        self.len = 0;
        self.next = 0;
    }

    /// Adds a point, dropping the oldest once full.
    pub fn push(&mut self, x: Vector3<f64>) {
        self.points[self.next] = x;
        self.next = (self.next + 1) % self.points.len();
        self.len = (self.len + 1).min(self.points.len());
    }

    /// The unit normal of the least-squares plane, signed along `near`; `None`
    /// until the points spread in two directions by at least `min_spread` (m^2).
    pub fn normal(&self, near: &Vector3<f64>) -> Option<Vector3<f64>> {
        if self.len < 3 {
            return None;
        }
        let pts = &self.points[..self.len];
        let mean = pts.iter().sum::<Vector3<f64>>() / self.len as f64;
        let c: Matrix3<f64> =
            pts.iter().map(|p| (p - mean) * (p - mean).transpose()).sum::<Matrix3<f64>>() / self.len as f64;
        let e = SymmetricEigen::new(c);
        let mut idx = [0, 1, 2];
        idx.sort_by(|&a, &b| e.eigenvalues[a].total_cmp(&e.eigenvalues[b]));
        if e.eigenvalues[idx[1]].is_nan() || e.eigenvalues[idx[1]] < self.min_spread {
            return None;
        }
        let n = e.eigenvectors.column(idx[0]).into_owned();
        let n = if n.dot(near) < 0.0 { -n } else { n };
        let norm = n.norm();
        (norm > 0.0 && norm.is_finite()).then(|| n / norm)
    }
}

params! {
    /// Parameters of [`PlaneFitNormalBlock`].
    pub struct PlaneFitNormalParams {
        /// Length of the window of contact points.
        window: f64 = 3.0, "s";
        /// Time between two points of the window.
        sample_every: f64 = 0.01, "s";
        /// Least spread (second eigenvalue of the points' covariance) for a fit.
        min_spread: f64 = 1e-5, "m^2";
        /// Contact is detected once |F_c| >= contact_on (for `debounce` seconds).
        contact_on: f64 = 1.0, "N";
        /// Contact is lost once |F_c| < contact_off (for `debounce` seconds).
        contact_off: f64 = 0.5, "N";
        /// Time a threshold must stay crossed before the contact state changes.
        debounce: f64 = 0.01, "s";
        /// Time constant of the low-pass on `F_c` the contact thresholds see (0: none), as
        /// `normal_estimator`'s.
        force_tau: f64 = 0.0, "s";
        /// Normal before the first contact (normalised; non-zero).
        n_init: [f64; 3] = [0.0, 0.0, -1.0], "1";
    }
}

/// `plane_fit_normal` block; see the module doc.
pub struct PlaneFitNormalBlock {
    contact: NormalEstimator,
    fit: PlaneFit,
    x: Vector3<f64>,
    since: f64,
    sample_every: f64,
    n_c: Vector3<f64>,
    n_0: Vector3<f64>,
    was_contact: bool,
}

impl BlockKind for PlaneFitNormalBlock {
    const KIND: &'static str = "plane_fit_normal";
    const SUMMARY: &'static str = "surface normal n_c by a least-squares plane through recent contact points";
    type Params = PlaneFitNormalParams;

    fn build(p: PlaneFitNormalParams, ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::positive("window", p.window)?;
        check::positive("sample_every", p.sample_every)?;
        check::non_negative("min_spread", p.min_spread)?;
        check::positive("contact_on", p.contact_on)?;
        check::non_negative("contact_off", p.contact_off)?;
        if p.contact_off >= p.contact_on {
            return Err(ParamError::new("contact_off", format!("must be below contact_on ({} N)", p.contact_on)));
        }
        check::non_negative("debounce", p.debounce)?;
        check::non_negative("force_tau", p.force_tau)?;
        check::all_finite("n_init", &p.n_init)?;
        let n = Vector3::from(p.n_init);
        if n.norm() < 1e-9 {
            return Err(ParamError::new("n_init", "must be a non-zero vector"));
        }
        let n = n.normalize();
        let sample_every = p.sample_every.max(ctx.dt);
        let points = (p.window / sample_every).ceil();
        let capacity = check::block_bytes("window", points, std::mem::size_of::<Vector3<f64>>(), "points")?;
        let contact = NormalEstimator::new(NormalEstimatorConfig {
            gamma_n: 1.0,
            beta_n: 1.0,
            contact_on: p.contact_on,
            contact_off: p.contact_off,
            debounce: p.debounce,
            force_tau: p.force_tau,
            n_init: n,
            slip_speed: super::normal_estimator::SLIP_SPEED,
        });
        Ok(Self {
            contact,
            fit: PlaneFit::new(capacity, p.min_spread),
            x: Vector3::zeros(),
            since: 0.0,
            sample_every,
            n_c: n,
            n_0: n,
            was_contact: false,
        })
    }
}

impl Block for PlaneFitNormalBlock {
    fn inputs(&self) -> Vec<InputPort> {
        super::normal_estimator::role_inputs()
    }

    fn outputs(&self) -> Vec<OutputPort> {
        super::normal_estimator::role_outputs()
    }

    fn output(&mut self, _tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        y.set_vec3(0, &self.n_c);
        y.set_mat3(1, &task_frame(&self.n_c));
        y.set_mat3(2, &min_rotation(&self.n_0, &self.n_c));
        y.set_bool(3, self.contact.contact());
        y.set_vec3(4, &self.n_0);
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        let (v, f, kappa) = (u.vec3(0), u.vec3(1), u.f64(2));
        // the core's estimate serves only at a new contact: n_c(0) = -F_c / |F_c|
        self.contact.step(&Vector3::zeros(), &f, kappa, tick.dt);
        let contact = self.contact.contact();
        if contact && !self.was_contact {
            self.n_c = self.contact.n_c();
            self.fit.clear();
            self.x = Vector3::zeros();
            self.since = self.sample_every;
        }
        self.was_contact = contact;
        if !contact || !v.iter().all(|c| c.is_finite()) {
            return;
        }
        self.x += v * tick.dt;
        self.since += tick.dt;
        if self.since + 0.5 * tick.dt >= self.sample_every {
            self.since = 0.0;
            self.fit.push(self.x);
            if let Some(n) = self.fit.normal(&self.n_c) {
                self.n_c = n;
            }
        }
        if kappa < 1.0 {
            self.n_0 = self.n_c;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimation::rotation::angle_between;
    use pa_graph_engine::Harness;

    #[test]
    fn a_circle_on_a_tilted_plane_gives_its_normal() {
        let n = Vector3::new(0.0, 0.5f64.sin(), -0.5f64.cos());
        let r = task_frame(&n);
        let (t1, t2) = (r.row(0).transpose(), r.row(1).transpose());
        let mut fit = PlaneFit::new(300, 1e-5);
        for k in 0..300 {
            let a = k as f64 * 0.02;
            fit.push(0.05 * (a.cos() * t1 + a.sin() * t2) + Vector3::new(0.5, 0.0, 0.3));
        }
        let est = fit.normal(&Vector3::new(0.0, 0.0, -1.0)).unwrap();
        assert!(angle_between(&est, &n) < 1e-9, "{est} vs {n}");
        // a straight stroke spans no plane
        let mut line = PlaneFit::new(100, 1e-5);
        for k in 0..100 {
            line.push(t1 * (k as f64 * 0.001));
        }
        assert!(line.normal(&n).is_none());
    }

    #[test]
    fn the_block_finds_the_plane_from_velocities_in_contact() {
        let mut h = Harness::with_defaults::<PlaneFitNormalBlock>(0.001);
        let n = Vector3::new(0.3f64.sin(), 0.0, -0.3f64.cos());
        let r = task_frame(&n);
        let (t1, t2) = (r.row(0).transpose(), r.row(1).transpose());
        let press = -10.0 * n; // the surface pushes back against the tool
        let w = std::f64::consts::TAU / 3.0;
        for k in 0..4000 {
            let t = k as f64 * 0.001;
            let v = 0.05 * w * (-(w * t).sin() * t1 + (w * t).cos() * t2);
            h.set_vec3("v", v).set_vec3("F_c", press).set_f64("kappa", 0.0).tick();
        }
        let est = h.vec3("n_c");
        h.output();
        assert!(h.bool("contact"));
        assert!(angle_between(&est, &n).to_degrees() < 0.1, "{est} vs {n}");
    }
}
