//! A test harness for one block, no diagram needed: set inputs, tick, read outputs.
//!
//! ```ignore
//! let mut h = Harness::new(Gain::build(GainParams { k: 2.0 }, &ctx)?, 0.001);
//! h.set_f64("u", 3.0);
//! h.tick();
//! assert_eq!(h.f64("y"), 6.0);
//! ```

use crate::block::{Block, BlockKind, BuildCtx, Tick};
use crate::port::{InputPort, OutputPort};
use crate::signals::{Inputs, Outputs};
use nalgebra::{DMatrix, DVector, Matrix3, Quaternion, SVector, UnitQuaternion, Vector3, Vector6};

/// Drives a single block tick by tick.
pub struct Harness {
    block: Box<dyn Block>,
    inputs: Vec<InputPort>,
    outputs: Vec<OutputPort>,
    in_off: Vec<usize>,
    out_off: Vec<usize>,
    u: Vec<f64>,
    y: Vec<f64>,
    dt: f64,
    index: u64,
}

fn offsets(widths: impl Iterator<Item = usize>) -> Vec<usize> {
    let mut v = vec![0];
    for w in widths {
        v.push(v.last().unwrap() + w);
    }
    v
}

impl Harness {
    /// Wraps `block`, ticking at period `dt` (s). Inputs start at their
    /// type's initial value (zero, identity quaternion or matrix).
    pub fn new(block: impl Block + 'static, dt: f64) -> Self {
        Self::boxed(Box::new(block), dt)
    }

    /// Builds kind `B` from default parameters, then wraps it.
    pub fn with_defaults<B: BlockKind>(dt: f64) -> Self {
        Self::with_params::<B>(B::Params::default(), dt)
    }

    /// Builds kind `B` from `params`, then wraps it. Panics on invalid parameters.
    pub fn with_params<B: BlockKind>(params: B::Params, dt: f64) -> Self {
        let ctx = BuildCtx::new(dt, std::env::current_dir().unwrap_or_default());
        match B::build(params, &ctx) {
            Ok(b) => Self::new(b, dt),
            Err(e) => panic!("{}: {e}", B::KIND),
        }
    }

    /// Wraps a boxed block.
    pub fn boxed(block: Box<dyn Block>, dt: f64) -> Self {
        let inputs = block.inputs();
        let outputs = block.outputs();
        let in_off = offsets(inputs.iter().map(|p| p.ty.width()));
        let out_off = offsets(outputs.iter().map(|p| p.ty.width()));
        let mut u = vec![0.0; *in_off.last().unwrap()];
        let mut y = vec![0.0; *out_off.last().unwrap()];
        for (i, p) in inputs.iter().enumerate() {
            p.ty.fill_initial(&mut u[in_off[i]..in_off[i + 1]]);
        }
        for (i, p) in outputs.iter().enumerate() {
            p.ty.fill_initial(&mut y[out_off[i]..out_off[i + 1]]);
        }
        Self { block, inputs, outputs, in_off, out_off, u, y, dt, index: 0 }
    }

    fn input_index(&self, name: &str) -> usize {
        match self.inputs.iter().position(|p| p.name == name) {
            Some(i) => i,
            None => panic!("no input `{name}`; inputs: {:?}", self.inputs.iter().map(|p| &p.name).collect::<Vec<_>>()),
        }
    }

    fn output_index(&self, name: &str) -> usize {
        match self.outputs.iter().position(|p| p.name == name) {
            Some(i) => i,
            None => {
                panic!("no output `{name}`; outputs: {:?}", self.outputs.iter().map(|p| &p.name).collect::<Vec<_>>())
            }
        }
    }

    /// Sets input `name` from raw slots (length must match its type).
    pub fn set(&mut self, name: &str, v: &[f64]) -> &mut Self {
        let i = self.input_index(name);
        let slot = &mut self.u[self.in_off[i]..self.in_off[i + 1]];
        assert_eq!(slot.len(), v.len(), "input `{name}` is {}", self.inputs[i].ty);
        slot.copy_from_slice(v);
        self
    }

    /// Sets a real input.
    pub fn set_f64(&mut self, name: &str, v: f64) -> &mut Self {
        self.set(name, &[v])
    }

    /// Sets a boolean input.
    pub fn set_bool(&mut self, name: &str, v: bool) -> &mut Self {
        self.set(name, &[if v { 1.0 } else { 0.0 }])
    }

    /// Sets a fixed-size vector input.
    pub fn set_svector<const N: usize>(&mut self, name: &str, v: &SVector<f64, N>) -> &mut Self {
        self.set(name, v.as_slice())
    }

    /// Sets a 3-vector input.
    pub fn set_vec3(&mut self, name: &str, v: Vector3<f64>) -> &mut Self {
        self.set(name, v.as_slice())
    }

    /// Sets a unit-quaternion input.
    pub fn set_quat(&mut self, name: &str, q: &UnitQuaternion<f64>) -> &mut Self {
        self.set(name, q.as_ref().coords.as_slice())
    }

    /// Sets a 3x3 matrix input.
    pub fn set_mat3(&mut self, name: &str, m: &Matrix3<f64>) -> &mut Self {
        self.set(name, m.as_slice())
    }

    /// Runs the output phase only (outputs at the current time, state unchanged).
    pub fn output(&mut self) -> &mut Self {
        let tick = Tick::new(self.index, self.dt);
        let u = Inputs::new(&self.u, &self.in_off);
        let mut y = Outputs::new(&mut self.y, &self.out_off);
        self.block.output(&tick, &u, &mut y);
        self
    }

    /// One full tick: output phase, then update phase. Afterwards the outputs
    /// read back are those at the start of the tick.
    pub fn tick(&mut self) -> &mut Self {
        self.output();
        let tick = Tick::new(self.index, self.dt);
        let u = Inputs::new(&self.u, &self.in_off);
        self.block.update(&tick, &u);
        self.index += 1;
        self
    }

    /// `n` ticks with the inputs held.
    pub fn run(&mut self, n: usize) -> &mut Self {
        for _ in 0..n {
            self.tick();
        }
        self
    }

    /// Simulated time of the next tick (s).
    pub fn time(&self) -> f64 {
        self.index as f64 * self.dt
    }

    /// Raw slots of output `name`.
    pub fn get(&self, name: &str) -> &[f64] {
        let i = self.output_index(name);
        &self.y[self.out_off[i]..self.out_off[i + 1]]
    }

    /// A real output.
    pub fn f64(&self, name: &str) -> f64 {
        self.get(name)[0]
    }

    /// A boolean output.
    pub fn bool(&self, name: &str) -> bool {
        self.get(name)[0] > 0.5
    }

    /// A fixed-size vector output.
    pub fn svector<const N: usize>(&self, name: &str) -> SVector<f64, N> {
        SVector::<f64, N>::from_column_slice(self.get(name))
    }

    /// A 3-vector output.
    pub fn vec3(&self, name: &str) -> Vector3<f64> {
        self.svector::<3>(name)
    }

    /// A 6-vector output.
    pub fn vec6(&self, name: &str) -> Vector6<f64> {
        self.svector::<6>(name)
    }

    /// A unit-quaternion output.
    pub fn quat(&self, name: &str) -> UnitQuaternion<f64> {
        let s = self.get(name);
        UnitQuaternion::new_unchecked(Quaternion::new(s[3], s[0], s[1], s[2]))
    }

    /// A 3x3 matrix output.
    pub fn mat3(&self, name: &str) -> Matrix3<f64> {
        Matrix3::from_column_slice(self.get(name))
    }

    /// A vector output of any length.
    pub fn dvector(&self, name: &str) -> DVector<f64> {
        DVector::from_column_slice(self.get(name))
    }

    /// A matrix output of the given size.
    pub fn dmatrix(&self, name: &str, rows: usize, cols: usize) -> DMatrix<f64> {
        DMatrix::from_column_slice(rows, cols, self.get(name))
    }

    /// The declared inputs.
    pub fn input_ports(&self) -> &[InputPort] {
        &self.inputs
    }

    /// The declared outputs.
    pub fn output_ports(&self) -> &[OutputPort] {
        &self.outputs
    }

    /// The wrapped block.
    pub fn block(&self) -> &dyn Block {
        self.block.as_ref()
    }
}
