//! `energy_tank`: tank-based passivity of the variable stiffness (Ferraguti,
//! Secchi and Fantuzzi, ICRA 2013; the paper's ref. \[20\], used as in \[21\], \[22\]).
//!
//! The stiffness of eq. (22) is split as `K_d(κ) = K_c + K_v(t)`. Because the
//! robot must be free at `κ = 0` (gravity compensation, Sec. II-A), the constant
//! part is `K_c = 0` and all of `K_d(κ)` is variable: the controller implements
//! `alpha K_d(κ)` and reports the power that spring injects into the
//! closed-loop error system, `P_var = -ṽ^T U alpha K_d x̃` (W; positive when the
//! spring gives energy to the robot), and the power its damping dissipates,
//! `P_diss = ṽ^T U D_d U ṽ >= 0`. The tank pays the first and is refilled by a
//! fraction `σ` of the second:
//!
//! ```text
//! Ṫ = σ P_diss - P_var              (σ = refill while T < T_max, else 0; σ = 1 if P_diss < 0)
//! T <= T_max                        (when full it stops storing: the excess is dissipated)
//! alpha = clamp((T - T_min) / T_band, 0, 1)      (T_band = 0: alpha = [T > T_min])
//! ```
//!
//! So the variable part fades out (alpha -> 0) before the tank would go below
//! `T_min > 0`, and the energy the variable stiffness can inject is bounded by
//! what the tank holds: with the storage `H = kinetic + ½ x̃^T K_c x̃ + T`,
//! `Ḣ <= P_ext`, the power of the person, the environment and the force
//! controller of eq. (20) (the paper routes only the stiffness through the
//! tank). The band avoids switching the whole spring on and off at the tick
//! rate near `T_min`. The controller reports the exact work of the forces it
//! held over the previous tick (see `hybrid::core`), so the balance holds in
//! sampled data, but one tick late: `T` may undershoot `T_min` by about two
//! ticks of `P_var` (under 0.1 J even for a 16 J spring switched fully on at
//! 1 kHz in the passivity test; negligible when `κ` moves at the rates of
//! eqs. (3)-(4)). Tested with the controller core in `hybrid/passivity_tests.rs`.
//!
//! ## Ports
//! | port | dir | type | unit | feedthrough | meaning |
//! |---|---|---|---|---|---|
//! | `P_var` | in | `f64` | W | no (state) | power of the variable stiffness (controller.P_var) |
//! | `P_diss` | in | `f64` | W | no (state) | power dissipated by the damping (controller.P_diss) |
//! | `alpha` | out | `f64` | 1 | | scale of the variable stiffness (to controller.tank) |
//! | `T` | out | `f64` | J | | tank energy |
//!
//! ## Parameters
//! | name | default | unit | meaning |
//! |---|---|---|---|
//! | `t_init` | 2.0 | J | initial energy `T(0)` |
//! | `t_min` | 0.1 | J | lower bound `T_min > 0` |
//! | `t_max` | 4.0 | J | upper bound `T_max` (caps what the controller can inject) |
//! | `t_band` | 0.2 | J | width over which `alpha` fades from 1 to 0 above `T_min` |
//! | `refill` | 1.0 | 1 | fraction `σ` of `P_diss` stored back into the tank |

use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};

/// The pure core: the tank energy and its scale `alpha`.
#[derive(Clone, Debug, PartialEq)]
pub struct Tank {
    t: f64,
    t_min: f64,
    t_max: f64,
    t_band: f64,
    refill: f64,
}

impl Tank {
    /// A tank holding `t_init` between `t_min` and `t_max` (J), with `alpha`
    /// fading over `t_band` (J) and a refill fraction `refill` of `P_diss`.
    /// Values are not checked here (the block validates them).
    pub fn new(t_init: f64, t_min: f64, t_max: f64, t_band: f64, refill: f64) -> Self {
        Self { t: t_init, t_min, t_max, t_band, refill }
    }

    /// A tank built from the block's parameters.
    pub fn from_params(p: &EnergyTankParams) -> Self {
        Self::new(p.t_init, p.t_min, p.t_max, p.t_band, p.refill)
    }

    /// The tank energy `T` (J).
    pub fn energy(&self) -> f64 {
        self.t
    }

    /// The scale of the variable stiffness: `clamp((T - T_min) / T_band, 0, 1)`.
    pub fn alpha(&self) -> f64 {
        if self.t_band > 0.0 {
            ((self.t - self.t_min) / self.t_band).clamp(0.0, 1.0)
        } else if self.t > self.t_min {
            1.0
        } else {
            0.0
        }
    }

    /// `T += dt (σ P_diss - P_var)`, `σ = refill` while `T < T_max` (0 when
    /// full), then `T <= T_max`. A negative `P_diss` (a sampled damper that gave
    /// energy back over a tick) is charged in full (`σ = 1`). Non-finite powers
    /// are ignored.
    pub fn update(&mut self, p_var: f64, p_diss: f64, dt: f64) {
        if !(p_var.is_finite() && p_diss.is_finite()) {
            return;
        }
        let stored = if p_diss < 0.0 {
            p_diss
        } else if self.t < self.t_max {
            self.refill * p_diss
        } else {
            0.0
        };
        self.t = (self.t + dt * (stored - p_var)).min(self.t_max);
    }
}

params! {
    /// Parameters of [`EnergyTank`].
    pub struct EnergyTankParams {
        /// Initial tank energy `T(0)`; must lie in [`t_min`, `t_max`].
        t_init: f64 = 2.0, "J";
        /// Lower bound `T_min > 0`: the variable stiffness is off below it.
        t_min: f64 = 0.1, "J";
        /// Upper bound `T_max`: the tank stops storing when full.
        t_max: f64 = 4.0, "J";
        /// Width above `T_min` over which `alpha` fades from 1 to 0 (0: a hard switch).
        t_band: f64 = 0.2, "J";
        /// Fraction `σ` of the dissipated power `P_diss` that refills the tank.
        refill: f64 = 1.0, "1";
    }
}

/// `energy_tank` block. See the module documentation.
pub struct EnergyTank {
    tank: Tank,
}

impl BlockKind for EnergyTank {
    const KIND: &'static str = "energy_tank";
    const SUMMARY: &'static str = "energy tank keeping the variable stiffness passive (Ferraguti et al. 2013)";
    type Params = EnergyTankParams;

    fn build(p: EnergyTankParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::positive("t_min", p.t_min)?;
        check::finite("t_max", p.t_max)?;
        if p.t_max <= p.t_min {
            return Err(ParamError::new("t_max", format!("must be > t_min = {}, got {}", p.t_min, p.t_max)));
        }
        check::in_range("t_init", p.t_init, p.t_min, p.t_max)?;
        check::non_negative("t_band", p.t_band)?;
        check::in_range("refill", p.refill, 0.0, 1.0)?;
        Ok(Self { tank: Tank::from_params(&p) })
    }
}

impl Block for EnergyTank {
    fn inputs(&self) -> Vec<InputPort> {
        vec![
            InputPort::state("P_var", PortType::F64, "W", "power injected by the variable stiffness"),
            InputPort::state("P_diss", PortType::F64, "W", "power dissipated by the damping"),
        ]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![
            OutputPort::new("alpha", PortType::F64, "1", "scale of the variable stiffness"),
            OutputPort::new("T", PortType::F64, "J", "tank energy"),
        ]
    }

    fn output(&mut self, _tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        y.set_f64(0, self.tank.alpha());
        y.set_f64(1, self.tank.energy());
    }

    fn update(&mut self, tick: &Tick, u: &Inputs) {
        self.tank.update(u.f64(0), u.f64(1), tick.dt);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pa_graph_engine::Harness;

    #[test]
    fn pays_the_variable_power_and_stores_the_dissipated_one() {
        let mut h = Harness::with_params::<EnergyTank>(EnergyTankParams { refill: 0.5, ..Default::default() }, 0.01);
        h.set_f64("P_var", 3.0).set_f64("P_diss", 2.0).run(10);
        // 10 ticks of 0.01 s: T = 2 + 0.1 (0.5 * 2 - 3) = 1.8; outputs lag one tick.
        h.output();
        assert!((h.f64("T") - 1.8).abs() < 1e-12);
        assert_eq!(h.f64("alpha"), 1.0);
    }

    #[test]
    fn fades_alpha_out_above_t_min() {
        let p = EnergyTankParams::default();
        let mut tank = Tank::from_params(&p);
        // Drain 1.8 J: T = 0.2, halfway in the band [0.1, 0.3].
        tank.update(180.0, 0.0, 0.01);
        assert!((tank.energy() - 0.2).abs() < 1e-12);
        assert!((tank.alpha() - 0.5).abs() < 1e-9);
        tank.update(10.0, 0.0, 0.01);
        assert_eq!(tank.alpha(), 0.0);
        let hard = Tank::new(0.1, 0.1, 1.0, 0.0, 1.0);
        assert_eq!(hard.alpha(), 0.0);
        assert_eq!(Tank::new(0.11, 0.1, 1.0, 0.0, 1.0).alpha(), 1.0);
    }

    #[test]
    fn stops_storing_when_full() {
        let mut tank = Tank::new(3.9, 0.1, 4.0, 0.2, 1.0);
        tank.update(0.0, 100.0, 0.01);
        assert_eq!(tank.energy(), 4.0);
        tank.update(-50.0, 100.0, 0.01);
        assert_eq!(tank.energy(), 4.0);
        tank.update(10.0, 100.0, 0.01);
        assert!((tank.energy() - 3.9).abs() < 1e-12, "full: the dissipated power is not stored");
        // Energy given back by a sampled damper is charged in full, whatever `refill`.
        let mut tank = Tank::new(1.0, 0.1, 4.0, 0.2, 0.5);
        tank.update(0.0, -10.0, 0.01);
        assert!((tank.energy() - 0.9).abs() < 1e-12);
    }

    #[test]
    fn inputs_are_state_inputs() {
        let h = Harness::with_defaults::<EnergyTank>(0.001);
        assert!(h.input_ports().iter().all(|p| !p.feedthrough));
    }

    #[test]
    fn rejects_bad_parameters() {
        let ctx = BuildCtx::new(0.001, ".");
        let bad = |p: EnergyTankParams| EnergyTank::build(p, &ctx).err().and_then(|e| e.param);
        let d = EnergyTankParams::default();
        assert_eq!(bad(EnergyTankParams { t_min: 0.0, ..d.clone() }).as_deref(), Some("t_min"));
        assert_eq!(bad(EnergyTankParams { t_max: 0.05, ..d.clone() }).as_deref(), Some("t_max"));
        assert_eq!(bad(EnergyTankParams { t_init: 5.0, ..d.clone() }).as_deref(), Some("t_init"));
        assert_eq!(bad(EnergyTankParams { refill: 1.5, ..d.clone() }).as_deref(), Some("refill"));
        assert_eq!(bad(EnergyTankParams { t_band: f64::NAN, ..d }).as_deref(), Some("t_band"));
    }
}
