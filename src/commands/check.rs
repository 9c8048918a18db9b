//! `pa-graph check FILE`: validate and print the schedule.

use pa_graph_engine::Simulation;
use std::path::Path;

/// Checks the diagram (its metrics' expressions and plots' topics included) and prints its
/// metrics and its schedule, one block per line, with the fused group (native code) each
/// block runs in, if any.
pub fn check(file: &Path, set: &[String], json: bool) -> Result<(), String> {
    let d = super::load_as(file, set, json)?;
    if let Some(e) = super::plot_topics::check(&d) {
        return Err(super::show(&e, json));
    }
    let sim = Simulation::new(d);
    let d = sim.diagram();
    outln!("{}: ok ({} blocks, {} wires, {} Hz, {} s)", d.file, d.blocks.len(), d.wires.len(), d.rate_hz, d.duration_s);
    let groups = (0..d.blocks.len()).filter_map(|b| sim.fused_group(b)).max().map_or(0, |g| g + 1);
    outln!("native code: {} of {} blocks, in {groups} fused group(s)", sim.fused_blocks(), d.blocks.len());
    let (metrics, checks) = (d.metrics.list(), d.metrics.check_list());
    if !metrics.is_empty() {
        outln!("metrics: {} ({} checked): every signal they read exists", metrics.len(), checks.len());
        for m in metrics {
            outln!("  {}: {}", m.name, m.describe());
        }
    }
    outln!("schedule:");
    for (k, &b) in d.order.iter().enumerate() {
        let fused = sim.fused_group(b).map(|g| format!("  [fused group {}]", g + 1)).unwrap_or_default();
        outln!("  {:>3}. {} ({}){fused}", k + 1, d.blocks[b].name, d.blocks[b].kind);
    }
    Ok(())
}
