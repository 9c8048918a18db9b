//! `pa-graph`: run, check, draw and inspect block diagrams (the library's [`pa_graph::Cli`]
//! with the block library's kinds).

fn main() -> std::process::ExitCode {
    let status = pa_graph::Cli::new().run();
    std::process::ExitCode::from(u8::try_from(status).unwrap_or(1))
}
