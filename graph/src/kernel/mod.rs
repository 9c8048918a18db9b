//! The compiled schedule: blocks that can describe their arithmetic as
//! straight-line code ([`Block::lower`](crate::Block::lower)) are fused, run
//! by run of consecutive blocks in the schedule, into one native function per
//! phase (Cranelift), so a diagram of many small blocks runs at the speed of
//! the same arithmetic written by hand. Results are bit for bit those of the
//! blocks' own `output`/`update`: the lowered code does the same IEEE
//! operations in the same order, and `tests/fused.rs` checks it.
//!
//! Blocks that do not lower (the default) run through their trait methods,
//! between the fused groups, as before. If the host is not supported by
//! Cranelift, every block runs that way.

mod fuse;
mod ir;
mod jit;

pub use fuse::validate;
pub use ir::{Code, Lowered, Op, V};

use crate::block::Tick;
use crate::diagram::Diagram;
use fuse::{Group, Inst, Member};
use std::collections::HashMap;
use std::ops::Range;

/// One step of the output phase.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Step {
    /// A block called through its trait.
    Block(usize),
    /// A fused group, by index.
    Group(usize),
}

/// The plan of a run: output-phase steps, the blocks still called through
/// their trait, and the compiled groups with their state.
pub(crate) struct Plan {
    pub steps: Vec<Step>,
    /// Per block: the fused group it runs in, if any.
    pub group_of: Vec<Option<usize>>,
    pub interpreted: Vec<usize>,
    pub state: Vec<f64>,
    initial_state: Vec<f64>,
    /// True if fused code reads the tick's time.
    uses_time: bool,
    pub compiled: Option<jit::Compiled>,
}

impl Plan {
    /// Every block through its trait, in schedule order.
    pub fn interpreted(d: &Diagram) -> Self {
        Plan {
            steps: d.order.iter().map(|&b| Step::Block(b)).collect(),
            group_of: vec![None; d.blocks.len()],
            interpreted: (0..d.blocks.len()).collect(),
            state: Vec::new(),
            initial_state: Vec::new(),
            uses_time: false,
            compiled: None,
        }
    }

    /// Fuses runs of lowered blocks. `input_slot[b][p]` is the signal slot
    /// feeding input `p` of block `b`, `output_slot[b][p]` the first slot of
    /// its output `p`. Falls back to [`Plan::interpreted`] if compiling fails.
    pub fn fused(d: &Diagram, input_slot: &[Vec<usize>], output_slot: &[Vec<usize>]) -> Self {
        let mut groups: Vec<Group> = Vec::new();
        let mut steps = Vec::with_capacity(d.order.len());
        let mut state = Vec::new();
        let mut interpreted = Vec::new();
        let mut open = false;
        for &b in &d.order {
            let inst = &d.blocks[b];
            let lowered = inst.block.lower().filter(|l| validate(l, &inst.inputs, &inst.outputs).is_ok());
            let Some(l) = lowered else {
                steps.push(Step::Block(b));
                interpreted.push(b);
                open = false;
                continue;
            };
            if !open {
                groups.push(Group::default());
                steps.push(Step::Group(groups.len() - 1));
                open = true;
            }
            let state_base = state.len();
            state.extend_from_slice(&l.state);
            groups.last_mut().expect("a group is open").members.push(Member {
                block: b,
                lowered: l,
                input_slot: input_slot[b].clone(),
                output_slot: output_slot[b].clone(),
                state_base,
            });
        }
        if groups.is_empty() {
            return Plan::interpreted(d);
        }
        // A group's update can join its output code when every signal it reads
        // is written by then: by a block no later in the schedule.
        let position: HashMap<usize, usize> = d.order.iter().enumerate().map(|(i, &b)| (b, i)).collect();
        let mut writer = HashMap::new();
        for (b, slots) in output_slot.iter().enumerate() {
            for (port, &s) in d.blocks[b].outputs.iter().zip(slots) {
                for e in 0..port.ty.width() {
                    writer.insert(s + e, position[&b]);
                }
            }
        }
        let programs: Vec<_> = groups
            .iter()
            .map(|g| {
                let last = g.members.last().map_or(0, |m| position[&m.block]);
                g.programs(g.update_reads().all(|s| writer[&s] <= last))
            })
            .collect();
        // The lean variant serves only a group that is the whole diagram.
        let whole = interpreted.is_empty() && programs.len() == 1 && programs[0].update.is_empty();
        match jit::compile(&programs, whole) {
            Ok(c) => {
                let mut group_of = vec![None; d.blocks.len()];
                for (gi, g) in groups.iter().enumerate() {
                    for m in &g.members {
                        group_of[m.block] = Some(gi);
                    }
                }
                let uses_time =
                    programs.iter().flat_map(|p| p.output.iter().chain(&p.update)).any(|i| *i == Inst::Time);
                Plan { steps, group_of, interpreted, initial_state: state.clone(), state, uses_time, compiled: Some(c) }
            }
            Err(_) => Plan::interpreted(d),
        }
    }

    /// Runs the output phase of group `g`; true if an output it wrote is not finite.
    #[inline]
    pub fn output(&mut self, g: usize, signals: &mut [f64], t: f64) -> bool {
        match &self.compiled {
            // SAFETY: every slot the group's code addresses was taken from the
            // layout of `signals` and `state` this plan was made for.
            Some(c) => unsafe { (c.phases[g].output)(signals.as_mut_ptr(), self.state.as_mut_ptr(), t) != 0 },
            None => false,
        }
    }

    /// When one group is the whole diagram, with its update merged: runs
    /// ticks `ticks` (period `dt`) storing only the signals its own code
    /// reads back. Returns the first tick not done and whether it failed (an
    /// output not finite; the state has advanced all the same: [`Plan::reset`]
    /// and a replay find the culprit). `None` when the plan is not of that shape.
    pub fn lean_run(&mut self, signals: &mut [f64], ticks: Range<u64>, dt: f64) -> Option<(u64, bool)> {
        let lean = self.compiled.as_ref()?.phases[0].lean?;
        let (s, x) = (signals.as_mut_ptr(), self.state.as_mut_ptr());
        for k in ticks.clone() {
            let t = if self.uses_time { Tick::new(k, dt).t } else { 0.0 };
            // SAFETY: as in `output`.
            if unsafe { lean(s, x, t) } != 0 {
                return Some((k, true));
            }
        }
        Some((ticks.end, false))
    }

    /// Puts the fused blocks' state back to tick 0.
    pub fn reset(&mut self) {
        self.state.copy_from_slice(&self.initial_state);
    }

    /// Runs the update phase of every group.
    #[inline]
    pub fn update(&mut self, signals: &mut [f64], t: f64) {
        if let Some(c) = &self.compiled {
            for update in c.phases.iter().filter_map(|p| p.update) {
                // SAFETY: as in `output`.
                unsafe { update(signals.as_mut_ptr(), self.state.as_mut_ptr(), t) }
            }
        }
    }
}

#[cfg(test)]
mod tests;
