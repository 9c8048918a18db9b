//! `my-pa-graph`: every `pa-graph` subcommand (`run`, `check`, `plot`, `sweep`, `blocks`,
//! `schema`...) with this crate's block kinds added.

fn main() -> std::process::ExitCode {
    let status = pa_graph::Cli::with_registry(pa_graph_custom_block::registry()).run();
    std::process::ExitCode::from(u8::try_from(status).unwrap_or(1))
}
