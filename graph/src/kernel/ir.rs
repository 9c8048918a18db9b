//! What a block hands the compiled schedule: its arithmetic as straight-line
//! scalar code over its own ports and state, one [`Code`] per tick phase.
//!
//! ```
//! use pa_graph_engine::kernel::{Code, Lowered};
//! // A gain y = 2 u: no state, one op per phase.
//! let mut output = Code::default();
//! let (k, u) = (output.konst(2.0), output.input(0, 0));
//! let y = output.mul(k, u);
//! output.output(0, 0, y);
//! let gain = Lowered { state: vec![], output, update: Code::default() };
//! assert_eq!(gain.output.ops().len(), 4);
//! ```

/// A value computed by a [`Code`]: the index of the op that made it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct V(pub(crate) u32);

/// One operation. Arithmetic is IEEE 754 double precision, evaluated exactly
/// in the order written (no reassociation, no fused multiply-add), so a
/// lowering that mirrors its block's core gives the same bits.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Op {
    /// Element `elem` of input port `port` (value).
    Input {
        /// Input port index.
        port: usize,
        /// Element within the port.
        elem: usize,
    },
    /// Element `elem` of the block's state (value).
    State(usize),
    /// A constant (value).
    Const(f64),
    /// Simulated time at the start of the tick, `Tick::t` (s) (value).
    Time,
    /// `a + b` (value).
    Add(V, V),
    /// `a - b` (value).
    Sub(V, V),
    /// `a * b` (value).
    Mul(V, V),
    /// `a / b` (value).
    Div(V, V),
    /// `-a` (value).
    Neg(V),
    /// Correctly rounded square root, as `f64::sqrt` (value).
    Sqrt(V),
    /// `if a < b { then } else { other }` (value).
    SelectLt {
        /// Left of the comparison.
        a: V,
        /// Right of the comparison.
        b: V,
        /// Value when `a < b`.
        then: V,
        /// Value otherwise (also when either is NaN).
        other: V,
    },
    /// Writes `v` to element `elem` of output port `port` (output phase only).
    Output {
        /// Output port index.
        port: usize,
        /// Element within the port.
        elem: usize,
        /// The value written.
        v: V,
    },
    /// Writes `v` to state element `elem` (update phase only).
    SetState {
        /// State element.
        elem: usize,
        /// The value written.
        v: V,
    },
}

impl Op {
    /// The values this op reads.
    pub fn operands(&self) -> impl Iterator<Item = V> {
        let (a, b, c, d) = match *self {
            Op::Input { .. } | Op::State(_) | Op::Const(_) | Op::Time => (None, None, None, None),
            Op::Add(a, b) | Op::Sub(a, b) | Op::Mul(a, b) | Op::Div(a, b) => (Some(a), Some(b), None, None),
            Op::Neg(a) | Op::Sqrt(a) | Op::Output { v: a, .. } | Op::SetState { v: a, .. } => {
                (Some(a), None, None, None)
            }
            Op::SelectLt { a, b, then, other } => (Some(a), Some(b), Some(then), Some(other)),
        };
        [a, b, c, d].into_iter().flatten()
    }

    /// True for the ops that produce a value (all but `Output` and `SetState`).
    pub fn is_value(&self) -> bool {
        !matches!(self, Op::Output { .. } | Op::SetState { .. })
    }
}

/// Straight-line code for one phase of one block, built op by op.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Code {
    ops: Vec<Op>,
}

impl Code {
    /// The ops, in order.
    pub fn ops(&self) -> &[Op] {
        &self.ops
    }

    fn push(&mut self, op: Op) -> V {
        self.ops.push(op);
        V(self.ops.len() as u32 - 1)
    }

    /// Element `elem` of input `port`.
    pub fn input(&mut self, port: usize, elem: usize) -> V {
        self.push(Op::Input { port, elem })
    }

    /// State element `elem`.
    pub fn state(&mut self, elem: usize) -> V {
        self.push(Op::State(elem))
    }

    /// A constant.
    pub fn konst(&mut self, c: f64) -> V {
        self.push(Op::Const(c))
    }

    /// The tick's simulated time (s).
    pub fn time(&mut self) -> V {
        self.push(Op::Time)
    }

    /// `a + b`.
    pub fn add(&mut self, a: V, b: V) -> V {
        self.push(Op::Add(a, b))
    }

    /// `a - b`.
    pub fn sub(&mut self, a: V, b: V) -> V {
        self.push(Op::Sub(a, b))
    }

    /// `a * b`.
    pub fn mul(&mut self, a: V, b: V) -> V {
        self.push(Op::Mul(a, b))
    }

    /// `a / b`.
    pub fn div(&mut self, a: V, b: V) -> V {
        self.push(Op::Div(a, b))
    }

    /// `-a`.
    pub fn neg(&mut self, a: V) -> V {
        self.push(Op::Neg(a))
    }

    /// `sqrt(a)`.
    pub fn sqrt(&mut self, a: V) -> V {
        self.push(Op::Sqrt(a))
    }

    /// `if a < b { then } else { other }`.
    pub fn select_lt(&mut self, a: V, b: V, then: V, other: V) -> V {
        self.push(Op::SelectLt { a, b, then, other })
    }

    /// Writes `v` to element `elem` of output `port`.
    pub fn output(&mut self, port: usize, elem: usize, v: V) {
        self.push(Op::Output { port, elem, v });
    }

    /// Writes `v` to state element `elem`.
    pub fn set_state(&mut self, elem: usize, v: V) {
        self.push(Op::SetState { elem, v });
    }
}

/// A block lowered for the compiled schedule: its state's initial value and
/// the code of its two phases. The output code reads direct-feedthrough
/// inputs and the state and writes every output element once; the update
/// code reads any input and the state and writes the state.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Lowered {
    /// The state at tick 0, one slot per element.
    pub state: Vec<f64>,
    /// Output phase.
    pub output: Code,
    /// Update phase.
    pub update: Code,
}
