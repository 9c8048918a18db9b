//! `force_rbf`: the desired force profile, learned online from the measured
//! contact force on the DMP's phase, eqs. (16)-(17).
//!
//! # Equations
//! - eq. (16) without its rotation: `F_d = sum_j w^f_j Psi_j(Phi) / sum_j Psi_j(Phi)`;
//! - eq. (17): `e_f_j = (1 - kappa)(-F_c - w^f_j)`, the target being `-F_c`, the
//!   force the robot applies on the environment (docs/fig2-wiring.md: pressing on a
//!   table gives `F_c = (0, 0, +10) N`, so `F_d -> (0, 0, -10) N`);
//! - weights by the per-kernel RLS of eqs. (12)-(13) with the same basis
//!   `Psi_j = exp(h (cos(Phi - c_j) - 1))` and phase `Phi` as the DMP
//!   ([`super::basis`]).
//!
//! The rotation `R_0^T R` of eq. (16) is not applied here: `F_d` is the learned
//! profile in the teaching frame, and the separate `task_rotation` block rotates
//! it (with `R_rel`) together with the DMP's `p_d`.
//!
//! `kappa = 1` leaves the weights bit-identical; `hold` freezes them and the
//! covariances. `kappa` is clamped to [0, 1]; a non-finite `Phi` or `F_c` is not
//! learned from.
//!
//! # Ports
//! | port | dir | type | unit | feedthrough | |
//! |---|---|---|---|---|---|
//! | `Phi` | in | f64 | rad | yes | phase (from `periodic_dmp.Phi`) |
//! | `F_c` | in | vec3 | N | no (state) | measured contact force on the tool |
//! | `kappa` | in | f64 | 1 | no (state) | automation level; learning weighted by `1 - kappa` |
//! | `hold` | in | bool | | no (state) | freeze the learning while true |
//! | `F_d` | out | vec3 | N | | learned force on the environment, before rotation |
//!
//! # Parameters
//! | name | default | unit | |
//! |---|---|---|---|
//! | `n` | 30 (paper) | | basis functions `N` (keep equal to the DMP's) |
//! | `h` | 300 (= 10 N) | 1 | kernel width (keep equal to the DMP's) |
//! | `lambda` | 0.999 (paper) | 1 | RLS forgetting factor, per tick |
//! | `rls_p0` | 1 | 1 | initial and maximal inverse covariance |

use super::basis::{normalized_mix_in, CachedBasis, KernelRls, PeriodicBasis};
use pa_graph_engine::limits;
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// Pure core of the force profile learner, eqs. (16)-(17).
#[derive(Clone, Debug, PartialEq)]
pub struct ForceRbf {
    basis: CachedBasis,
    rls: KernelRls,
}

impl ForceRbf {
    /// `n` kernels of width `h`, forgetting factor `lambda`, initial covariance `p0`.
    pub fn new(n: usize, h: f64, lambda: f64, p0: f64) -> Self {
        Self { basis: CachedBasis::new(PeriodicBasis::new(n, h)), rls: KernelRls::new(3, n, lambda, p0) }
    }

    /// The learned force `F_d` at phase `phi`, eq. (16) before rotation.
    pub fn force(&mut self, phi: f64) -> [f64; 3] {
        let (psi, win) = self.basis.activations(phi);
        let mut f = [0.0; 3];
        normalized_mix_in(psi, win, self.rls.weights(), &mut f); // the RLS's prediction
        f
    }

    /// One learning step from the measured contact force `f_c` at phase `phi`,
    /// eqs. (12), (13), (17).
    pub fn learn(&mut self, phi: f64, f_c: &[f64], kappa: f64) {
        if !(phi.is_finite() && f_c.iter().all(|v| v.is_finite())) {
            return;
        }
        let target = [-f_c[0], -f_c[1], -f_c[2]];
        let (psi, win) = self.basis.activations(phi);
        self.rls.update_in(psi, win, &target, 1.0 - kappa.clamp(0.0, 1.0));
    }

    /// The weights `w^f` (axis-major, `w[i * N + j]`).
    pub fn weights(&self) -> &[f64] {
        self.rls.weights()
    }
}

params! {
    /// Parameters of [`ForceRbfBlock`].
    pub struct ForceRbfParams {
        /// Number of basis functions `N` (paper: 30); keep equal to the DMP's.
        n: usize = 30, "1";
        /// Kernel width `h`, as the DMP's: 10 x N, 300 for N = 30 kernels (a factor times the
        /// number of kernels, not newtons); keep both equal (see `basis` for the choice).
        h: f64 = 300.0, "1";
        /// RLS forgetting factor `lambda`, per tick (paper: 0.999).
        lambda: f64 = 0.999, "1";
        /// Initial (and maximal) inverse covariance of the RLS.
        rls_p0: f64 = 1.0, "1";
    }
}

/// `force_rbf` block: eqs. (16)-(17). See the module docs for ports and parameters.
pub struct ForceRbfBlock {
    core: ForceRbf,
}

const IN_PHI: usize = 0;
const IN_FC: usize = 1;
const IN_KAPPA: usize = 2;
const IN_HOLD: usize = 3;

impl BlockKind for ForceRbfBlock {
    const KIND: &'static str = "force_rbf";
    const SUMMARY: &'static str = "desired force profile learned from -F_c on the DMP phase by RLS (eqs. 16-17)";
    type Params = ForceRbfParams;

    fn build(p: ForceRbfParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::at_least("n", p.n, 2)?;
        check::at_most("n", p.n, limits::MAX_KERNELS, "limits::MAX_KERNELS")?;
        check::positive("h", p.h)?;
        if !(p.lambda > 0.0 && p.lambda <= 1.0) {
            return Err(ParamError::new("lambda", format!("must lie in (0, 1], got {}", p.lambda)));
        }
        check::positive("rls_p0", p.rls_p0)?;
        Ok(Self { core: ForceRbf::new(p.n, p.h, p.lambda, p.rls_p0) })
    }
}

impl Block for ForceRbfBlock {
    fn inputs(&self) -> Vec<InputPort> {
        vec![
            InputPort::feedthrough("Phi", PortType::F64, "rad", "phase of the DMP"),
            InputPort::state("F_c", PortType::Vec3, "N", "measured contact force on the tool"),
            InputPort::state("kappa", PortType::F64, "1", "automation level; learning weighted by 1 - kappa"),
            InputPort::state("hold", PortType::Bool, "", "freeze the learning while true"),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("F_d", PortType::Vec3, "N", "learned force on the environment, before rotation")]
    }

    fn output(&mut self, _tick: &Tick, u: &Inputs, y: &mut Outputs) {
        let f = self.core.force(u.f64(IN_PHI));
        y.set_slice(0, &f);
    }

    fn update(&mut self, _tick: &Tick, u: &Inputs) {
        if !u.bool(IN_HOLD) {
            self.core.learn(u.f64(IN_PHI), u.slice(IN_FC), u.f64(IN_KAPPA));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use pa_graph_engine::Harness;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use std::f64::consts::TAU;

    const DT: f64 = 0.001;
    const W: f64 = TAU * 0.4;

    /// Contact force of a tool pressing on a table with 10 N + 3 N sin(Phi), plus a
    /// small tangential friction-like component.
    fn contact(phi: f64) -> Vector3<f64> {
        Vector3::new(1.5 * phi.cos(), -0.8 * (2.0 * phi).sin(), 10.0 + 3.0 * phi.sin())
    }

    /// Standard normal sample by Box-Muller.
    fn normal(r: &mut ChaCha8Rng) -> f64 {
        let (u1, u2): (f64, f64) = (r.random(), r.random());
        (-2.0 * (1.0 - u1).ln()).sqrt() * (TAU * u2).cos()
    }

    #[test]
    fn learns_a_varying_normal_force_from_noisy_measurements() {
        let mut h = Harness::with_defaults::<ForceRbfBlock>(DT);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let period = TAU / W;
        let noise = 0.5; // N, per axis, white at 1 kHz
        while h.time() < 5.0 * period {
            let phi = (W * h.time()) % TAU;
            let f = contact(phi) + Vector3::new(normal(&mut rng), normal(&mut rng), normal(&mut rng)) * noise;
            h.set_f64("Phi", phi).set_vec3("F_c", f).tick();
        }
        // Reproduction with kappa = 1 over one period, against the noise-free -F_c.
        h.set_f64("kappa", 1.0);
        let (mut sum, mut sum_z, mut n) = (0.0, 0.0, 0);
        while h.time() < 6.0 * period {
            let phi = (W * h.time()) % TAU;
            h.set_f64("Phi", phi).set_vec3("F_c", Vector3::zeros()).tick();
            let e = h.vec3("F_d") + contact(phi);
            sum += e.norm_squared();
            sum_z += e.z * e.z;
            n += 1;
        }
        let (rms, rms_z) = ((sum / n as f64).sqrt(), (sum_z / n as f64).sqrt());
        eprintln!("force RBF: RMS |F_d + F_c| = {rms:.4} N, normal axis {rms_z:.4} N");
        assert!(rms_z < 0.2, "normal-force RMS {rms_z}");
        assert!(rms < 0.2, "force RMS {rms}");
    }

    #[test]
    fn kappa_one_and_hold_freeze_the_weights() {
        let mut c = ForceRbf::new(30, 300.0, 0.999, 1.0);
        for k in 0..5000 {
            let phi = (W * k as f64 * DT) % TAU;
            c.learn(phi, contact(phi).as_slice(), 0.0);
        }
        let w = c.weights().to_vec();
        for k in 0..5000 {
            let phi = (W * k as f64 * DT) % TAU;
            c.learn(phi, (contact(phi) * 3.0).as_slice(), 1.0);
        }
        assert_eq!(c.weights(), &w[..]);
        c.learn(0.3, &[f64::NAN, 0.0, 0.0], 0.0);
        assert_eq!(c.weights(), &w[..]);
        c.learn(0.3, &[0.0, 0.0, 50.0], 0.2);
        assert_ne!(c.weights(), &w[..]);

        let mut h = Harness::with_defaults::<ForceRbfBlock>(DT);
        h.set_bool("hold", true).set_vec3("F_c", Vector3::new(0.0, 0.0, 10.0)).run(1000);
        h.set_f64("Phi", 1.0).output();
        assert_eq!(h.vec3("F_d"), Vector3::zeros());
    }

    #[test]
    fn sign_is_the_force_on_the_environment() {
        // Constant 10 N of the table on the tool (+z) gives F_d = -10 N z.
        let mut h = Harness::with_defaults::<ForceRbfBlock>(DT);
        for _ in 0..10_000 {
            let phi = (W * h.time()) % TAU;
            h.set_f64("Phi", phi).set_vec3("F_c", Vector3::new(0.0, 0.0, 10.0)).tick();
        }
        h.set_f64("Phi", 2.0).output();
        assert!((h.vec3("F_d") - Vector3::new(0.0, 0.0, -10.0)).norm() < 1e-3, "{}", h.vec3("F_d"));
    }

    #[test]
    fn rejects_bad_parameters() {
        let ctx = BuildCtx::new(DT, ".");
        let e = ForceRbfBlock::build(ForceRbfParams { lambda: 0.0, ..Default::default() }, &ctx);
        assert_eq!(e.err().and_then(|e| e.param).as_deref(), Some("lambda"));
        let e = ForceRbfBlock::build(ForceRbfParams { h: -1.0, ..Default::default() }, &ctx);
        assert_eq!(e.err().and_then(|e| e.param).as_deref(), Some("h"));
    }
}
