//! `automation_level`: the automation level `kappa` in [0, 1], eqs. (3)-(4).
//!
//! ```text
//! dkappa/dt = max(kappa_r, 0)  if kappa = 0
//!             kappa_r          if 0 < kappa < 1                      eq. (3)
//!             min(kappa_r, 0)  if kappa = 1,        kappa(0) = 0
//! kappa_r = (kappa / f_r + f_min) (1 - |R^T S R p~| / lambda_1 - |F_h|^3 / lambda_2)   eq. (4)
//! ```
//!
//! with the tracking error `p~ = p_d - p` projected on the surface plane by
//! `R^T S R`, `S = diag(1, 1, 0)` (an error along the normal is the force
//! direction's business and does not count), and `F_h` the operator's force.
//!
//! # Behaviour
//! - With no error and no operator force, `kappa` grows like
//!   `kappa(t) = (kappa0 + f_r f_min) e^{t / f_r} - f_r f_min`: from 0 it
//!   reaches 1 after `f_r ln((1 + f_r f_min) / (f_r f_min)) = ln(101) = 4.615 s`
//!   at the paper's values.
//! - A force of `|F_h|` above `lambda_2^(1/3) = 20 N` (or an in-plane error
//!   above `lambda_1 = 2 cm`) makes the bracket negative. A 30 N grab gives
//!   `1 - 27000 / 8000 = -2.375`: from 1, `kappa` halves in
//!   `ln(1.01 / 0.51) / 2.375 = 0.288 s` and reaches 0 after
//!   `ln(101) / 2.375 = 1.94 s` if the force is held.
//! - While `pause` is true `kappa` is held (not forgotten): the paper's pause
//!   (Sec. III), `hold` from the task supervisor.
//!
//! # lambda_1 relative to the pattern (a deviation from the printed eq. (4))
//! The paper's `lambda_1 = 2 cm` is half the radius of its 8 cm circle. A 3 cm circle
//! (radius 1.5 cm) then tolerates an error larger than the pattern and `kappa` rises
//! before the path is learned. Here `lambda_1` is at most `lambda_1_rel` (0.5) times the
//! pattern's RMS radius, the RMS distance of `p_d` from its running mean over `size_tau`
//! (5 s; frozen during `pause`), and at least 1 mm: 2 cm for the paper's circle and
//! figure-8, 0.75 cm for the 3 cm circle. `lambda_1_rel = 0` is the printed form.
//! `force_in_plane` (off by default) lets eq. (4) see only the operator force's in-plane
//! part, as the error (README: deviations, the 20 N demonstration).
//!
//! # Integration
//! Over a tick the inputs are held, so eq. (4) is linear in `kappa`:
//! with `a` the bracket, `kappa + f_r f_min` grows exactly like
//! `e^{a t / f_r}`. Its sign does not change within the tick, so eq. (3)'s
//! saturation is the clamp of that exact solution to [0, 1]: `kappa` reaches
//! exactly 0 and 1 and stays there while the rate pushes outwards.
//!
//! # Ports
//! | port | dir | type | unit | feedthrough |
//! |---|---|---|---|---|
//! | `p_d` | in | `vec3` | m | no (desired position, rotated: `p'_d`) |
//! | `p` | in | `vec3` | m | no (tool tip position) |
//! | `F_h` | in | `vec3` | N | no (operator's force) |
//! | `R` | in | `mat3` | 1 | no (base to task rotation, third row `n_c^T`) |
//! | `pause` | in | `bool` | | no (hold `kappa`) |
//! | `kappa` | out | `f64` | 1 | automation level |
//! | `kappa_r` | out | `f64` | 1/s | eq. (4) at the output's `kappa` and the previous tick's inputs (zero inputs before the first update) |
//!
//! # Parameters
//! See [`AutomationLevelParams`]: `f_r = 1 s`, `f_min = 0.01 /s`,
//! `lambda_1 = 0.02 m`, `lambda_2 = 8000 N^3` (Sec. III), `kappa0 = 0`.

use nalgebra::{Matrix3, Vector3};
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// Constants of eq. (4) (validated by the block).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AutomationLevelConfig {
    /// Scaling term `f_r` (s).
    pub f_r: f64,
    /// Minimum rate factor `f_min` (1/s).
    pub f_min: f64,
    /// Tracking-error threshold `lambda_1` (m).
    pub lambda_1: f64,
    /// Force threshold `lambda_2` (N^3).
    pub lambda_2: f64,
    /// `lambda_1` at most this fraction of the pattern's RMS radius (0: the absolute `lambda_1`).
    pub lambda_1_rel: f64,
    /// Time constant of the pattern's RMS radius estimate (s).
    pub size_tau: f64,
    /// Eq. (4) sees the operator force projected on the plane (`R^T S R F_h`), as the error.
    pub force_in_plane: bool,
}

/// The in-plane tracking error `R^T S R p~`, `S = diag(1, 1, 0)` (eq. (4)).
pub fn plane_error(r: &Matrix3<f64>, p_tilde: &Vector3<f64>) -> Vector3<f64> {
    let mut task = r * p_tilde;
    task.z = 0.0; // S
    r.transpose() * task
}

/// The pure core: `kappa` and eqs. (3)-(4).
#[derive(Clone, Debug)]
pub struct AutomationLevel {
    cfg: AutomationLevelConfig,
    kappa: f64,
    kappa_r: f64,
    /// Running mean and mean square distance of `p_d` (the pattern's size).
    mean: Vector3<f64>,
    msq: f64,
    started: bool,
}

impl AutomationLevel {
    /// Starts at `kappa0` (clamped to [0, 1]); `kappa_r` is eq. (4) with zero error and force.
    pub fn new(cfg: AutomationLevelConfig, kappa0: f64) -> Self {
        let kappa = kappa0.clamp(0.0, 1.0);
        Self { cfg, kappa, kappa_r: Self::rate(&cfg, kappa, 1.0), mean: Vector3::zeros(), msq: 0.0, started: false }
    }

    /// The bracket of eq. (4): `1 - |e| / lambda_1 - |F_h|^3 / lambda_2`, from the
    /// in-plane error norm `e` (m), the force norm `f_h` (N) and the threshold `lambda_1` (m).
    pub fn bracket(cfg: &AutomationLevelConfig, e: f64, f_h: f64, lambda_1: f64) -> f64 {
        1.0 - e / lambda_1 - f_h * f_h * f_h / cfg.lambda_2
    }

    /// The RMS distance of the desired path `p_d` from its running mean (m): the pattern's
    /// size, `r` for a circle of radius `r` (exponential averages over `size_tau`).
    pub fn pattern_size(&self) -> f64 {
        self.msq.max(0.0).sqrt()
    }

    /// `lambda_1` of this tick: `min(lambda_1, lambda_1_rel * size)`, at least 1 mm.
    pub fn lambda_1(&self) -> f64 {
        if self.cfg.lambda_1_rel > 0.0 {
            self.cfg.lambda_1.min(self.cfg.lambda_1_rel * self.pattern_size()).max(1e-3)
        } else {
            self.cfg.lambda_1
        }
    }

    fn track_size(&mut self, p_d: &Vector3<f64>, dt: f64) {
        if !self.started {
            self.mean = *p_d;
            self.started = true;
        }
        let w = (dt / self.cfg.size_tau).min(1.0);
        self.mean += w * (p_d - self.mean);
        self.msq += w * ((p_d - self.mean).norm_squared() - self.msq);
    }

    /// `kappa_r` of eq. (4) for a level `kappa` and a bracket value `a`.
    pub fn rate(cfg: &AutomationLevelConfig, kappa: f64, a: f64) -> f64 {
        (kappa / cfg.f_r + cfg.f_min) * a
    }

    /// Advances by `dt` (s) with the tracking error `p_tilde = p_d - p` (m), the
    /// operator force `f_h` (N) and the task frame `r`, held over the step;
    /// `kappa` is held while `pause`.
    pub fn step(&mut self, p_tilde: &Vector3<f64>, f_h: &Vector3<f64>, r: &Matrix3<f64>, pause: bool, dt: f64) {
        let f_h = if self.cfg.force_in_plane { plane_error(r, f_h).norm() } else { f_h.norm() };
        let a = Self::bracket(&self.cfg, plane_error(r, p_tilde).norm(), f_h, self.lambda_1()); // eq. (4)
        if !pause && !a.is_nan() {
            // eq. (4) is linear in kappa: kappa + f_r f_min grows like e^{a t / f_r}, exactly.
            let offset = self.cfg.f_r * self.cfg.f_min;
            let next = (self.kappa + offset) * (a * dt / self.cfg.f_r).exp() - offset;
            self.kappa = next.clamp(0.0, 1.0); // eq. (3): saturation at 0 and 1
        }
        self.kappa_r = Self::rate(&self.cfg, self.kappa, a);
    }

    /// The automation level `kappa`.
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// `kappa_r` (1/s) of the last step: eq. (4) at the current `kappa` and the step's inputs.
    pub fn kappa_r(&self) -> f64 {
        self.kappa_r
    }
}

params! {
    /// Parameters of [`AutomationLevelBlock`].
    pub struct AutomationLevelParams {
        /// Scaling term f_r of eq. (4) (paper Sec. III: 1).
        f_r: f64 = 1.0, "s";
        /// Minimum rate factor f_min of eq. (4), > 0 so kappa can leave 0 (paper Sec. III: 0.01).
        f_min: f64 = 0.01, "1/s";
        /// In-plane tracking-error threshold lambda_1 of eq. (4) (paper Sec. III: 0.02 m).
        lambda_1: f64 = 0.02, "m";
        /// Operator-force threshold lambda_2 of eq. (4) (paper Sec. III: (20 N)^3).
        lambda_2: f64 = 8000.0, "N^3";
        /// Initial level kappa(0) (paper: 0; set it for tests or diagrams with a fixed level).
        kappa0: f64 = 0.0, "1";
        /// lambda_1 is at most this fraction of the pattern's RMS radius (the RMS distance of
        /// p_d from its mean): 0.5 keeps the paper's 2 cm for its 8 cm circle and scales it
        /// down for smaller patterns. 0: the absolute lambda_1 (printed form).
        lambda_1_rel: f64 = 0.5, "1";
        /// Time constant of the running pattern-size estimate.
        size_tau: f64 = 5.0, "s";
        /// Eq. (4)'s |F_h| is the operator force's in-plane part (as the error): the pressing
        /// force is the demonstrated F_d, not a disagreement (a person pressing 20 N makes the
        /// printed bracket <= 0 for ever). Off by default: measured on the envelope it lets
        /// kappa rise before Omega has settled (README: deviations). false: the printed |F_h|.
        force_in_plane: bool = false, "";
    }
}

/// `automation_level` block: the thin wrapper of [`AutomationLevel`]; see the module doc.
pub struct AutomationLevelBlock {
    core: AutomationLevel,
}

const P_D: usize = 0;
const P: usize = 1;
const F_H: usize = 2;
const R: usize = 3;
const PAUSE: usize = 4;

const KAPPA: usize = 0;
const KAPPA_R: usize = 1;

impl BlockKind for AutomationLevelBlock {
    const KIND: &'static str = "automation_level";
    const SUMMARY: &'static str = "automation level kappa from tracking error and operator force, eqs. (3)-(4)";
    type Params = AutomationLevelParams;

    fn build(p: AutomationLevelParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        let cfg = AutomationLevelConfig {
            f_r: check::positive("f_r", p.f_r)?,
            f_min: check::positive("f_min", p.f_min)?,
            lambda_1: check::positive("lambda_1", p.lambda_1)?,
            lambda_2: check::positive("lambda_2", p.lambda_2)?,
            lambda_1_rel: check::non_negative("lambda_1_rel", p.lambda_1_rel)?,
            size_tau: check::positive("size_tau", p.size_tau)?,
            force_in_plane: p.force_in_plane,
        };
        let kappa0 = check::in_range("kappa0", p.kappa0, 0.0, 1.0)?;
        Ok(Self { core: AutomationLevel::new(cfg, kappa0) })
    }
}

impl Block for AutomationLevelBlock {
    fn inputs(&self) -> Vec<InputPort> {
        vec![
            InputPort::state("p_d", PortType::Vec3, "m", "desired position (rotated, p'_d)"),
            InputPort::state("p", PortType::Vec3, "m", "tool tip position"),
            InputPort::state("F_h", PortType::Vec3, "N", "operator's force"),
            InputPort::state("R", PortType::Mat3, "1", "base to task rotation, third row n_c^T"),
            InputPort::state("pause", PortType::Bool, "", "hold kappa"),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![
            OutputPort::new("kappa", PortType::F64, "1", "automation level in [0, 1]"),
            OutputPort::new("kappa_r", PortType::F64, "1/s", "rate of eq. (4)"),
        ]
    }

    fn output(&mut self, _tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        y.set_f64(KAPPA, self.core.kappa());
        y.set_f64(KAPPA_R, self.core.kappa_r());
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        let p_tilde = u.vec3(P_D) - u.vec3(P);
        if !u.bool(PAUSE) {
            self.core.track_size(&u.vec3(P_D), tick.dt);
        }
        self.core.step(&p_tilde, &u.vec3(F_H), &u.mat3(R), u.bool(PAUSE), tick.dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::estimation::rotation::task_frame;
    use pa_graph_engine::Harness;
    use std::f64::consts::TAU;

    const DT: f64 = 0.001;

    /// The printed eq. (4): absolute lambda_1, the whole |F_h|.
    fn printed() -> AutomationLevelParams {
        AutomationLevelParams { lambda_1_rel: 0.0, force_in_plane: false, ..Default::default() }
    }

    fn harness(kappa0: f64) -> Harness {
        Harness::with_params::<AutomationLevelBlock>(AutomationLevelParams { kappa0, ..printed() }, DT)
    }

    /// With `force_in_plane` the pressing force (along n) does not count, the in-plane one
    /// does (by default, as printed, both count); with the default `lambda_1_rel` a 1.5 cm
    /// circle shrinks lambda_1 to 0.75 cm, so a 0.5 cm error gives a bracket of 1/3.
    #[test]
    fn pressing_does_not_count_and_lambda_1_follows_the_pattern_size() {
        let table = task_frame(&Vector3::new(0.0, 0.0, -1.0));
        let p = AutomationLevelParams { kappa0: 0.5, force_in_plane: true, ..Default::default() };
        let mut h = Harness::with_params::<AutomationLevelBlock>(p, DT);
        h.set_mat3("R", &table).set_vec3("F_h", Vector3::new(0.0, 0.0, 30.0));
        let (r, w) = (0.015, TAU / 3.0);
        let mut t = 0.0;
        while t < 30.0 {
            let c = Vector3::new(0.5 + r * (w * t).cos(), r * (w * t).sin(), 0.3);
            h.set_vec3("p_d", c).set_vec3("p", c - Vector3::new(0.005, 0.0, 0.0)).tick();
            t += DT;
        }
        h.output();
        // kappa_r = (kappa + 0.01) (1 - 0.005 / 0.0075): positive although |F_h| = 30 N.
        let expected = (h.f64("kappa") + 0.01) * (1.0 - 0.005 / 0.0075);
        assert!((h.f64("kappa_r") - expected).abs() < 0.02 * expected, "{} vs {expected}", h.f64("kappa_r"));
        // 30 N in the plane makes it negative.
        h.set_vec3("F_h", Vector3::new(30.0, 0.0, 0.0)).tick();
        assert!(h.output().f64("kappa_r") < 0.0);
        // The default (printed |F_h|): 30 N of pressing makes it negative too.
        let p = AutomationLevelParams { kappa0: 0.5, ..Default::default() };
        let mut d = Harness::with_params::<AutomationLevelBlock>(p, DT);
        d.set_mat3("R", &table).set_vec3("F_h", Vector3::new(0.0, 0.0, 30.0)).tick();
        assert!(d.output().f64("kappa_r") < 0.0);
    }

    /// Analytic solution of eq. (4) with a constant bracket `a` before saturation.
    fn analytic(kappa0: f64, a: f64, f_r: f64, f_min: f64, t: f64) -> f64 {
        (kappa0 + f_r * f_min) * (a * t / f_r).exp() - f_r * f_min
    }

    /// Zero error and force: kappa(t) = 0.01 (e^t - 1) tick by tick, 1 exactly from
    /// t* = ln(101) = 4.6151 s on. An error along the normal does not count.
    #[test]
    fn rises_like_the_analytic_solution() {
        let t_star = 101f64.ln();
        let table = task_frame(&Vector3::new(0.0, 0.0, -1.0));
        for normal_error in [0.0, 0.05] {
            let mut h = harness(0.0);
            h.set_mat3("R", &table).set_vec3("p_d", Vector3::new(0.4, 0.0, 0.1 - normal_error));
            h.set_vec3("p", Vector3::new(0.4, 0.0, 0.1));
            let mut first_one = None;
            for k in 0..6000 {
                h.tick();
                h.output();
                let t = (k + 1) as f64 * DT;
                let kappa = h.f64("kappa");
                if t < t_star {
                    let exact = analytic(0.0, 1.0, 1.0, 0.01, t);
                    assert!((kappa - exact).abs() < 1e-12, "t={t}: {kappa} vs {exact}");
                } else {
                    assert_eq!(kappa, 1.0, "t={t}");
                    first_one.get_or_insert(t);
                }
            }
            let first_one = first_one.unwrap_or(f64::NAN);
            eprintln!("kappa = 1 from t = {first_one:.3} s (t* = {t_star:.4} s)");
            assert!(first_one - t_star < DT + 1e-9);
            assert!((h.f64("kappa_r") - 1.01).abs() < 1e-12, "kappa_r = (1/f_r + f_min) at kappa = 1");
        }
    }

    /// Other constants and a start above 0; an in-plane error halves the bracket.
    #[test]
    fn rise_follows_f_r_kappa0_and_the_in_plane_error() {
        let p = AutomationLevelParams { f_r: 2.0, f_min: 0.05, kappa0: 0.2, ..printed() };
        let n = Vector3::new(0.3, -0.5, -0.8).normalize();
        let r = task_frame(&n);
        let in_plane = r.row(0).transpose() * 0.01; // 1 cm: bracket 1 - 0.01/0.02 = 0.5
        let mut h = Harness::with_params::<AutomationLevelBlock>(p, DT);
        h.set_mat3("R", &r).set_vec3("p_d", in_plane + 0.3 * n).set_vec3("p", Vector3::zeros());
        for k in 1..=3000 {
            h.tick();
            let t = k as f64 * DT;
            h.output();
            let exact = analytic(0.2, 0.5, 2.0, 0.05, t).min(1.0);
            assert!((h.f64("kappa") - exact).abs() < 1e-12, "t={t}");
        }
    }

    /// From kappa = 1, a 30 N grab (bracket 1 - 27000/8000 = -2.375): 0.5 after 0.288 s,
    /// 0 after 1.943 s if held; a 0.2 s spike leaves 1.01 e^{-0.475} - 0.01 = 0.618.
    #[test]
    fn drops_fast_on_a_30_n_force() {
        let a = 1.0 - 27_000.0 / 8000.0;
        let to_half = (1.01f64 / 0.51).ln() / -a;
        let to_zero = 101f64.ln() / -a;
        let force: Vector3<f64> = Vector3::new(12.0, -18.0, 20.78460969082653); // |F_h| = 30 N, oblique
        assert!((force.norm() - 30.0).abs() < 1e-12);
        let mut h = harness(1.0);
        h.set_vec3("F_h", force);
        let (mut half, mut zero) = (None, None);
        for k in 1..=2500 {
            h.tick();
            h.output();
            let t = k as f64 * DT;
            let kappa = h.f64("kappa");
            if t < to_zero {
                assert!((kappa - analytic(1.0, a, 1.0, 0.01, t)).abs() < 1e-12, "t={t}");
            } else {
                assert_eq!(kappa, 0.0);
            }
            if kappa <= 0.5 {
                half.get_or_insert(t);
            }
            if kappa == 0.0 {
                zero.get_or_insert(t);
            }
        }
        let (half, zero) = (half.unwrap_or(f64::NAN), zero.unwrap_or(f64::NAN));
        eprintln!("30 N: kappa 0.5 at {half:.3} s (analytic {to_half:.4}), 0 at {zero:.3} s (analytic {to_zero:.4})");
        assert!(half >= to_half && half - to_half < DT + 1e-9);
        assert!(zero >= to_zero && zero - to_zero < DT + 1e-9);
        // A 0.2 s spike.
        let mut h = harness(1.0);
        h.set_vec3("F_h", force).run(200);
        h.set_vec3("F_h", Vector3::zeros()).output();
        let exact = 1.01 * (-0.475f64).exp() - 0.01;
        eprintln!("0.2 s spike of 30 N: kappa {:.4} (analytic {exact:.4})", h.f64("kappa"));
        assert!((h.f64("kappa") - exact).abs() < 1e-12);
    }

    /// Random inputs: kappa never leaves [0, 1] and sits exactly on both ends.
    #[test]
    fn stays_in_the_unit_interval() {
        let mut h = harness(0.0);
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut at_zero, mut at_one) = (0, 0);
        let (mut force, mut next_change) = (0.0, 0);
        for k in 0..200_000 {
            if k == next_change {
                force = if rnd() < 0.4 { 40.0 * rnd() } else { 0.0 };
                next_change += 1000 + (9000.0 * rnd()) as usize;
            }
            let err = Vector3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 0.01;
            h.set_vec3("p_d", err).set_vec3("F_h", Vector3::new(force, 0.0, 0.0)).tick();
            let kappa = h.f64("kappa");
            assert!((0.0..=1.0).contains(&kappa), "kappa = {kappa}");
            at_zero += (kappa == 0.0) as usize;
            at_one += (kappa == 1.0) as usize;
        }
        eprintln!("random inputs: kappa exactly 0 on {at_zero} ticks, exactly 1 on {at_one} ticks");
        assert!(at_zero > 1000 && at_one > 1000, "ends reached {at_zero} / {at_one} times");
    }

    /// While `pause` is true kappa is held, whatever the force; then it resumes.
    #[test]
    fn held_during_pause() {
        let mut h = harness(0.0);
        h.run(3000);
        h.output();
        let held = h.f64("kappa");
        assert!((held - analytic(0.0, 1.0, 1.0, 0.01, 3.0)).abs() < 1e-12);
        h.set_bool("pause", true).set_vec3("F_h", Vector3::new(0.0, 0.0, 50.0)).set_vec3("p_d", Vector3::x());
        for _ in 0..2000 {
            h.tick();
            assert_eq!(h.f64("kappa"), held);
        }
        h.output();
        assert_eq!(h.f64("kappa"), held);
        assert!(h.f64("kappa_r") < 0.0, "kappa_r still reports eq. (4)");
        h.set_bool("pause", false).set_vec3("F_h", Vector3::zeros()).set_vec3("p_d", Vector3::zeros()).run(1000);
        h.output();
        assert!((h.f64("kappa") - analytic(0.0, 1.0, 1.0, 0.01, 4.0)).abs() < 1e-12);
    }

    #[test]
    fn plane_error_drops_the_normal_component() {
        let n = Vector3::new(0.3, -0.5, -0.8).normalize();
        let e = Vector3::new(0.1, 0.2, -0.3);
        let expected = e - n * n.dot(&e);
        assert!((plane_error(&task_frame(&n), &e) - expected).norm() < 1e-15);
    }

    #[test]
    fn rejects_bad_parameters() {
        let ctx = BuildCtx::new(DT, ".");
        let bad = [
            ("f_r", AutomationLevelParams { f_r: 0.0, ..Default::default() }),
            ("f_min", AutomationLevelParams { f_min: -0.01, ..Default::default() }),
            ("lambda_1", AutomationLevelParams { lambda_1: f64::NAN, ..Default::default() }),
            ("lambda_2", AutomationLevelParams { lambda_2: f64::INFINITY, ..Default::default() }),
            ("kappa0", AutomationLevelParams { kappa0: 1.5, ..Default::default() }),
        ];
        for (name, p) in bad {
            let e = AutomationLevelBlock::build(p, &ctx).err().expect(name);
            assert_eq!(e.param.as_deref(), Some(name));
        }
    }
}
