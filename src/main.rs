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
    /// Run a diagram, record it to DIR/<name>.mcap, print its metrics and checks (exit status 3
    /// if a check failed).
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
        /// Print the report (metrics, checks) as JSON.
        #[arg(long)]
        json: bool,
        /// Add a metric, YAML as in `metrics:`: 'err: {rms: "ft.F_c[2] + 10", after: 5}'.
        #[arg(long = "metric", value_name = "'NAME: {REDUCER: EXPR, ...}'")]
        metric: Vec<String>,
        /// Add a check, YAML as in `checks:`: '{metric: err, max: 1.0}'.
        #[arg(long = "check", value_name = "'{metric: NAME, max: X}'")]
        check: Vec<String>,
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
        Command::Run { file, out, set, duration, json, metric, check } => {
            match commands::run::run(&file, &out, &set, (&metric, &check), duration, json) {
                Ok(false) => return ExitCode::from(pa_graph::report::CHECK_FAILED),
                other => other.map(|_| ()),
            }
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
