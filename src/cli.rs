//! The whole `pa-graph` command line as a library: [`Cli`] parses the arguments and runs a
//! subcommand with a block [`Registry`]. A user's crate adds its own block kinds and gets
//! every subcommand (`run`, `check`, `plot`, `sweep`, `blocks`, `schema`...) without a fork:
//!
//! ```no_run
//! let mut registry = pa_graph_blocks::registry();
//! // registry.add::<my_crate::MyBlock>();
//! std::process::exit(pa_graph::Cli::with_registry(registry).run());
//! ```
//! (examples/custom_block is such a crate.)

use clap::{Parser, Subcommand};
use pa_graph_engine::Registry;
use std::path::PathBuf;
use std::sync::OnceLock;

use crate::commands;

/// The registry every subcommand builds diagrams with (set once by [`Cli::run`]).
static REGISTRY: OnceLock<Registry> = OnceLock::new();

/// The block kinds of this process: those given to [`Cli::with_registry`], else the
/// library's ([`pa_graph_blocks::registry`]).
pub fn registry() -> &'static Registry {
    REGISTRY.get_or_init(pa_graph_blocks::registry)
}

/// The `pa-graph` command line with the block kinds it builds diagrams from.
pub struct Cli {
    registry: Registry,
}

impl Cli {
    /// The command line with the library's block kinds ([`pa_graph_blocks::registry`]).
    pub fn new() -> Self {
        Self::with_registry(pa_graph_blocks::registry())
    }

    /// The command line with `registry`'s block kinds (the library's and a user's own).
    pub fn with_registry(registry: Registry) -> Self {
        Self { registry }
    }

    /// Parses the process's arguments, runs the subcommand and returns the exit status
    /// (0 success, 1 error, 3 a failed check). Call once per process: the first registry
    /// given is the one every later call uses.
    pub fn run(self) -> i32 {
        let _ = REGISTRY.set(self.registry);
        dispatch(Args::parse())
    }
}

impl Default for Cli {
    fn default() -> Self {
        Self::new()
    }
}

/// Progressive automation of periodic contact tasks, as typed block diagrams.
#[derive(Parser)]
#[command(name = "pa-graph", version, about)]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a diagram, record it to DIR/<name>.mcap, print its metrics and checks (exit status 3
    /// if a check failed).
    Run {
        /// The diagram (YAML).
        #[arg(required_unless_present = "from")]
        file: Option<PathBuf>,
        /// Rerun a recording's configuration (its diagram text, `--set`s and duration);
        /// further `--set`s apply on top.
        #[arg(long, value_name = "RUN.mcap", conflicts_with_all = ["file", "duration"])]
        from: Option<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Override a parameter: block.param=value (value in YAML).
        #[arg(long = "set", value_name = "BLOCK.PARAM=VALUE")]
        set: Vec<String>,
        /// Simulated duration (s), instead of the diagram's.
        #[arg(long, allow_negative_numbers = true)]
        duration: Option<f64>,
        /// Print the report (metrics, checks) as JSON.
        #[arg(long)]
        json: bool,
        /// Add a metric, YAML as in `metrics:`: 'err: {rms: "ft.F_c[2] + 10", after: 5}'.
        #[arg(long = "metric", value_name = "'NAME: {REDUCER: EXPR, ...}'")]
        metric: Vec<String>,
        /// Add a check, YAML as in `checks:`: '{metric: err, max: 1.0}'.
        #[arg(long = "check", value_name = "'{metric: NAME, max: X}'")]
        check: Vec<String>,
        /// Pace ticks to the wall clock; reports tick lateness (p50, p99, max) at the end.
        #[arg(long)]
        realtime: bool,
        /// Serve the channels live over the Foxglove WebSocket protocol (default 127.0.0.1:8765).
        #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = "127.0.0.1:8765")]
        live: Option<String>,
    },
    /// Check a diagram and print its schedule.
    Check {
        /// The diagram (YAML).
        file: PathBuf,
        /// Override a parameter: block.param=value.
        #[arg(long = "set", value_name = "BLOCK.PARAM=VALUE")]
        set: Vec<String>,
        /// Print errors as JSON (`{"errors": [...]}`), for editors and CI.
        #[arg(long)]
        json: bool,
    },
    /// Print the diagram as Graphviz DOT (render with `dot -Tsvg`).
    Graph {
        /// The diagram (YAML).
        file: PathBuf,
    },
    /// Draw a recording's figures (its diagram's `plots:` section) to DIR/<file>.png and .svg.
    Plot {
        /// The recording (MCAP).
        file: PathBuf,
        /// Output folder (default: the recording's folder).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Take the figures from this diagram's `plots:` section instead of the recording's.
        #[arg(long, value_name = "FILE.yaml")]
        plots: Option<PathBuf>,
    },
    /// Rebuild a valid recording from a damaged one (a killed run, a full disk): every message
    /// of its complete chunks.
    Recover {
        /// The damaged recording (MCAP).
        broken: PathBuf,
        /// Where to write the repaired recording.
        fixed: PathBuf,
    },
    /// Run a sweep of scenarios in parallel, each recorded, and tabulate the paper's criteria
    /// (exit status 1 if one fails); `sweep merge` joins shards' tables.
    #[command(args_conflicts_with_subcommands = true)]
    Sweep {
        #[command(subcommand)]
        merge: Option<SweepCommand>,
        /// The sweep (YAML), e.g. diagrams/sweeps/envelope.yaml.
        file: Option<PathBuf>,
        /// Output folder for the recordings and the table (default out/sweeps/<name>).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Run only the K-th of N slices (every N-th scenario from the K-th), e.g. 2/4.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Worker threads (default: every core).
        #[arg(long)]
        jobs: Option<usize>,
        /// Only the scenarios matching one of these comma-separated names (`*`: any text).
        #[arg(long)]
        filter: Option<String>,
        /// Print the table as JSON lines.
        #[arg(long)]
        json: bool,
        /// An override added to every scenario (after its own): block.param=value.
        #[arg(long = "set", value_name = "BLOCK.PARAM=VALUE")]
        set: Vec<String>,
    },
    /// List block kinds, or show one with its ports and parameters.
    Blocks {
        /// A kind name.
        kind: Option<String>,
        /// List the kinds that can replace KIND with the same wiring.
        #[arg(long, value_name = "KIND")]
        compatible: Option<String>,
        /// Print the port contract of every kind as Markdown (docs/fig2-wiring.md).
        #[arg(long)]
        markdown: bool,
    },
    /// Print a JSON Schema of the diagram format (every kind, its parameters and ports), for
    /// editors: a YAML language server validates and completes diagrams with it.
    Schema,
}

#[derive(Subcommand)]
enum SweepCommand {
    /// Join the `.jsonl` tables of a sweep's shards into OUT.csv and OUT.jsonl.
    Merge {
        /// The shards' tables (`<name>.shard-K-of-N.jsonl`).
        #[arg(required = true)]
        tables: Vec<PathBuf>,
        /// The merged table's path (without extension, or with `.jsonl`).
        #[arg(long)]
        out: PathBuf,
    },
}

fn dispatch(cli: Args) -> i32 {
    let result = match cli.command {
        Command::Run { file, from, out, set, duration, json, metric, check, realtime, live } => {
            let serve = commands::run::Serve { realtime, live };
            match commands::run::config(file.as_deref(), from.as_deref(), &set, duration)
                .and_then(|config| commands::run::run(&config, &out, (&metric, &check), json, &serve))
            {
                Ok(false) => return crate::report::CHECK_FAILED.into(),
                other => other.map(|_| ()),
            }
        }
        Command::Check { file, set, json } => commands::check::check(&file, &set, json),
        Command::Graph { file } => commands::graph::graph(&file),
        Command::Plot { file, out, plots } => commands::plot::plot(&file, out.as_deref(), plots.as_deref()),
        Command::Recover { broken, fixed } => commands::recover::recover(&broken, &fixed),
        Command::Sweep { merge: Some(SweepCommand::Merge { tables, out }), .. } => {
            commands::sweep::merge(&tables, &out)
        }
        Command::Sweep { merge: None, file: None, .. } => {
            Err("error: sweep needs a sweep file (pa-graph sweep SWEEP.yaml) or `merge`".to_string())
        }
        Command::Sweep { merge: None, file: Some(file), out, shard, jobs, filter, json, set } => {
            commands::sweep::sweep(&file, &commands::sweep::Options { out, shard, jobs, filter, json, set })
        }
        Command::Blocks { kind, compatible, markdown } => {
            commands::blocks::blocks(kind.as_deref(), compatible.as_deref(), markdown)
        }
        Command::Schema => commands::schema::schema(),
    };
    match result {
        Ok(()) => 0,
        Err(e) => {
            errln!("{e}");
            1
        }
    }
}
