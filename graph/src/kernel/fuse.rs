//! Fusing: runs of lowered blocks, consecutive in the schedule, become one
//! group whose code addresses the signal buffer and a state buffer directly.

use super::ir::{Code, Lowered, Op, V};
use crate::port::{InputPort, OutputPort};
use std::collections::HashMap;

/// A resolved instruction of a group: operands are indices of earlier
/// value-producing instructions of the same program.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Inst {
    /// Reads signal slot `.0`.
    Load(usize),
    /// Reads state slot `.0`.
    LoadState(usize),
    Const(f64),
    /// The tick's simulated time.
    Time,
    Add(u32, u32),
    Sub(u32, u32),
    Mul(u32, u32),
    Div(u32, u32),
    Neg(u32),
    Sqrt(u32),
    SelectLt(u32, u32, u32, u32),
    /// Writes value `.1` to signal slot `.0`.
    Store(usize, u32),
    /// Writes value `.1` to state slot `.0`.
    StoreState(usize, u32),
}

/// A group's code: the output phase (with the update phase merged in, or
/// not), and the update phase when it is not merged.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Programs {
    pub output: Vec<Inst>,
    pub update: Vec<Inst>,
}

/// One block of a group: its code and where its ports and state live.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Member {
    /// Block index.
    pub block: usize,
    /// Its code.
    pub lowered: Lowered,
    /// The signal slot feeding each input port.
    pub input_slot: Vec<usize>,
    /// The first signal slot of each output port.
    pub output_slot: Vec<usize>,
    /// Its first slot in the state buffer.
    pub state_base: usize,
}

/// Consecutive blocks of the schedule, fused.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Group {
    /// The blocks, in schedule order.
    pub members: Vec<Member>,
}

impl Group {
    /// The signal slots the update phase reads.
    pub fn update_reads(&self) -> impl Iterator<Item = usize> + '_ {
        self.members.iter().flat_map(|m| reads(m, &m.lowered.update))
    }

    /// The group's programs. An input that an earlier block of the group
    /// wrote is taken from that block's value, not reloaded. With `merge`
    /// (legal when every signal the update phase reads is final once the
    /// group's outputs are), each block's update code joins the output program
    /// right after the last block it needs: its own output code has read its
    /// state, and the inputs it reads are written. No other code reads a
    /// block's state, so this is the two-phase tick, with short-lived values.
    pub fn programs(&self, merge: bool) -> Programs {
        let mut p = Programs::default();
        let mut written = HashMap::new();
        let mut after: Vec<Vec<usize>> = vec![Vec::new(); self.members.len()];
        if merge {
            let writer: HashMap<usize, usize> = self
                .members
                .iter()
                .enumerate()
                .flat_map(|(i, m)| {
                    m.lowered.output.ops().iter().filter_map(move |op| match *op {
                        Op::Output { port, elem, .. } => Some((m.output_slot[port] + elem, i)),
                        _ => None,
                    })
                })
                .collect();
            for (i, m) in self.members.iter().enumerate() {
                let ready = reads(m, &m.lowered.update).filter_map(|s| writer.get(&s).copied()).fold(i, usize::max);
                after[ready].push(i);
            }
        }
        for (j, m) in self.members.iter().enumerate() {
            append(&mut p.output, m.lowered.output.ops(), m, Some(&mut written));
            for &i in &after[j] {
                let u = &self.members[i];
                append(&mut p.output, u.lowered.update.ops(), u, Some(&mut written));
            }
        }
        if !merge {
            for m in &self.members {
                append(&mut p.update, m.lowered.update.ops(), m, None);
            }
        }
        p
    }
}

/// The signal slots `code` of member `m` reads.
fn reads<'a>(m: &'a Member, code: &'a Code) -> impl Iterator<Item = usize> + 'a {
    code.ops().iter().filter_map(|op| match *op {
        Op::Input { port, elem } => Some(m.input_slot[port] + elem),
        _ => None,
    })
}

/// Checks that `l` is well formed for a block with these ports: operands
/// come before their use, ports and elements exist, the output code reads
/// only direct-feedthrough inputs and writes every output element exactly
/// once, and only the update code writes the state.
pub fn validate(l: &Lowered, inputs: &[InputPort], outputs: &[OutputPort]) -> Result<(), String> {
    for (phase, code) in [("output", &l.output), ("update", &l.update)] {
        let ops = code.ops();
        for (i, op) in ops.iter().enumerate() {
            let at = || format!("{phase} op {i} ({op:?})");
            if op.operands().any(|V(v)| v as usize >= i || !ops[v as usize].is_value()) {
                return Err(format!("{}: an operand is not an earlier value", at()));
            }
            match *op {
                Op::Input { port, elem } => {
                    let p = inputs.get(port).ok_or_else(|| format!("{}: no input port {port}", at()))?;
                    if elem >= p.ty.width() {
                        return Err(format!("{}: `{}` has {} elements", at(), p.name, p.ty.width()));
                    }
                    if phase == "output" && !p.feedthrough {
                        return Err(format!("{}: `{}` is not direct feedthrough", at(), p.name));
                    }
                }
                Op::State(e) | Op::SetState { elem: e, .. } if e >= l.state.len() => {
                    return Err(format!("{}: the state has {} elements", at(), l.state.len()));
                }
                Op::SetState { .. } if phase == "output" => return Err(format!("{}: state written in output", at())),
                Op::Output { .. } if phase == "update" => return Err(format!("{}: output written in update", at())),
                Op::Output { port, elem, .. } => {
                    let p = outputs.get(port).ok_or_else(|| format!("{}: no output port {port}", at()))?;
                    if elem >= p.ty.width() {
                        return Err(format!("{}: `{}` has {} elements", at(), p.name, p.ty.width()));
                    }
                }
                _ => {}
            }
        }
    }
    let written: Vec<(usize, usize)> = l
        .output
        .ops()
        .iter()
        .filter_map(|op| match *op {
            Op::Output { port, elem, .. } => Some((port, elem)),
            _ => None,
        })
        .collect();
    for (pi, p) in outputs.iter().enumerate() {
        for e in 0..p.ty.width() {
            let n = written.iter().filter(|&&w| w == (pi, e)).count();
            if n != 1 {
                return Err(format!("output `{}` element {e} is written {n} times (must be once)", p.name));
            }
        }
    }
    Ok(())
}

fn append(prog: &mut Vec<Inst>, ops: &[Op], m: &Member, mut written: Option<&mut HashMap<usize, u32>>) {
    let mut local = Vec::with_capacity(ops.len());
    for op in ops {
        let val = |v: V| local[v.0 as usize];
        let inst = match *op {
            Op::Input { port, elem } => {
                let slot = m.input_slot[port] + elem;
                if let Some(&v) = written.as_ref().and_then(|m| m.get(&slot)) {
                    local.push(v);
                    continue;
                }
                Inst::Load(slot)
            }
            Op::State(e) => Inst::LoadState(m.state_base + e),
            Op::Const(c) => Inst::Const(c),
            Op::Time => Inst::Time,
            Op::Add(a, b) => Inst::Add(val(a), val(b)),
            Op::Sub(a, b) => Inst::Sub(val(a), val(b)),
            Op::Mul(a, b) => Inst::Mul(val(a), val(b)),
            Op::Div(a, b) => Inst::Div(val(a), val(b)),
            Op::Neg(a) => Inst::Neg(val(a)),
            Op::Sqrt(a) => Inst::Sqrt(val(a)),
            Op::SelectLt { a, b, then, other } => Inst::SelectLt(val(a), val(b), val(then), val(other)),
            Op::Output { port, elem, v } => {
                let slot = m.output_slot[port] + elem;
                if let Some(map) = written.as_mut() {
                    map.insert(slot, val(v));
                }
                Inst::Store(slot, val(v))
            }
            Op::SetState { elem, v } => Inst::StoreState(m.state_base + elem, val(v)),
        };
        prog.push(inst);
        // Non-value ops get a placeholder so `local` stays indexed by op.
        local.push(prog.len() as u32 - 1);
    }
}

/// The values of an output program whose finiteness must be tested so that
/// the test fails exactly when any stored value is NaN or infinite. A
/// non-finite operand of `+`, `-`, `*`, negation, `sqrt`, or the numerator of
/// `/`, always makes the result non-finite; so a stored value that flows into
/// a tested value through such operations needs no test of its own. Selects
/// and denominators (`x / inf = 0`) can hide one and do not carry coverage.
pub(crate) fn checks(prog: &[Inst]) -> Vec<u32> {
    let (mut need, mut covered) = (vec![false; prog.len()], vec![false; prog.len()]);
    let mut tested = Vec::new();
    for (i, inst) in prog.iter().enumerate().rev() {
        let carries: &[u32] = match inst {
            Inst::Store(_, x) => {
                need[*x as usize] = true;
                continue;
            }
            Inst::Add(a, b) | Inst::Sub(a, b) | Inst::Mul(a, b) => &[*a, *b],
            Inst::Neg(a) | Inst::Sqrt(a) | Inst::Div(a, _) => &[*a],
            _ => &[],
        };
        if need[i] && !covered[i] {
            tested.push(i as u32);
            covered[i] = true;
        }
        if covered[i] {
            for &a in carries {
                covered[a as usize] = true;
            }
        }
    }
    tested.reverse();
    tested
}
