//! # pa-graph engine
//!
//! Typed block diagrams: [`Block`]s with typed [`port`]s, wired by a YAML
//! [`diagram`], checked before tick 0, scheduled deterministically and run
//! by a [`Simulation`] with a two-phase tick (outputs, then state updates).
//!
//! Start with [`Block`], [`BlockKind`] and [`params!`]; test a block alone
//! with [`Harness`]; load and run a diagram with [`diagram::load_file`] and
//! [`Simulation`]. Small arithmetic blocks can [`Block::lower`] themselves
//! into straight-line code, which the [`kernel`] compiles to native code.
//! A diagram's `metrics:` and `checks:` ([`metrics`]) are computed online
//! while it runs: [`Simulation::metrics`], [`Simulation::checks`].

extern crate self as pa_graph_engine;

pub mod block;
pub mod diagram;
pub mod dot;
pub mod harness;
pub mod input_files;
pub mod kernel;
pub mod limits;
pub mod metrics;
pub mod params;
pub mod port;
pub mod record;
pub mod registry;
pub mod signals;
pub mod sim;

pub use block::{Block, BlockKind, BuildCtx, Tick};
pub use diagram::{Diagram, DiagramError};
pub use harness::Harness;
pub use metrics::{CheckOutcome, MetricValue};
pub use params::{check, ParamDoc, ParamError, Params};
pub use port::{InputPort, OutputPort, PortType};
pub use registry::Registry;
pub use signals::{Inputs, Outputs};
pub use sim::{RunError, Simulation};

#[doc(hidden)]
pub use serde;
#[doc(hidden)]
pub use serde_json;
#[doc(hidden)]
pub use serde_yaml;
