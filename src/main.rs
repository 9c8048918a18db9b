//! `pa-graph`: run, check, draw and inspect block diagrams.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

mod commands;

/// Progressive automation of periodic contact tasks, as typed block diagrams.
#[derive(Parser)]
#[command(name = "pa-graph", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a diagram and record it to DIR/<name>.mcap.
    Run {
        /// The diagram (YAML).
        file: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Override a parameter: block.param=value (value in YAML).
        #[arg(long = "set", value_name = "BLOCK.PARAM=VALUE")]
        set: Vec<String>,
        /// Simulated duration (s), instead of the diagram's.
        #[arg(long)]
        duration: Option<f64>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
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

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run { file, out, set, duration, json } => commands::run::run(&file, &out, &set, duration, json),
        Command::Check { file, set, json } => commands::check::check(&file, &set, json),
        Command::Graph { file } => commands::graph::graph(&file),
        Command::Plot { file, out, plots } => commands::plot::plot(&file, out.as_deref(), plots.as_deref()),
        Command::Blocks { kind, compatible, markdown } => {
            commands::blocks::blocks(kind.as_deref(), compatible.as_deref(), markdown)
        }
        Command::Schema => commands::schema::schema(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
