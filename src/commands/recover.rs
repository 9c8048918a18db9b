//! `pa-graph recover BROKEN.mcap FIXED.mcap`: a valid recording from a damaged one.

use std::path::Path;

/// Copies every readable message of `broken` into a new, finalised `fixed`.
pub fn recover(broken: &Path, fixed: &Path) -> Result<(), String> {
    if broken == fixed {
        return Err("error: recover writes a new file: give FIXED a different path than BROKEN".into());
    }
    let r = pa_graph_engine::record::recover(broken, fixed).map_err(|e| format!("error: {e}"))?;
    let until = r.last_time_ns.map_or("no message".to_string(), |t| format!("messages up to t = {} s", t as f64 / 1e9));
    let state = if r.complete { "the file was complete" } else { "the damaged end was dropped" };
    outln!("{}: {} messages ({until}; {state})", fixed.display(), r.messages);
    Ok(())
}
