//! The [`Block`] trait: the unit of computation of a diagram.
//!
//! A tick has two phases, as in Simulink and Drake:
//! 1. **output**: in schedule order, every block computes its outputs from its
//!    state and from its direct-feedthrough inputs of this tick;
//! 2. **update**: every block advances its state from `t` to `t + dt`, seeing
//!    all its inputs of this tick.
//!
//! Outputs therefore describe the system at time `t`; state advances after.

use crate::input_files::InputFiles;
use crate::kernel::Lowered;
use crate::params::{ParamError, Params};
use crate::port::{InputPort, OutputPort};
use crate::signals::{Inputs, Outputs};
use std::path::PathBuf;

/// Timing of the tick being computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tick {
    /// Index of the tick, from 0.
    pub index: u64,
    /// Simulated time at the start of the tick, `index * dt` (s).
    pub t: f64,
    /// Tick period (s).
    pub dt: f64,
}

impl Tick {
    /// The tick of index `index` at period `dt`.
    pub fn new(index: u64, dt: f64) -> Self {
        Self { index, t: index as f64 * dt, dt }
    }
}

/// A block of a diagram. Implementations keep the paper's math in a separate
/// pure core; the block only declares ports and moves values.
///
/// `output` and `update` run every tick and must not allocate, lock or do I/O.
pub trait Block: Send {
    /// Input ports, in index order. Called at build time only.
    fn inputs(&self) -> Vec<InputPort>;

    /// Output ports, in index order. Called at build time only.
    fn outputs(&self) -> Vec<OutputPort>;

    /// Computes the outputs at `tick.t` from the state and the
    /// direct-feedthrough inputs (non-feedthrough inputs hold stale values
    /// here and must not be read).
    fn output(&mut self, tick: &Tick, u: &Inputs, y: &mut Outputs);

    /// Advances the state from `tick.t` to `tick.t + tick.dt`. All inputs are
    /// current. The default does nothing (a stateless block).
    fn update(&mut self, tick: &Tick, u: &Inputs) {
        let _ = (tick, u);
    }

    /// This block's arithmetic as straight-line code, for the compiled
    /// schedule ([`crate::kernel`]); `None` (the default) keeps the block
    /// called through `output` and `update`. Called at build time only. The
    /// code must compute bit for bit what `output` and `update` compute from
    /// the block's state at build time (it is not called again later), with
    /// the same operations in the same order.
    fn lower(&self) -> Option<Lowered> {
        None
    }

    /// Checks, before tick 0, that the block can run ticks at times `0..=t_last` (s): a block
    /// that reads a file refuses a run outside the times the file holds, saying which times
    /// it holds and which the run needs. Called at build time only; the default accepts any.
    fn check_times(&self, t_last: f64) -> Result<(), String> {
        let _ = t_last;
        Ok(())
    }
}

/// What a block constructor may know about the diagram it is built into.
#[derive(Clone, Debug)]
pub struct BuildCtx {
    /// Tick period (s).
    pub dt: f64,
    /// Folder of the diagram file: relative file parameters resolve against it.
    pub base_dir: PathBuf,
    /// Where file parameters' bytes come from, and the log of what was read (the recording's
    /// provenance holds them): read files through [`read_file`](Self::read_file).
    pub files: InputFiles,
}

impl BuildCtx {
    /// The context of a diagram ticking every `dt` s whose files resolve against `base_dir`,
    /// reading files from disk.
    pub fn new(dt: f64, base_dir: impl Into<PathBuf>) -> Self {
        Self { dt, base_dir: base_dir.into(), files: InputFiles::new() }
    }

    /// Reads file parameter `path` (resolved with [`resolve`](Self::resolve)): its absolute
    /// path (for messages) and its bytes. A block reads its files only through this, so that
    /// a recording can hold them and `run --from` can use them again.
    pub fn read_file(&self, path: &str) -> (PathBuf, std::io::Result<Vec<u8>>) {
        let resolved = self.resolve(path);
        let absolute = std::path::absolute(&resolved).unwrap_or(resolved);
        let bytes = self.files.read(&absolute);
        (absolute, bytes)
    }

    /// Resolves a file parameter relative to the diagram's folder.
    pub fn resolve(&self, path: &str) -> PathBuf {
        let p = PathBuf::from(path);
        if p.is_absolute() {
            p
        } else {
            self.base_dir.join(p)
        }
    }
}

/// A block that can be named by `kind:` in a diagram.
pub trait BlockKind: Block + Sized + 'static {
    /// The `kind:` name, e.g. `"gain"`.
    const KIND: &'static str;
    /// One-line description for `pa-graph blocks`.
    const SUMMARY: &'static str;
    /// Parameter struct, deserialized from the diagram's `params:`.
    type Params: Params;

    /// Builds the block from validated parameters.
    fn build(params: Self::Params, ctx: &BuildCtx) -> Result<Self, ParamError>;
}
