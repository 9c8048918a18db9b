//! Expressions resolved against a diagram's outputs and compiled into a
//! flat list of operations over preallocated registers: evaluating one
//! allocates nothing.
//!
//! Values are numbers or fixed-width vectors (a port's width: `vec3` is 3,
//! `mat3` 9, `f64` and `bool` 1). `+ - * /`, `min`, `max`, `abs` and `sqrt`
//! work element-wise, a number against a vector broadcasts; comparisons,
//! `&&`, `||` and `!` take numbers and give 1 (true) or 0 (false); a
//! condition holds when its value is > 0.5 (how `bool` ports are stored).

use super::expr::{BinOp, Expr, ExprError, ExprErrorClass, Node};
use crate::diagram::error::suggest;
use crate::diagram::BlockInstance;
use crate::port::PortType;

/// The functions an expression may call, with their argument counts.
pub const FUNCTIONS: [(&str, usize, &str); 7] = [
    ("norm", 1, "Euclidean norm of a vector"),
    ("dot", 2, "dot product of two vectors of one width"),
    ("angle_deg", 2, "angle between two vectors (deg)"),
    ("abs", 1, "absolute value, element-wise"),
    ("sqrt", 1, "square root, element-wise"),
    ("min", 2, "smaller of two values, element-wise"),
    ("max", 2, "larger of two values, element-wise"),
];

#[derive(Clone, Copy, Debug)]
enum Un {
    Neg,
    Not,
    Abs,
    Sqrt,
}

#[derive(Clone, Copy, Debug)]
enum Op {
    Const {
        dst: usize,
        v: f64,
    },
    Time {
        dst: usize,
    },
    /// `len` slots of output (`block`, `port`) from its element `first`; `src` is the
    /// signal-buffer slot, set by [`Program::link`].
    Load {
        dst: usize,
        block: usize,
        port: usize,
        first: usize,
        len: usize,
        src: usize,
    },
    Copy {
        dst: usize,
        src: usize,
    },
    Unary {
        op: Un,
        dst: usize,
        a: usize,
        len: usize,
    },
    /// Element-wise; `sa`/`sb` are 1 for a vector operand and 0 for a broadcast number.
    Binary {
        op: BinOp,
        dst: usize,
        a: usize,
        sa: usize,
        b: usize,
        sb: usize,
        len: usize,
    },
    Norm {
        dst: usize,
        a: usize,
        len: usize,
    },
    Dot {
        dst: usize,
        a: usize,
        b: usize,
        len: usize,
    },
    Angle {
        dst: usize,
        a: usize,
        b: usize,
        len: usize,
    },
}

/// A compiled expression.
#[derive(Clone, Debug)]
pub struct Program {
    ops: Vec<Op>,
    /// `ops` specialised once their slots are known ([`Program::link`]): what runs per tick.
    fast: Vec<Fast>,
    regs: Vec<f64>,
    out: usize,
    width: usize,
}

/// An [`Op`] specialised for the tick: constants live in their registers from the start (no
/// op), scalar and 3-vector operations have their own fixed-width ops, and a comparison of a
/// scalar output with a constant reads the signal buffer directly. Each does the same IEEE
/// operations in the same order as the [`Op`] it replaces, so results are bit for bit the same.
#[derive(Clone, Copy, Debug)]
enum Fast {
    /// One of the generic ops (any width).
    Op(Op),
    /// `r[dst] = signals[src]`.
    Load1 { dst: usize, src: usize },
    /// Three slots from `signals[src]`.
    Load3 { dst: usize, src: usize },
    /// `r[dst] = signals[src] op k` (a comparison or arithmetic with a constant).
    SigK { op: BinOp, dst: usize, src: usize, k: f64 },
    /// A scalar unary op.
    Un1 { op: Un, dst: usize, a: usize },
    /// A scalar binary op.
    Bin1 { op: BinOp, dst: usize, a: usize, b: usize },
    /// An element-wise op on 3-vectors (`sa`/`sb` 0 for a broadcast number).
    Bin3 { op: BinOp, dst: usize, a: usize, sa: usize, b: usize, sb: usize },
    /// Norm of a 3-vector.
    Norm3 { dst: usize, a: usize },
    /// Dot product of 3-vectors.
    Dot3 { dst: usize, a: usize, b: usize },
    /// Angle (deg) between 3-vectors.
    Angle3 { dst: usize, a: usize, b: usize },
}

/// `ops` as [`Fast`] ops; the registers of constants are set in `regs`.
fn specialise(ops: &[Op], regs: &mut [f64]) -> Vec<Fast> {
    // Constants: set once, never overwritten (every register has one writer).
    let mut konst = vec![None; regs.len()];
    for op in ops {
        if let Op::Const { dst, v } = *op {
            regs[dst] = v;
            konst[dst] = Some(v);
        }
    }
    let mut fast: Vec<Fast> = Vec::with_capacity(ops.len());
    for op in ops {
        let f = match *op {
            Op::Const { .. } => continue,
            Op::Load { dst, len: 1, src, .. } => Fast::Load1 { dst, src },
            Op::Load { dst, len: 3, src, .. } => Fast::Load3 { dst, src },
            Op::Unary { op, dst, a, len: 1 } => Fast::Un1 { op, dst, a },
            Op::Binary { op, dst, a, b, len: 1, .. } => {
                // Every register is read once (the program is a tree): a scalar load read by
                // this op alone is folded into it when the other operand is a constant.
                match (fast.last().copied(), konst[b]) {
                    (Some(Fast::Load1 { dst: l, src }), Some(k)) if l == a => {
                        fast.pop();
                        Fast::SigK { op, dst, src, k }
                    }
                    _ => Fast::Bin1 { op, dst, a, b },
                }
            }
            Op::Binary { op, dst, a, sa, b, sb, len: 3 } => Fast::Bin3 { op, dst, a, sa, b, sb },
            Op::Norm { dst, a, len: 3 } => Fast::Norm3 { dst, a },
            Op::Dot { dst, a, b, len: 3 } => Fast::Dot3 { dst, a, b },
            Op::Angle { dst, a, b, len: 3 } => Fast::Angle3 { dst, a, b },
            other => Fast::Op(other),
        };
        fast.push(f);
    }
    fast
}

/// A value under construction: its first register and width.
#[derive(Clone, Copy)]
struct Val {
    reg: usize,
    width: usize,
}

fn what(width: usize) -> String {
    if width == 1 {
        "a number".into()
    } else {
        format!("a vector of {width}")
    }
}

struct Compiler<'a> {
    blocks: &'a [BlockInstance],
    ops: Vec<Op>,
    regs: usize,
}

impl Compiler<'_> {
    fn alloc(&mut self, width: usize) -> usize {
        self.regs += width;
        self.regs - width
    }

    fn signal(&self, e: &Expr, block: &str, port: &str) -> Result<(usize, usize, PortType), ExprError> {
        let Some(bi) = self.blocks.iter().position(|b| b.name == block) else {
            return Err(ExprError::new(e.at, ExprErrorClass::UnknownBlock, format!("no block `{block}`"))
                .help(suggest("blocks", block, self.blocks.iter().map(|b| b.name.as_str()))));
        };
        let b = &self.blocks[bi];
        match b.outputs.iter().position(|o| o.name == port) {
            Some(pi) => Ok((bi, pi, b.outputs[pi].ty)),
            None => Err(ExprError::new(
                e.at + block.chars().count() + 1,
                ExprErrorClass::UnknownPort,
                format!("block `{block}` (kind `{}`) has no output `{port}`", b.kind),
            )
            .help(suggest("outputs", port, b.outputs.iter().map(|o| o.name.as_str())))),
        }
    }

    fn compile(&mut self, e: &Expr) -> Result<Val, ExprError> {
        match &e.node {
            Node::Num(v) => {
                let dst = self.alloc(1);
                self.ops.push(Op::Const { dst, v: *v });
                Ok(Val { reg: dst, width: 1 })
            }
            Node::Time => {
                let dst = self.alloc(1);
                self.ops.push(Op::Time { dst });
                Ok(Val { reg: dst, width: 1 })
            }
            Node::Signal { block, port } => {
                let (block, port, ty) = self.signal(e, block, port)?;
                let len = ty.width();
                let dst = self.alloc(len);
                self.ops.push(Op::Load { dst, block, port, first: 0, len, src: 0 });
                Ok(Val { reg: dst, width: len })
            }
            Node::Index(inner, i) => {
                if let Node::Signal { block, port } = &inner.node {
                    let (bi, pi, ty) = self.signal(inner, block, port)?;
                    if *i >= ty.width() || ty.width() == 1 {
                        return Err(index_error(e, *i, ty.width(), &format!("`{block}.{port}` ({ty})")));
                    }
                    let dst = self.alloc(1);
                    self.ops.push(Op::Load { dst, block: bi, port: pi, first: *i, len: 1, src: 0 });
                    return Ok(Val { reg: dst, width: 1 });
                }
                let v = self.compile(inner)?;
                if *i >= v.width || v.width == 1 {
                    return Err(index_error(e, *i, v.width, "the value"));
                }
                let dst = self.alloc(1);
                self.ops.push(Op::Copy { dst, src: v.reg + i });
                Ok(Val { reg: dst, width: 1 })
            }
            Node::Neg(a) => self.unary(Un::Neg, a, false),
            Node::Not(a) => self.unary(Un::Not, a, true),
            Node::Binary(op, a, b) => {
                let (va, vb) = (self.compile(a)?, self.compile(b)?);
                self.binary(e, *op, (a, va), (b, vb))
            }
            Node::Call(name, args) => self.call(e, name, args),
        }
    }

    fn unary(&mut self, op: Un, a: &Expr, scalar: bool) -> Result<Val, ExprError> {
        let v = self.compile(a)?;
        if scalar && v.width != 1 {
            return Err(ExprError::new(
                a.at,
                ExprErrorClass::Width,
                format!("`!` takes a condition, got {}", what(v.width)),
            )
            .help("pick an element with `[i]` or reduce the vector with `norm(...)`"));
        }
        let dst = self.alloc(v.width);
        self.ops.push(Op::Unary { op, dst, a: v.reg, len: v.width });
        Ok(Val { reg: dst, width: v.width })
    }

    fn binary(&mut self, e: &Expr, op: BinOp, (a, va): (&Expr, Val), (b, vb): (&Expr, Val)) -> Result<Val, ExprError> {
        if op.is_scalar_only() {
            for (x, v) in [(a, va), (b, vb)] {
                if v.width != 1 {
                    return Err(ExprError::new(
                        x.at,
                        ExprErrorClass::Width,
                        format!("`{}` compares numbers, but this operand is {}", op.symbol(), what(v.width)),
                    )
                    .help("pick an element with `[i]` or reduce the vector with `norm(...)`"));
                }
            }
        } else if va.width != vb.width && va.width != 1 && vb.width != 1 {
            return Err(ExprError::new(
                e.at,
                ExprErrorClass::Width,
                format!("`{}` of {} and {}: the widths differ", op.symbol(), what(va.width), what(vb.width)),
            )
            .help("operands are element-wise: both of one width, or one of them a number"));
        }
        let len = va.width.max(vb.width);
        let dst = self.alloc(len);
        let step = |v: Val| usize::from(v.width != 1);
        self.ops.push(Op::Binary { op, dst, a: va.reg, sa: step(va), b: vb.reg, sb: step(vb), len });
        Ok(Val { reg: dst, width: len })
    }

    fn call(&mut self, e: &Expr, name: &str, args: &[Expr]) -> Result<Val, ExprError> {
        let Some(&(_, arity, _)) = FUNCTIONS.iter().find(|f| f.0 == name) else {
            return Err(ExprError::new(e.at, ExprErrorClass::Syntax, format!("unknown function `{name}`"))
                .help(suggest("functions", name, FUNCTIONS.iter().map(|f| f.0))));
        };
        if args.len() != arity {
            return Err(ExprError::new(
                e.at,
                ExprErrorClass::Syntax,
                format!("`{name}` takes {arity} argument(s), got {}", args.len()),
            ));
        }
        let mut vals = Vec::with_capacity(arity);
        for a in args {
            vals.push(self.compile(a)?);
        }
        let a = vals[0];
        match name {
            "abs" => self.unary_on(Un::Abs, a),
            "sqrt" => self.unary_on(Un::Sqrt, a),
            "min" => self.binary(e, BinOp::Min, (&args[0], a), (&args[1], vals[1])),
            "max" => self.binary(e, BinOp::Max, (&args[0], a), (&args[1], vals[1])),
            "norm" => {
                let dst = self.alloc(1);
                self.ops.push(Op::Norm { dst, a: a.reg, len: a.width });
                Ok(Val { reg: dst, width: 1 })
            }
            _ => {
                let b = vals[1];
                if a.width != b.width {
                    return Err(ExprError::new(
                        args[1].at,
                        ExprErrorClass::Width,
                        format!("`{name}` of {} and {}: the widths differ", what(a.width), what(b.width)),
                    ));
                }
                let dst = self.alloc(1);
                let (a, b, len) = (a.reg, b.reg, a.width);
                self.ops.push(if name == "dot" { Op::Dot { dst, a, b, len } } else { Op::Angle { dst, a, b, len } });
                Ok(Val { reg: dst, width: 1 })
            }
        }
    }

    fn unary_on(&mut self, op: Un, v: Val) -> Result<Val, ExprError> {
        let dst = self.alloc(v.width);
        self.ops.push(Op::Unary { op, dst, a: v.reg, len: v.width });
        Ok(Val { reg: dst, width: v.width })
    }
}

fn index_error(e: &Expr, i: usize, width: usize, of: &str) -> ExprError {
    let msg = if width == 1 {
        format!("{of} is a number, it has no element [{i}]")
    } else {
        format!("index [{i}] is out of range: {of} has {width} elements, [0] to [{}]", width - 1)
    };
    ExprError::new(e.at, ExprErrorClass::Width, msg)
}

#[inline]
fn truth(x: f64) -> f64 {
    if x > 0.5 {
        1.0
    } else {
        0.0
    }
}

impl Program {
    /// Resolves every `block.port` of `e` among `blocks` and compiles it.
    pub fn compile(e: &Expr, blocks: &[BlockInstance]) -> Result<Self, ExprError> {
        let mut c = Compiler { blocks, ops: Vec::new(), regs: 0 };
        let v = c.compile(e)?;
        let mut regs = vec![0.0; c.regs];
        let fast = specialise(&c.ops, &mut regs);
        Ok(Self { ops: c.ops, fast, regs, out: v.reg, width: v.width })
    }

    /// Width of the result (1 for a number).
    pub fn width(&self) -> usize {
        self.width
    }

    /// Sets the signal-buffer slot of every output read: `slot(block, port)` is its first slot.
    pub fn link(&mut self, slot: impl Fn(usize, usize) -> usize) {
        for op in &mut self.ops {
            if let Op::Load { block, port, first, src, .. } = op {
                *src = slot(*block, *port) + *first;
            }
        }
        self.fast = specialise(&self.ops, &mut self.regs);
    }

    /// Evaluates over the signal buffer at time `t`; returns the first element of the result.
    #[inline]
    pub fn eval(&mut self, signals: &[f64], t: f64) -> f64 {
        let r = &mut self.regs;
        for f in &self.fast {
            match *f {
                Fast::Load1 { dst, src } => r[dst] = signals[src],
                Fast::Load3 { dst, src } => {
                    let s: &[f64; 3] = signals[src..src + 3].try_into().expect("3 slots");
                    r[dst..dst + 3].copy_from_slice(s);
                }
                Fast::SigK { op, dst, src, k } => r[dst] = binary(op, signals[src], k),
                Fast::Un1 { op, dst, a } => r[dst] = unary(op, r[a]),
                Fast::Bin1 { op, dst, a, b } => r[dst] = binary(op, r[a], r[b]),
                Fast::Bin3 { op, dst, a, sa, b, sb } => {
                    let v = [0, 1, 2].map(|k| binary(op, r[a + k * sa], r[b + k * sb]));
                    r[dst..dst + 3].copy_from_slice(&v);
                }
                Fast::Norm3 { dst, a } => r[dst] = dot3(r, a, a).sqrt(),
                Fast::Dot3 { dst, a, b } => r[dst] = dot3(r, a, b),
                Fast::Angle3 { dst, a, b } => {
                    let n = (dot3(r, a, a) * dot3(r, b, b)).sqrt().max(1e-300);
                    r[dst] = (dot3(r, a, b) / n).clamp(-1.0, 1.0).acos().to_degrees();
                }
                Fast::Op(op) => generic(op, r, signals, t),
            }
        }
        r[self.out]
    }

    /// The same expression, evaluated later: [`Deferred::capture`] keeps only the values it
    /// reads at a tick, [`Deferred::value`] evaluates it on them (a `final` needs only the last
    /// tick's value, so it is evaluated once, when asked for).
    pub(crate) fn deferred(&self) -> Deferred {
        let mut program = self.clone();
        let mut loads = Vec::new();
        let mut at = 0;
        for op in &mut program.ops {
            if let Op::Load { len, src, .. } = op {
                loads.push((*src, *len, at));
                *src = at;
                at += *len;
            }
        }
        program.fast = specialise(&program.ops, &mut program.regs);
        Deferred { program, loads, snap: vec![0.0; at], t: 0.0 }
    }

    /// Evaluates with the generic ops only (the reference [`Program::eval`] is checked against).
    #[cfg(test)]
    pub(crate) fn eval_generic(&mut self, signals: &[f64], t: f64) -> f64 {
        for op in &self.ops {
            generic(*op, &mut self.regs, signals, t);
        }
        self.regs[self.out]
    }
}

/// A [`Program`] evaluated on the values it read at one tick (see [`Program::deferred`]).
#[derive(Clone, Debug)]
pub(crate) struct Deferred {
    /// The program, its loads reading `snap`.
    program: Program,
    /// Per load: (signal slot, slots, offset in `snap`).
    loads: Vec<(usize, usize, usize)>,
    snap: Vec<f64>,
    t: f64,
}

impl Deferred {
    /// Keeps what the program reads at time `t` from the signal buffer. Allocates nothing.
    #[inline]
    pub(crate) fn capture(&mut self, signals: &[f64], t: f64) {
        for &(src, len, at) in &self.loads {
            if len == 1 {
                self.snap[at] = signals[src];
            } else {
                self.snap[at..at + len].copy_from_slice(&signals[src..src + len]);
            }
        }
        self.t = t;
    }

    /// The program's value at the tick captured last: bit for bit what [`Program::eval`]
    /// gave then (the same ops on the same numbers).
    pub(crate) fn value(&self) -> f64 {
        self.program.clone().eval(&self.snap, self.t)
    }
}

/// One generic op, any width.
#[inline]
fn generic(op: Op, r: &mut [f64], signals: &[f64], t: f64) {
    match op {
        Op::Const { dst, v } => r[dst] = v,
        Op::Time { dst } => r[dst] = t,
        Op::Load { dst, len, src, .. } => r[dst..dst + len].copy_from_slice(&signals[src..src + len]),
        Op::Copy { dst, src } => r[dst] = r[src],
        Op::Unary { op, dst, a, len } => {
            for k in 0..len {
                r[dst + k] = unary(op, r[a + k]);
            }
        }
        Op::Binary { op, dst, a, sa, b, sb, len } => {
            for k in 0..len {
                let (x, y) = (r[a + k * sa], r[b + k * sb]);
                r[dst + k] = binary(op, x, y);
            }
        }
        Op::Norm { dst, a, len } => r[dst] = r[a..a + len].iter().map(|x| x * x).sum::<f64>().sqrt(),
        Op::Dot { dst, a, b, len } => r[dst] = dot(&r[a..a + len], &r[b..b + len]),
        Op::Angle { dst, a, b, len } => {
            let (x, y) = (&r[a..a + len], &r[b..b + len]);
            let n = (dot(x, x) * dot(y, y)).sqrt().max(1e-300);
            r[dst] = (dot(x, y) / n).clamp(-1.0, 1.0).acos().to_degrees();
        }
    }
}

#[inline]
fn unary(op: Un, x: f64) -> f64 {
    match op {
        Un::Neg => -x,
        Un::Not => 1.0 - truth(x),
        Un::Abs => x.abs(),
        Un::Sqrt => x.sqrt(),
    }
}

/// `dot` of the 3-vectors at registers `a` and `b`: `iter().sum()` starts from -0.0, and
/// `-0.0 + x == x` bit for bit, so this is [`dot`]'s value.
#[inline]
fn dot3(r: &[f64], a: usize, b: usize) -> f64 {
    let (x, y): (&[f64; 3], &[f64; 3]) =
        (r[a..a + 3].try_into().expect("3 registers"), r[b..b + 3].try_into().expect("3 registers"));
    x[0] * y[0] + x[1] * y[1] + x[2] * y[2]
}

#[inline]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

#[inline]
fn binary(op: BinOp, x: f64, y: f64) -> f64 {
    let b = |c: bool| if c { 1.0 } else { 0.0 };
    match op {
        BinOp::Add => x + y,
        BinOp::Sub => x - y,
        BinOp::Mul => x * y,
        BinOp::Div => x / y,
        BinOp::Lt => b(x < y),
        BinOp::Le => b(x <= y),
        BinOp::Gt => b(x > y),
        BinOp::Ge => b(x >= y),
        BinOp::Eq => b(x == y),
        BinOp::Ne => b(x != y),
        BinOp::And => b(x > 0.5 && y > 0.5),
        BinOp::Or => b(x > 0.5 || y > 0.5),
        BinOp::Min => x.min(y),
        BinOp::Max => x.max(y),
    }
}
