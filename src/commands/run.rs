//! `pa-graph run FILE`: simulate, record, report the metrics and checks.

use indicatif::{ProgressBar, ProgressStyle};
use pa_graph::report::Report;
use pa_graph_engine::diagram::{self, Section};
use pa_graph_engine::record::RecordStats;
use pa_graph_engine::Simulation;
use std::io::IsTerminal;
use std::path::Path;
use std::time::Instant;

/// Runs the diagram with the `--metric` and `--check` options `added`, records it to
/// `out/<name>.mcap`, prints its metrics and checks; returns whether every check passed.
pub fn run(
    file: &Path,
    out: &Path,
    set: &[String],
    added: (&[String], &[String]),
    duration: Option<f64>,
    json: bool,
) -> Result<bool, String> {
    let mut d = super::load(file, set)?;
    for (texts, origin, section) in [(added.0, "--metric", Section::Metrics), (added.1, "--check", Section::Checks)] {
        for text in texts {
            diagram::add_section(&mut d, &format!("{origin} {text}"), text, section).map_err(|e| e.to_string())?;
        }
    }
    std::fs::create_dir_all(out)
        .map_err(|e| format!("error: cannot create the output folder {}: {e}", out.display()))?;
    let path = out.join(format!("{}.mcap", d.name));
    let mut sim = Simulation::new(d);
    if let Some(s) = duration {
        if !(s.is_finite() && s > 0.0) {
            return Err(format!("error: --duration must be a finite number of seconds > 0, got {s}"));
        }
        sim.set_duration(s);
    }
    sim.record_to(&path).map_err(|e| format!("error: {e}"))?;
    let bar = progress(&sim);
    let chunk = (sim.diagram().rate_hz / 10.0).ceil().max(1.0) as u64;
    let start = Instant::now();
    let result = loop {
        if sim.done() {
            break Ok(());
        }
        if let Err(e) = sim.run_ticks(chunk) {
            break Err(e);
        }
        if let Some(b) = &bar {
            b.set_position(sim.tick_index());
        }
    };
    let wall = start.elapsed().as_secs_f64();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let stats =
        sim.finish().map_err(|e| format!("error: {e}"))?.unwrap_or(RecordStats { messages: 0, bytes: 0, stalls: 0 });
    if let Err(e) = result {
        return Err(format!(
            "error: run stopped at t = {} s: {e}\n  the recording up to then is in {}",
            e.t,
            path.display()
        ));
    }
    let report = Report::new(&sim, &path, wall, stats.messages, stats.stalls);
    if json {
        println!("{}", report.to_json());
    } else {
        print!("{}", report.to_text());
    }
    Ok(report.passed())
}

fn progress(sim: &Simulation) -> Option<ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let bar = ProgressBar::new(sim.ticks_total());
    let style =
        ProgressStyle::with_template("{spinner} {msg} [{bar:40}] {percent:>3}% sim {pos}/{len} ticks, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
    bar.set_style(style);
    bar.set_message(sim.diagram().name.clone());
    Some(bar)
}
