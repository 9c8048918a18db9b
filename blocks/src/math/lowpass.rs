//! `lowpass`: a first-order low-pass filter with exact discretisation.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u` | in | `type` | **no** (read in update) |
//! | `y` | out | `type` | |
//!
//! The continuous filter `tau dy/dt = u - y` (gain 1 at DC, corner at
//! `1/tau` rad/s) discretised exactly for an input held over each tick (zero-order hold),
//! so the step response is `1 - e^{-t/tau}` at every sample whatever `dt`.
//! The output depends on the state only, so a `lowpass` also closes loops.
//!
//! Parameters: `tau` (s, default 0.1, > 0; a number or one per element);
//! `initial` (`y` at tick 0, default 0; a number or one per element);
//! `type`/`width`: port type, default `f64` (see [`super::signal_type`]).
//!
//! Equations: `y[k] = x[k]`, `x[k+1] = x[k] + a (u[k] - x[k])`,
//! `a = 1 - e^{-dt/tau}`, `x[0] = initial`.
//!
//! The same filter written inside other blocks (the person's felt force in `operator`, the
//! supervisor's first touch, the normal estimator's contact force) uses the pure helpers
//! [`weight`] and [`step`], one formula for all.

use super::signal_type::{signal_type, Family, ScalarOrList};
use pa_graph_engine::kernel::{Code, Lowered};
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The weight `a = 1 - e^{-dt/tau}` of one tick's input in a first-order low-pass of time
/// constant `tau` (s, > 0) at tick period `dt` (s): the exact discretisation for an input
/// held over the tick. Compute it once (at build), not per tick. (The [`Lowpass`] block core
/// computes the same weight as `-expm1(-dt/tau)`, which can differ in the last bit; each keeps
/// its own so that recordings stay bit-identical.)
pub fn weight(dt: f64, tau: f64) -> f64 {
    1.0 - (-dt / tau).exp()
}

/// One step of the first-order low-pass: `x + (u - x) a`, for `f64` or a vector (element-wise),
/// with `a` from [`weight`].
#[inline]
pub fn step<T>(x: T, u: T, a: f64) -> T
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Sub<Output = T> + std::ops::Mul<f64, Output = T>,
{
    x + (u - x) * a
}

/// The pure core: element-wise first-order low-pass filters.
#[derive(Clone, Debug, PartialEq)]
pub struct Lowpass {
    /// Per-element blend factor `a = 1 - e^{-dt/tau}`.
    pub a: Vec<f64>,
    /// State (the output).
    pub x: Vec<f64>,
}

impl Lowpass {
    /// Filters with time constants `tau` (s, > 0) at tick period `dt` (s), from `x0`.
    pub fn new(tau: &[f64], dt: f64, x0: Vec<f64>) -> Self {
        Self { a: tau.iter().map(|t| -(-dt / t).exp_m1()).collect(), x: x0 }
    }

    /// `x[k+1] = x[k] + a (u[k] - x[k])`.
    pub fn update(&mut self, u: &[f64]) {
        for ((x, a), u) in self.x.iter_mut().zip(&self.a).zip(u) {
            *x = step(*x, *u, *a);
        }
    }
}

params! {
    /// Parameters of [`LowpassBlock`].
    pub struct LowpassParams {
        /// Time constant: one number, or one per element.
        tau: ScalarOrList = ScalarOrList::Scalar(0.1), "s";
        /// Output at tick 0: one number, or one per element.
        initial: ScalarOrList = ScalarOrList::Scalar(0.0), "";
        /// Port type: `f64`, `vec3`, `vec6` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `lowpass` block (see the module doc).
pub struct LowpassBlock {
    core: Lowpass,
    ty: PortType,
}

impl BlockKind for LowpassBlock {
    const KIND: &'static str = "lowpass";
    const SUMMARY: &'static str = "first-order low-pass, tau dy/dt = u - y (exact discretisation)";
    type Params = LowpassParams;

    fn build(p: LowpassParams, ctx: &BuildCtx) -> Result<Self, ParamError> {
        let ty = signal_type(&p.r#type, p.width, Family::Real)?;
        let tau = p.tau.positive("tau", ty.width())?;
        let x0 = p.initial.finite("initial", ty.width())?;
        Ok(Self { core: Lowpass::new(&tau, ctx.dt, x0), ty })
    }
}

impl Block for LowpassBlock {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::state("u", self.ty, "", "input")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "filtered input")]
    }

    fn output(&mut self, _tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        y.set_slice(0, &self.core.x);
    }

    fn update(&mut self, _tick: &Tick, u: &Inputs) {
        self.core.update(u.slice(0));
    }

    fn lower(&self) -> Option<Lowered> {
        let (mut output, mut update) = (Code::default(), Code::default());
        for (e, a) in self.core.a.iter().enumerate() {
            let x = output.state(e);
            output.output(0, e, x);
            let (x, a, u) = (update.state(e), update.konst(*a), update.input(0, e));
            let d = update.sub(u, x);
            let step = update.mul(a, d);
            let next = update.add(x, step);
            update.set_state(e, next);
        }
        Some(Lowered { state: self.core.x.clone(), output, update })
    }
}

#[cfg(test)]
mod tests {
    use super::super::signal_type::testing::{blamed, yaml};
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn step_response_is_exact_at_the_samples() {
        for (tau, dt) in [(0.1, 0.001), (0.05, 0.01), (0.002, 0.01)] {
            let mut h =
                Harness::with_params::<LowpassBlock>(LowpassParams { tau: tau.into(), ..Default::default() }, dt);
            assert!(!h.input_ports()[0].feedthrough);
            h.set_f64("u", 1.0);
            let mut worst: f64 = 0.0;
            for k in 0..2000 {
                let want = 1.0 - (-(k as f64) * dt / tau).exp();
                worst = worst.max((h.tick().f64("y") - want).abs());
            }
            eprintln!("lowpass step, tau {tau}, dt {dt}: worst error {worst:e}");
            assert!(worst < 1e-12, "tau {tau}, dt {dt}: worst error {worst:e}");
        }
    }

    #[test]
    fn per_element_time_constants_and_initial_value() {
        let dt = 0.001;
        let mut h = Harness::with_params::<LowpassBlock>(
            yaml::<LowpassBlock>("{tau: [0.01, 0.1, 1], initial: 2, type: vec3}"),
            dt,
        );
        h.set("u", &[-1.0, 0.0, 5.0]);
        for k in 0..500 {
            let t = k as f64 * dt;
            let y = h.tick().vec3("y");
            for (i, (tau, u)) in [(0.01, -1.0), (0.1, 0.0), (1.0, 5.0)].into_iter().enumerate() {
                let want = u + (2.0 - u) * (-t / tau).exp();
                assert!((y[i] - want).abs() < 1e-12, "tick {k}, element {i}: {} vs {want}", y[i]);
            }
        }
    }

    #[test]
    fn the_shared_step_is_the_filter_written_inline() {
        // The helpers reproduce the inline form `x += (u - x) (1 - exp(-dt / tau))` bit for
        // bit, on scalars and on vectors, and converge to a held input as the exact filter.
        let (dt, tau) = (0.001, 0.05);
        let a = weight(dt, tau);
        assert_eq!(a.to_bits(), (1.0 - (-dt / tau).exp()).to_bits());
        let (mut x, mut inline) = (0.3_f64, 0.3_f64);
        let (mut v, mut v_inline) = (nalgebra::Vector3::new(1.0, -2.0, 0.5), nalgebra::Vector3::new(1.0, -2.0, 0.5));
        for k in 0..3000 {
            let u = (k as f64 * 0.0137).sin() * 7.0 + 10.0;
            let w = nalgebra::Vector3::new(u, -u, 0.25 * u);
            x = step(x, u, a);
            inline += (u - inline) * (1.0 - (-dt / tau).exp());
            v = step(v, w, a);
            v_inline += (w - v_inline) * (1.0 - (-dt / tau).exp());
            assert_eq!(x.to_bits(), inline.to_bits(), "tick {k}");
            assert_eq!(v, v_inline, "tick {k}");
        }
        let mut y = 0.0;
        for k in 1..=200 {
            y = step(y, 1.0, a);
            assert!((y - (1.0 - (-(k as f64) * dt / tau).exp())).abs() < 1e-12);
        }
    }

    #[test]
    fn rejects_bad_time_constants() {
        assert_eq!(blamed::<LowpassBlock>(yaml::<LowpassBlock>("tau: 0")), "tau");
        assert_eq!(blamed::<LowpassBlock>(yaml::<LowpassBlock>("tau: -1")), "tau");
        assert_eq!(blamed::<LowpassBlock>(yaml::<LowpassBlock>("tau: .nan")), "tau");
        assert_eq!(blamed::<LowpassBlock>(yaml::<LowpassBlock>("{tau: [1, 0.1], type: vec3}")), "tau");
        assert_eq!(blamed::<LowpassBlock>(yaml::<LowpassBlock>("initial: .inf")), "initial");
    }
}
