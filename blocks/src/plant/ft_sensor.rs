//! `ft_sensor`: the wrist force/torque sensor, `F_c = F_contact + bias + noise`.
//!
//! The sensor reads the true force of the surface on the tool (`robot.F_contact`) and adds a
//! constant bias and zero-mean Gaussian white noise, independent on each axis, drawn from a
//! seeded ChaCha8 generator: the same `seed` gives the same sequence on every machine.
//! With the defaults (`noise_std = 0`, `bias = 0`) the force passes through unchanged.
//!
//! The noise sample of tick k is drawn in the update of tick k-1 (and at build for tick 0),
//! so `output` is a pure function of the state and the input.
//!
//! # Ports
//! | port | dir | type | unit | feedthrough | meaning |
//! |---|---|---|---|---|---|
//! | `F_contact` | in | `vec3` | N | yes | true force of the surface on the tool, base frame |
//! | `F_c` | out | `vec3` | N | | measured force on the tool (see docs/fig2-wiring.md) |
//!
//! # Parameters
//! | name | default | unit | meaning |
//! |---|---|---|---|
//! | `noise_std` | 0 | N | standard deviation of the noise on each axis |
//! | `bias` | [0, 0, 0] | N | constant offset |
//! | `seed` | 0 | 1 | seed of the noise generator |

use nalgebra::Vector3;
use pa_graph_engine::{
    check, params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Seeded standard normal generator (Box-Muller on a ChaCha8 stream), deterministic and
/// allocation-free. Shared by the blocks of `plant/` that need noise.
#[derive(Clone, Debug)]
pub struct Gaussian {
    rng: ChaCha8Rng,
    spare: Option<f64>,
}

impl Gaussian {
    /// A generator seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self { rng: ChaCha8Rng::seed_from_u64(seed), spare: None }
    }

    /// A uniform sample in the open interval (0, 1), 53 random bits.
    fn uniform(&mut self) -> f64 {
        ((self.rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal sample (mean 0, variance 1).
    pub fn sample(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let rad = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(rad * s);
        rad * c
    }

    /// Three independent standard normal samples.
    pub fn vec3(&mut self) -> Vector3<f64> {
        Vector3::new(self.sample(), self.sample(), self.sample())
    }
}

/// The pure core: a biased, noisy force sensor.
#[derive(Clone, Debug)]
pub struct FtSensor {
    bias: Vector3<f64>,
    noise_std: f64,
    gauss: Gaussian,
    /// Noise added at the current tick (N).
    noise: Vector3<f64>,
}

impl FtSensor {
    /// A sensor with the given bias (N), noise standard deviation (N) and seed.
    pub fn new(bias: Vector3<f64>, noise_std: f64, seed: u64) -> Self {
        let mut s = Self { bias, noise_std, gauss: Gaussian::new(seed), noise: Vector3::zeros() };
        s.draw();
        s
    }

    fn draw(&mut self) {
        self.noise = if self.noise_std > 0.0 { self.gauss.vec3() * self.noise_std } else { Vector3::zeros() };
    }

    /// The measurement of the current tick: `F_contact + bias + noise`.
    pub fn measure(&self, f_contact: &Vector3<f64>) -> Vector3<f64> {
        f_contact + self.bias + self.noise
    }

    /// Draws the noise of the next tick.
    pub fn advance(&mut self) {
        self.draw();
    }
}

params! {
    /// Parameters of [`FtSensorBlock`].
    pub struct FtSensorParams {
        /// Standard deviation of the Gaussian noise added to each axis.
        noise_std: f64 = 0.0, "N";
        /// Constant bias added to the measurement.
        bias: [f64; 3] = [0.0, 0.0, 0.0], "N";
        /// Seed of the noise generator (ChaCha8).
        seed: u64 = 0, "1";
    }
}

/// `ft_sensor` block (ports in the module docs).
pub struct FtSensorBlock {
    core: FtSensor,
}

impl BlockKind for FtSensorBlock {
    const KIND: &'static str = "ft_sensor";
    const SUMMARY: &'static str = "wrist F/T sensor: F_c = F_contact + bias + seeded Gaussian noise";
    type Params = FtSensorParams;

    fn build(p: FtSensorParams, _ctx: &BuildCtx) -> Result<Self, ParamError> {
        check::non_negative("noise_std", p.noise_std)?;
        check::all_finite("bias", &p.bias)?;
        Ok(Self { core: FtSensor::new(Vector3::from(p.bias), p.noise_std, p.seed) })
    }
}

const F_CONTACT: usize = 0;
const F_C: usize = 0;

impl Block for FtSensorBlock {
    fn inputs(&self) -> Vec<InputPort> {
        vec![InputPort::feedthrough("F_contact", PortType::Vec3, "N", "true force of the surface on the tool")]
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("F_c", PortType::Vec3, "N", "measured contact force on the tool")]
    }

    fn output(&mut self, _tick: &Tick, u: &Inputs, y: &mut Outputs) {
        y.set_vec3(F_C, &self.core.measure(&u.vec3(F_CONTACT)));
    }

    fn update(&mut self, _tick: &Tick, _u: &Inputs) {
        self.core.advance();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pa_graph_engine::Harness;

    fn harness(noise_std: f64, bias: [f64; 3], seed: u64) -> Harness {
        Harness::with_params::<FtSensorBlock>(FtSensorParams { noise_std, bias, seed }, 0.001)
    }

    #[test]
    fn zero_noise_passes_through_exactly() {
        let mut h = harness(0.0, [0.0; 3], 7);
        for k in 0..100 {
            let f = Vector3::new(0.1 * k as f64, -3.25, 10.0 + (k as f64).sin());
            h.set_vec3("F_contact", f).tick();
            assert_eq!(h.vec3("F_c"), f);
        }
    }

    #[test]
    fn bias_is_added() {
        let mut h = harness(0.0, [0.5, -1.0, 2.0], 0);
        h.set_vec3("F_contact", Vector3::new(1.0, 1.0, 1.0)).tick();
        assert_eq!(h.vec3("F_c"), Vector3::new(1.5, 0.0, 3.0));
    }

    #[test]
    fn noise_has_the_stated_std_and_zero_mean() {
        let std = 0.3;
        let n = 100_000;
        let mut h = harness(std, [0.0; 3], 42);
        h.set_vec3("F_contact", Vector3::new(0.0, 0.0, 10.0));
        let (mut sum, mut sum2) = (Vector3::zeros(), Vector3::zeros());
        let mut lag1 = 0.0;
        let mut prev = 0.0;
        for _ in 0..n {
            h.tick();
            let e = h.vec3("F_c") - Vector3::new(0.0, 0.0, 10.0);
            sum += e;
            sum2 += e.component_mul(&e);
            lag1 += e.x * prev;
            prev = e.x;
        }
        for i in 0..3 {
            let mean = sum[i] / n as f64;
            let sd = (sum2[i] / n as f64 - mean * mean).sqrt();
            // Standard error of the mean: std/sqrt(n) ~ 1e-3; of the std: std/sqrt(2n) ~ 7e-4.
            assert!(mean.abs() < 5e-3, "axis {i}: mean {mean}");
            assert!((sd - std).abs() / std < 0.01, "axis {i}: std {sd}");
        }
        // White: the lag-1 autocorrelation is ~0 (standard error 1/sqrt(n) ~ 3e-3).
        let rho = lag1 / n as f64 / (std * std);
        assert!(rho.abs() < 0.015, "lag-1 autocorrelation {rho}");
    }

    #[test]
    fn same_seed_same_sequence_other_seed_other_sequence() {
        let run = |seed| {
            let mut h = harness(1.0, [0.0; 3], seed);
            (0..200).map(|_| h.tick().vec3("F_c")).collect::<Vec<_>>()
        };
        let (a, b, c) = (run(3), run(3), run(4));
        assert_eq!(a, b);
        assert_ne!(a, c);
        // Consecutive samples differ (the noise is redrawn each tick).
        assert_ne!(a[0], a[1]);
    }

    #[test]
    fn rejects_negative_noise() {
        let ctx = BuildCtx::new(0.001, ".");
        let e = FtSensorBlock::build(FtSensorParams { noise_std: -1.0, ..Default::default() }, &ctx).err().unwrap();
        assert_eq!(e.param.as_deref(), Some("noise_std"));
        let e = FtSensorBlock::build(FtSensorParams { bias: [0.0, f64::NAN, 0.0], ..Default::default() }, &ctx)
            .err()
            .unwrap();
        assert_eq!(e.param.as_deref(), Some("bias"));
    }
}
