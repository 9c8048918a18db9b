//! `integrator`: a discrete integrator, forward Euler or trapezoidal.
//!
//! | port | dir | type | feedthrough |
//! |---|---|---|---|
//! | `u` | in | `type` | **no** with `euler` (read in update); yes with `trapezoidal` |
//! | `y` | out | `type` | |
//!
//! Parameters: `method` (default `euler`): `euler` or `trapezoidal`;
//! `initial` (`y` at tick 0, default 0; a number or one per element);
//! `type`/`width`: port type, default `f64` (see [`super::signal_type`]).
//!
//! Equations, with `y[0] = initial`:
//! - `euler` (forward Euler): `y[k+1] = y[k] + dt u[k]`. The output depends on
//!   the state only, so this integrator closes loops. Exact for a constant input.
//! - `trapezoidal`: `y[k+1] = y[k] + dt/2 (u[k] + u[k+1])`. The output at tick
//!   `k+1` uses that tick's input (feedthrough). Exact for a ramp input.

use super::signal_type::{signal_type, Family, ScalarOrList};
use pa_graph_engine::kernel::{Code, Lowered, V};
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The integration rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Forward Euler: `y[k+1] = y[k] + dt u[k]`.
    Euler,
    /// Trapezoidal rule: `y[k+1] = y[k] + dt/2 (u[k] + u[k+1])`.
    Trapezoidal,
}

/// The pure core: element-wise discrete integrators.
#[derive(Clone, Debug, PartialEq)]
pub struct Integrator {
    /// The rule.
    pub method: Method,
    /// Output of the previous tick (before tick 0: the initial value).
    pub y: Vec<f64>,
    /// Input of the previous tick (trapezoidal only).
    pub u_prev: Vec<f64>,
    /// Whether a tick has been integrated yet.
    pub started: bool,
}

impl Integrator {
    /// An integrator starting at `y0`.
    pub fn new(method: Method, y0: Vec<f64>) -> Self {
        let u_prev = vec![0.0; y0.len()];
        Self { method, y: y0, u_prev, started: false }
    }

    /// Writes the output of the current tick, given its input `u` (read by
    /// the trapezoidal rule only) and the tick period `dt` (s).
    pub fn output(&self, u: &[f64], dt: f64, y: &mut [f64]) {
        y.copy_from_slice(&self.y);
        if self.method == Method::Trapezoidal && self.started {
            for ((yi, up), ui) in y.iter_mut().zip(&self.u_prev).zip(u) {
                *yi += 0.5 * dt * (up + ui);
            }
        }
    }

    /// Advances by one tick with input `u` of this tick.
    pub fn update(&mut self, u: &[f64], dt: f64) {
        match self.method {
            Method::Euler => {
                for (yi, ui) in self.y.iter_mut().zip(u) {
                    *yi += dt * ui;
                }
            }
            Method::Trapezoidal => {
                if self.started {
                    for ((yi, up), ui) in self.y.iter_mut().zip(&self.u_prev).zip(u) {
                        *yi += 0.5 * dt * (up + ui);
                    }
                }
                self.u_prev.copy_from_slice(u);
            }
        }
        self.started = true;
    }

    /// The same two phases as straight-line code at tick period `dt`. State
    /// slots: `y` (n), then `u_prev` (n), then `started` (1 or 0).
    pub fn lower(&self, dt: f64) -> Lowered {
        let n = self.y.len();
        let started = if self.started { 1.0 } else { 0.0 };
        let state = [&self.y[..], &self.u_prev[..], &[started]].concat();
        let (mut output, mut update) = (Code::default(), Code::default());
        // `y + 0.5 dt (u_prev + u)` if started, else `y` (the trapezoid of eq. above).
        let trapezoid = |c: &mut Code, e: usize| -> V {
            let (y, up, u, h) = (c.state(e), c.state(n + e), c.input(0, e), c.konst(0.5 * dt));
            let s = c.add(up, u);
            let area = c.mul(h, s);
            let stepped = c.add(y, area);
            let (half, flag) = (c.konst(0.5), c.state(2 * n));
            c.select_lt(half, flag, stepped, y)
        };
        for e in 0..n {
            let y = match self.method {
                Method::Euler => output.state(e),
                Method::Trapezoidal => trapezoid(&mut output, e),
            };
            output.output(0, e, y);
            match self.method {
                Method::Euler => {
                    let (y, k, u) = (update.state(e), update.konst(dt), update.input(0, e));
                    let area = update.mul(k, u);
                    let next = update.add(y, area);
                    update.set_state(e, next);
                }
                Method::Trapezoidal => {
                    let next = trapezoid(&mut update, e);
                    update.set_state(e, next);
                    let u = update.input(0, e);
                    update.set_state(n + e, u);
                }
            }
        }
        let one = update.konst(1.0);
        update.set_state(2 * n, one);
        Lowered { state, output, update }
    }
}

params! {
    /// Parameters of [`IntegratorBlock`].
    pub struct IntegratorParams {
        /// Rule: `euler` (forward Euler, not feedthrough) or `trapezoidal` (feedthrough).
        method: String = "euler".into(), "";
        /// Output at tick 0: one number, or one per element.
        initial: ScalarOrList = ScalarOrList::Scalar(0.0), "";
        /// Port type: `f64`, `vec3`, `vec6` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
    }
}

/// `integrator` block (see the module doc).
pub struct IntegratorBlock {
    core: Integrator,
    ty: PortType,
    dt: f64,
}

impl BlockKind for IntegratorBlock {
    const KIND: &'static str = "integrator";
    const SUMMARY: &'static str = "y = initial + integral of u (forward Euler or trapezoidal)";
    type Params = IntegratorParams;

    fn build(p: IntegratorParams, ctx: &BuildCtx) -> Result<Self, ParamError> {
        let method = match p.method.as_str() {
            "euler" => Method::Euler,
            "trapezoidal" => Method::Trapezoidal,
            m => return Err(ParamError::new("method", format!("must be `euler` or `trapezoidal`, got `{m}`"))),
        };
        let ty = signal_type(&p.r#type, p.width, Family::Real)?;
        let y0 = p.initial.finite("initial", ty.width())?;
        Ok(Self { core: Integrator::new(method, y0), ty, dt: ctx.dt })
    }
}

impl Block for IntegratorBlock {
    fn inputs(&self) -> Vec<InputPort> {
        vec![match self.core.method {
            Method::Euler => InputPort::state("u", self.ty, "", "integrand"),
            Method::Trapezoidal => InputPort::feedthrough("u", self.ty, "", "integrand"),
        }]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "integral of u")]
    }

    fn output(&mut self, tick: &Tick, u: &Inputs, y: &mut Outputs) {
        self.core.output(u.slice(0), tick.dt, y.slice_mut(0));
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        self.core.update(u.slice(0), tick.dt);
    }

    fn lower(&self) -> Option<Lowered> {
        Some(self.core.lower(self.dt))
    }
}

#[cfg(test)]
mod tests {
    use super::super::signal_type::testing::{blamed, yaml};
    use super::*;
    use pa_graph_engine::Harness;

    fn harness(s: &str, dt: f64) -> Harness {
        Harness::with_params::<IntegratorBlock>(yaml::<IntegratorBlock>(s), dt)
    }

    #[test]
    fn euler_integrates_a_constant_exactly_and_is_not_feedthrough() {
        let dt = 0.01;
        let mut h = harness("initial: 1.5", dt);
        assert!(!h.input_ports()[0].feedthrough);
        h.set_f64("u", -2.0);
        for k in 0..1000 {
            let want = 1.5 - 2.0 * k as f64 * dt;
            assert!((h.tick().f64("y") - want).abs() < 1e-12, "tick {k}");
        }
    }

    #[test]
    fn euler_of_a_ramp_is_the_left_riemann_sum() {
        // u[k] = k dt, so y[k] = dt^2 k (k - 1) / 2 (t^2/2 minus dt t / 2).
        let dt = 0.001;
        let mut h = harness("{}", dt);
        for k in 0..2000 {
            let kf = k as f64;
            h.set_f64("u", kf * dt).tick();
            assert!((h.f64("y") - dt * dt * kf * (kf - 1.0) / 2.0).abs() < 1e-12, "tick {k}");
        }
    }

    #[test]
    fn trapezoidal_integrates_a_ramp_exactly_and_is_feedthrough() {
        // u = 3 + 2t, y = 1 + 3t + t^2.
        let dt = 0.001;
        let mut h = harness("{method: trapezoidal, initial: 1}", dt);
        assert!(h.input_ports()[0].feedthrough);
        let mut worst: f64 = 0.0;
        for k in 0..3000 {
            let t = k as f64 * dt;
            h.set_f64("u", 3.0 + 2.0 * t).tick();
            worst = worst.max((h.f64("y") - (1.0 + 3.0 * t + t * t)).abs());
        }
        eprintln!("trapezoidal ramp: worst error {worst:e}");
        assert!(worst < 1e-11, "worst error {worst:e}");
    }

    #[test]
    fn integrates_each_element() {
        let mut h = harness("{initial: [0, 1, 2], type: vec3}", 0.5);
        h.set("u", &[1.0, -1.0, 0.0]).run(4);
        assert_eq!(h.get("y"), [1.5, -0.5, 2.0]);
    }

    #[test]
    fn rejects_bad_parameters() {
        assert_eq!(blamed::<IntegratorBlock>(yaml::<IntegratorBlock>("method: rk4")), "method");
        assert_eq!(blamed::<IntegratorBlock>(yaml::<IntegratorBlock>("initial: .nan")), "initial");
        assert_eq!(blamed::<IntegratorBlock>(yaml::<IntegratorBlock>("{type: vec6, initial: [1]}")), "initial");
    }
}
