//! `pa-graph blocks [KIND]`: the block kinds, their ports and parameters.

use pa_graph_engine::registry::KindEntry;
use pa_graph_engine::BuildCtx;

/// Lists every kind, or shows one in full.
pub fn blocks(kind: Option<&str>) -> Result<(), String> {
    let reg = pa_graph_blocks::registry();
    match kind {
        None => {
            for e in reg.entries() {
                outln!("{:<22} {}", e.kind, e.summary);
            }
            outln!("\n`pa-graph blocks KIND` shows a kind's ports and parameters.");
            Ok(())
        }
        Some(k) => match reg.get(k) {
            Some(e) => {
                out!("{}", describe(e));
                Ok(())
            }
            None => Err(format!(
                "error: unknown block kind `{k}`\n  help: {}",
                pa_graph_engine::diagram::error::suggest("kinds", k, reg.names())
            )),
        },
    }
}

/// Ports (of an instance built from default parameters) and parameters of a kind.
pub fn describe(e: &KindEntry) -> String {
    let mut s = format!("{} - {}\n", e.kind, e.summary);
    let ctx = BuildCtx { dt: 0.001, base_dir: std::env::current_dir().unwrap_or_default() };
    match (e.make)(&serde_yaml::Value::Null, &ctx) {
        Ok(b) => {
            s.push_str("\ninputs (with default parameters):\n");
            for p in b.inputs() {
                let ft = if p.feedthrough { "feedthrough" } else { "state" };
                s.push_str(&format!("  {:<14} {:<14} {:<11} [{}] {}\n", p.name, p.ty.to_string(), ft, p.unit, p.doc));
            }
            s.push_str("outputs:\n");
            for p in b.outputs() {
                s.push_str(&format!("  {:<14} {:<14} [{}] {}\n", p.name, p.ty.to_string(), p.unit, p.doc));
            }
        }
        Err(err) => s.push_str(&format!("\nports depend on parameters (default build failed: {err})\n")),
    }
    s.push_str("parameters:\n");
    for p in (e.params)() {
        s.push_str(&format!("  {:<14} {:<14} default {:<12} [{}] {}\n", p.name, p.ty, p.default, p.unit, p.doc));
    }
    s
}
