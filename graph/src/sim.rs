//! Running a diagram: the two-phase tick over a flat signal buffer.
//!
//! All signals live in one `Vec<f64>` sized at start-up; a tick gathers each
//! block's inputs into its own preallocated buffer, calls `output` in schedule
//! order, checks that every signal is finite, hands the buffer to the
//! recorder and to the declared metrics ([`crate::metrics`]), then calls
//! every `update`. Nothing is allocated per tick.
//! Runs of blocks that lower to straight-line code are fused and run as
//! native code ([`crate::kernel`]); [`Simulation::interpreted`] turns that off.

use crate::block::{Block, Tick};
use crate::diagram::Diagram;
use crate::kernel::{Plan, Step};
use crate::metrics::{CheckOutcome, MetricValue};
use crate::port::PortType;
use crate::record::{ChannelSpec, Extras, RecordError, RecordMeta, RecordStats, Recorder, DEFAULT_QUEUE_SLOTS};
use crate::signals::{Inputs, Outputs};
use std::fmt;
use std::ops::Range;
use std::path::Path;

/// A copy of one wire's values: `len` slots from `src` (signal buffer) to `dst` (input buffer).
#[derive(Clone, Copy, Debug)]
struct Copy {
    src: usize,
    dst: usize,
    len: usize,
}

/// A run-time failure: a block produced a value that is not finite.
#[derive(Clone, Debug, PartialEq)]
pub struct RunError {
    /// Block that wrote the value.
    pub block: String,
    /// Its kind.
    pub kind: String,
    /// Output port.
    pub port: String,
    /// Element index within the port.
    pub element: usize,
    /// The value (NaN or infinite).
    pub value: f64,
    /// Tick index and simulated time (s).
    pub tick: u64,
    /// Simulated time (s).
    pub t: f64,
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "block `{}` (kind `{}`) wrote {} to output `{}` (element {}) at t = {} s (tick {})",
            self.block, self.kind, self.value, self.port, self.element, self.t, self.tick
        )?;
        write!(
            f,
            "\n  help: check the block's inputs and parameters at that time; record its inputs to see what it was fed"
        )
    }
}

impl std::error::Error for RunError {}

/// A diagram being simulated.
pub struct Simulation {
    diagram: Diagram,
    signals: Vec<f64>,
    out_range: Vec<Range<usize>>,
    out_off: Vec<Vec<usize>>,
    /// Every block's inputs, one flat buffer; block `b` owns `in_range[b]`.
    inputs: Vec<f64>,
    in_range: Vec<Range<usize>>,
    in_off: Vec<Vec<usize>>,
    /// Every wire's copy, grouped by destination block: feedthrough ones
    /// (before `output`) in `feed[b]`, state ones (before `update`) in `state[b]`.
    copies: Vec<Copy>,
    feed: Vec<Range<usize>>,
    state: Vec<Range<usize>>,
    dt: f64,
    tick: u64,
    ticks_total: u64,
    recorder: Option<Recorder>,
    plan: Plan,
    /// The signal buffer at tick 0, to replay a fused run that failed.
    initial_signals: Vec<f64>,
    /// The error of a failed tick: every later `step` returns it again.
    failed: Option<RunError>,
}

fn offsets(types: impl Iterator<Item = PortType>) -> Vec<usize> {
    let mut v = vec![0];
    for t in types {
        v.push(v.last().copied().unwrap_or(0) + t.width());
    }
    v
}

impl Simulation {
    /// Lays out the signal buffer and the per-block input buffers, and fuses
    /// runs of lowered blocks into native code.
    pub fn new(diagram: Diagram) -> Self {
        let mut sim = Self::interpreted(diagram);
        let d = &sim.diagram;
        let output_slot: Vec<Vec<usize>> = (0..d.blocks.len())
            .map(|b| (0..d.blocks[b].outputs.len()).map(|p| sim.signal_range(b, p).start).collect())
            .collect();
        let mut input_slot: Vec<Vec<usize>> = d.blocks.iter().map(|b| vec![0; b.inputs.len()]).collect();
        for w in &d.wires {
            input_slot[w.to.0][w.to.1] = output_slot[w.from.0][w.from.1];
        }
        sim.plan = Plan::fused(d, &input_slot, &output_slot);
        sim.initial_signals = sim.signals.clone();
        sim
    }

    /// Like [`Self::new`], but every block runs through its `output` and
    /// `update` (no fused native code): the reference the fused run is
    /// checked against.
    pub fn interpreted(diagram: Diagram) -> Self {
        let n = diagram.blocks.len();
        let mut out_range = Vec::with_capacity(n);
        let mut out_off = Vec::with_capacity(n);
        let mut start = 0;
        for b in &diagram.blocks {
            let off = offsets(b.outputs.iter().map(|p| p.ty));
            let end = start + off.last().copied().unwrap_or(0);
            out_range.push(start..end);
            out_off.push(off);
            start = end;
        }
        let mut signals = vec![0.0; start];
        for (bi, b) in diagram.blocks.iter().enumerate() {
            for (pi, p) in b.outputs.iter().enumerate() {
                let s = out_range[bi].start;
                p.ty.fill_initial(&mut signals[s + out_off[bi][pi]..s + out_off[bi][pi + 1]]);
            }
        }
        let in_off: Vec<Vec<usize>> = diagram.blocks.iter().map(|b| offsets(b.inputs.iter().map(|p| p.ty))).collect();
        let mut in_range = Vec::with_capacity(n);
        let mut at = 0;
        for o in &in_off {
            let w = o.last().copied().unwrap_or(0);
            in_range.push(at..at + w);
            at += w;
        }
        let mut inputs = vec![0.0; at];
        for (bi, b) in diagram.blocks.iter().enumerate() {
            for (pi, p) in b.inputs.iter().enumerate() {
                let s = in_range[bi].start;
                p.ty.fill_initial(&mut inputs[s + in_off[bi][pi]..s + in_off[bi][pi + 1]]);
            }
        }
        let mut copies = Vec::with_capacity(diagram.wires.len());
        let (mut feed, mut state) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for db in 0..n {
            for phase_feedthrough in [true, false] {
                let first = copies.len();
                for w in diagram.wires.iter().filter(|w| w.to.0 == db) {
                    let (sb, sp) = w.from;
                    let dp = w.to.1;
                    let port = &diagram.blocks[db].inputs[dp];
                    if port.feedthrough == phase_feedthrough {
                        copies.push(Copy {
                            src: out_range[sb].start + out_off[sb][sp],
                            dst: in_range[db].start + in_off[db][dp],
                            len: port.ty.width(),
                        });
                    }
                }
                if phase_feedthrough {
                    feed.push(first..copies.len());
                } else {
                    state.push(first..copies.len());
                }
            }
        }
        let mut diagram = diagram;
        diagram.metrics.link(|b, p| out_range[b].start + out_off[b][p]);
        let dt = 1.0 / diagram.rate_hz;
        let ticks_total = (diagram.duration_s * diagram.rate_hz).round() as u64;
        let plan = Plan::interpreted(&diagram);
        Self {
            diagram,
            signals,
            out_range,
            out_off,
            inputs,
            in_range,
            in_off,
            copies,
            feed,
            state,
            dt,
            tick: 0,
            ticks_total,
            recorder: None,
            plan,
            initial_signals: Vec::new(),
            failed: None,
        }
    }

    /// Records the diagram's `record:` signals to the MCAP file `path` from the next tick on.
    pub fn record_to(&mut self, path: &Path) -> Result<(), RecordError> {
        self.record_to_with(path, Extras::default())
    }

    /// [`Self::record_to`], writing `extras` too (provenance, attachments, derived channels).
    pub fn record_to_with(&mut self, path: &Path, extras: Extras) -> Result<(), RecordError> {
        let d = &self.diagram;
        let channels = d
            .record
            .iter()
            .map(|p| {
                let b = &d.blocks[p.block];
                ChannelSpec {
                    topic: format!("/{}/{}", b.name, b.outputs[p.port].name),
                    ty: b.outputs[p.port].ty,
                    offset: self.out_range[p.block].start + self.out_off[p.block][p.port],
                    every: p.every,
                }
            })
            .collect();
        let meta = RecordMeta {
            diagram: d.name.clone(),
            rate_hz: d.rate_hz,
            duration_s: self.ticks_total as f64 * self.dt,
            plots: if d.plots.is_null() { String::new() } else { serde_yaml::to_string(&d.plots).unwrap_or_default() },
        };
        self.recorder = Some(Recorder::with_extras(path, &meta, channels, DEFAULT_QUEUE_SLOTS, extras)?);
        Ok(())
    }

    /// Closes the recording, if any: drains the queue and writes the file's summary.
    pub fn finish(&mut self) -> Result<Option<RecordStats>, RecordError> {
        self.recorder.take().map(Recorder::finish).transpose()
    }

    /// True once writing the recording has failed (disk full...): stop the run and call
    /// [`finish`](Self::finish), which reports the error.
    pub fn recording_failed(&self) -> bool {
        self.recorder.as_ref().is_some_and(Recorder::failed)
    }

    /// The diagram being run.
    pub fn diagram(&self) -> &Diagram {
        &self.diagram
    }

    /// Overrides the number of ticks to run (from a duration in s).
    pub fn set_duration(&mut self, duration_s: f64) {
        self.ticks_total = (duration_s * self.diagram.rate_hz).round() as u64;
    }

    /// Total ticks of the run.
    pub fn ticks_total(&self) -> u64 {
        self.ticks_total
    }

    /// Index of the next tick.
    pub fn tick_index(&self) -> u64 {
        self.tick
    }

    /// Simulated time of the next tick (s).
    pub fn time(&self) -> f64 {
        self.tick as f64 * self.dt
    }

    /// True when the whole duration has run.
    pub fn done(&self) -> bool {
        self.tick >= self.ticks_total
    }

    /// Every declared metric's value over the ticks run so far (see [`crate::metrics`]).
    pub fn metrics(&self) -> Vec<MetricValue> {
        self.diagram.metrics.values()
    }

    /// Every declared check's outcome over the ticks run so far.
    pub fn checks(&self) -> Vec<CheckOutcome> {
        self.diagram.metrics.outcomes()
    }

    /// How many blocks run as fused native code (the others are called through `output`/`update`).
    pub fn fused_blocks(&self) -> usize {
        self.diagram.blocks.len() - self.plan.interpreted.len()
    }

    /// The fused group block `block` runs in (numbered from 0 in schedule
    /// order), or `None` if it is called through `output`/`update`.
    pub fn fused_group(&self, block: usize) -> Option<usize> {
        self.plan.group_of.get(block).copied().flatten()
    }

    /// The flat signal buffer (every output's value at the last tick).
    pub fn signals(&self) -> &[f64] {
        &self.signals
    }

    /// Slot range of output `port` of block `block` in [`Self::signals`].
    pub fn signal_range(&self, block: usize, port: usize) -> Range<usize> {
        let s = self.out_range[block].start;
        s + self.out_off[block][port]..s + self.out_off[block][port + 1]
    }

    /// The value of output `"block.port"` at the last tick.
    pub fn value(&self, signal: &str) -> Option<&[f64]> {
        let (b, p) = signal.split_once('.')?;
        let bi = self.diagram.block_index(b)?;
        let pi = self.diagram.blocks[bi].outputs.iter().position(|o| o.name == p)?;
        Some(&self.signals[self.signal_range(bi, pi)])
    }

    /// One tick: outputs in schedule order, finiteness check, recording,
    /// updates. After an error the simulation stays at the failed tick and
    /// returns the same error again.
    pub fn step(&mut self) -> Result<(), RunError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let tick = Tick::new(self.tick, self.dt);
        let mut bad = false;
        for i in 0..self.plan.steps.len() {
            let b = match self.plan.steps[i] {
                Step::Block(b) => b,
                Step::Group(g) => {
                    bad |= self.plan.output(g, &mut self.signals, tick.t);
                    continue;
                }
            };
            gather(&self.signals, &mut self.inputs, &self.copies[self.feed[b].clone()]);
            let u = Inputs::new(&self.inputs[self.in_range[b].clone()], &self.in_off[b]);
            let mut y = Outputs::new(&mut self.signals[self.out_range[b].clone()], &self.out_off[b]);
            self.diagram.blocks[b].block.output(&tick, &u, &mut y);
        }
        // Every output lives in one contiguous buffer: one scan of it (long enough to
        // vectorize) instead of one per block called through its trait (1.5 k instructions per
        // tick on Experiment 1's 17). It sees the fused groups' outputs too, which flag their
        // own non-finite values anyway, so the verdict is the same.
        bad |= !all_finite(&self.signals);
        if bad {
            let e = self.non_finite(&tick);
            self.failed = Some(e.clone());
            return Err(e);
        }
        if let Some(rec) = self.recorder.as_mut() {
            rec.record(self.tick, &self.signals);
        }
        self.diagram.metrics.sample(&self.signals, tick.t, self.dt);
        self.plan.update(&mut self.signals, tick.t);
        for &b in &self.plan.interpreted {
            gather(&self.signals, &mut self.inputs, &self.copies[self.state[b].clone()]);
            let u = Inputs::new(&self.inputs[self.in_range[b].clone()], &self.in_off[b]);
            let block: &mut dyn Block = self.diagram.blocks[b].block.as_mut();
            block.update(&tick, &u);
        }
        self.tick += 1;
        Ok(())
    }

    /// Runs up to `n` ticks (fewer if the duration ends first).
    pub fn run_ticks(&mut self, n: u64) -> Result<(), RunError> {
        let end = (self.tick + n).min(self.ticks_total);
        // A diagram that is one fused group, unrecorded and without metrics: no
        // signal is read between its ticks, so all but the last run without
        // storing them. If one fails, the run is replayed from tick 0 with every
        // signal stored (it is deterministic), and `step` reports the failing tick.
        let lean = self.failed.is_none() && self.recorder.is_none() && self.diagram.metrics.is_empty();
        if lean && self.tick + 1 < end {
            if let Some((next, failed)) = self.plan.lean_run(&mut self.signals, self.tick..end - 1, self.dt) {
                self.tick = next;
                if failed {
                    self.replay_to(next);
                }
            }
        }
        while self.tick < end {
            self.step()?;
        }
        Ok(())
    }

    /// Resets a fully fused diagram to tick 0 and runs it to tick `to`.
    fn replay_to(&mut self, to: u64) {
        self.signals.copy_from_slice(&self.initial_signals);
        self.plan.reset();
        self.diagram.metrics.reset();
        self.tick = 0;
        while self.tick < to && self.step().is_ok() {}
    }

    /// Runs to the end of the duration.
    pub fn run(&mut self) -> Result<(), RunError> {
        self.run_ticks(u64::MAX - self.tick)
    }

    fn non_finite(&self, tick: &Tick) -> RunError {
        for &b in &self.diagram.order {
            let inst = &self.diagram.blocks[b];
            for (pi, p) in inst.outputs.iter().enumerate() {
                let r = self.signal_range(b, pi);
                if let Some((k, v)) = self.signals[r].iter().enumerate().find(|(_, v)| !v.is_finite()) {
                    return RunError {
                        block: inst.name.clone(),
                        kind: inst.kind.clone(),
                        port: p.name.clone(),
                        element: k,
                        value: *v,
                        tick: tick.index,
                        t: tick.t,
                    };
                }
            }
        }
        unreachable!("a non-finite value was found in the buffer but not in any port")
    }
}

/// True if no value is NaN or infinite; branch-free so it vectorizes.
#[inline]
fn all_finite(values: &[f64]) -> bool {
    const EXP: u64 = 0x7ff0_0000_0000_0000;
    values.iter().fold(0u64, |acc, v| acc | u64::from(v.to_bits() & EXP == EXP)) == 0
}

#[inline]
fn gather(signals: &[f64], buf: &mut [f64], copies: &[Copy]) {
    for c in copies {
        if c.len == 1 {
            // Scalars are most wires: skip the call to memmove.
            buf[c.dst] = signals[c.src];
        } else {
            buf[c.dst..c.dst + c.len].copy_from_slice(&signals[c.src..c.src + c.len]);
        }
    }
}
