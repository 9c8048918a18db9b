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
        #[arg(long)]
        duration: Option<f64>,
        /// Print the summary as JSON.
        #[arg(long)]
        json: bool,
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
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Run { file, from, out, set, duration, json, realtime, live } => {
            let serve = commands::run::Serve { realtime, live };
            commands::run::config(file.as_deref(), from.as_deref(), &set, duration)
                .and_then(|config| commands::run::run(&config, &out, json, &serve))
        }
        Command::Check { file, set } => commands::check::check(&file, &set),
        Command::Graph { file } => commands::graph::graph(&file),
        Command::Plot { file, out, plots } => commands::plot::plot(&file, out.as_deref(), plots.as_deref()),
        Command::Blocks { kind } => commands::blocks::blocks(kind.as_deref()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
