//! `pa-graph blocks [KIND]`: the block kinds, their ports and parameters;
//! `--compatible KIND` lists the kinds that can replace one; `--markdown` prints
//! the port contract (docs/fig2-wiring.md).

use pa_graph_engine::diagram::plain;
use pa_graph_engine::registry::{KindEntry, Registry};
use pa_graph_engine::{Block, BuildCtx, InputPort, OutputPort};

/// Lists every kind, or shows one in full; `--compatible` and `--markdown` as in the module doc.
pub fn blocks(kind: Option<&str>, compatible: Option<&str>, markdown: bool) -> Result<(), String> {
    let reg = crate::registry();
    if markdown {
        out!("{}", self::markdown(reg));
        return Ok(());
    }
    if let Some(k) = compatible {
        let Some(e) = reg.get(k) else { return Err(unknown(reg, k)) };
        let list = compatible_kinds(reg, e);
        if list.is_empty() {
            outln!("no other kind has the ports of `{k}` (its inputs a subset of `{k}`'s, its outputs a superset)");
        }
        for c in list {
            outln!("{:<24} {}", c.kind, c.summary);
        }
        return Ok(());
    }
    match kind {
        None => {
            for e in reg.entries() {
                outln!("{:<24} {}", e.kind, e.summary);
            }
            outln!("\n`pa-graph blocks KIND` shows a kind's ports and parameters;");
            outln!("`pa-graph blocks --compatible KIND` the kinds that can replace it (same wiring).");
            Ok(())
        }
        Some(k) => match reg.get(k) {
            Some(e) => {
                out!("{}", describe(e));
                Ok(())
            }
            None => Err(unknown(reg, k)),
        },
    }
}

fn unknown(reg: &Registry, k: &str) -> String {
    format!(
        "error: unknown block kind `{k}`\n  help: {}",
        pa_graph_engine::diagram::error::suggest("kinds", k, reg.names())
    )
}

/// A block of `e` built from default parameters, else from the first example
/// parameters that build (kinds whose ports depend on them, e.g. `mux`); with those parameters.
pub fn example(e: &KindEntry) -> Option<(Box<dyn Block>, &'static str)> {
    let ctx = BuildCtx::new(0.001, std::env::current_dir().unwrap_or_default());
    ["", "{type: vec3}", "{width: 3}", "{type: vector, width: 3}", "{signs: '++'}"].into_iter().find_map(|p| {
        let v: serde_yaml::Value = serde_yaml::from_str(p).unwrap_or(serde_yaml::Value::Null);
        (e.make)(&v, &ctx).ok().map(|b| (b, p))
    })
}

/// The kinds other than `e`'s that can take its place with the same wiring: every input
/// of theirs is an input of `e` (same name, type, unit) and every output of `e` is theirs.
pub fn compatible_kinds<'a>(reg: &'a Registry, e: &KindEntry) -> Vec<&'a KindEntry> {
    let Some((a, _)) = example(e) else { return Vec::new() };
    let (ai, ao) = (a.inputs(), a.outputs());
    reg.entries()
        .filter(|c| c.kind != e.kind)
        .filter(|c| {
            let Some((b, _)) = example(c) else { return false };
            let ins =
                b.inputs().iter().all(|i| ai.iter().any(|j| j.name == i.name && j.ty == i.ty && j.unit == i.unit));
            let outs =
                ao.iter().all(|o| b.outputs().iter().any(|p| p.name == o.name && p.ty == o.ty && p.unit == o.unit));
            ins && outs
        })
        .collect()
}

fn input_line(p: &InputPort) -> String {
    let ft = if p.feedthrough { "feedthrough" } else { "state" };
    format!("  {:<14} {:<28} {:<11} [{}] {}\n", p.name, describe_type(p.ty), ft, p.unit, p.doc)
}

fn output_line(p: &OutputPort) -> String {
    format!("  {:<14} {:<28} [{}] {}\n", p.name, describe_type(p.ty), p.unit, p.doc)
}

fn describe_type(ty: pa_graph_engine::PortType) -> String {
    format!("{ty} ({})", plain::port_type(ty))
}

/// Ports (of an instance built from default or example parameters) and parameters of a kind.
pub fn describe(e: &KindEntry) -> String {
    let mut s = format!("{} - {}\n", e.kind, e.summary);
    match example(e) {
        Some((b, p)) => {
            if p.is_empty() {
                s.push_str("\ninputs (with default parameters):\n");
            } else {
                s.push_str(&format!("\ninputs (ports depend on the parameters; shown with `params: {p}`):\n"));
            }
            b.inputs().iter().for_each(|p| s.push_str(&input_line(p)));
            s.push_str("outputs:\n");
            b.outputs().iter().for_each(|p| s.push_str(&output_line(p)));
        }
        None => s.push_str("\nports depend on parameters (no example parameters build)\n"),
    }
    s.push_str("parameters:\n");
    let docs = (e.params)();
    for p in &docs {
        s.push_str(&format!(
            "  {:<14} {:<36} default {:<12} [{}] {}\n",
            p.name,
            plain::param_type(p.ty),
            p.default,
            p.unit,
            p.doc
        ));
    }
    // the parameters' longer docs (the operator's script grammar), as their blocks wrote them
    for p in docs.iter().filter(|p| !p.details.is_empty()) {
        s.push_str(&format!("\n{}\n", p.details));
    }
    s
}

/// docs/fig2-wiring.md: the conventions (docs/fig2-conventions.md) and every kind's
/// ports and parameters, from the registry.
pub fn markdown(reg: &Registry) -> String {
    let mut s = include_str!("../../docs/fig2-conventions.md").to_string();
    s.push_str("\n## Block kinds (generated by `pa-graph blocks --markdown`; do not edit)\n");
    s.push_str("`feedthrough` inputs are read before the block's outputs of the same tick; `state` inputs only in the update.\n");
    for e in reg.entries() {
        s.push_str(&format!("\n### `{}`\n{}\n\n", e.kind, e.summary));
        match example(e) {
            Some((b, p)) => {
                if !p.is_empty() {
                    s.push_str(&format!("Ports shown with `params: {p}`.\n\n"));
                }
                s.push_str("| port | dir | type | unit | read | description |\n|---|---|---|---|---|---|\n");
                for i in b.inputs() {
                    let ft = if i.feedthrough { "feedthrough" } else { "state" };
                    s.push_str(&format!(
                        "| `{}` | in | `{}` ({}) | {} | {ft} | {} |\n",
                        i.name,
                        i.ty,
                        plain::port_type(i.ty),
                        i.unit,
                        i.doc
                    ));
                }
                for o in b.outputs() {
                    s.push_str(&format!(
                        "| `{}` | out | `{}` ({}) | {} | | {} |\n",
                        o.name,
                        o.ty,
                        plain::port_type(o.ty),
                        o.unit,
                        o.doc
                    ));
                }
            }
            None => s.push_str("Ports depend on the parameters.\n"),
        }
        let docs = (e.params)();
        if !docs.is_empty() {
            s.push_str("\n| parameter | type | default | unit | description |\n|---|---|---|---|---|\n");
            for p in &docs {
                s.push_str(&format!(
                    "| `{}` | {} | `{}` | {} | {} |\n",
                    p.name,
                    plain::param_type(p.ty),
                    p.default,
                    p.unit,
                    p.doc.replace('\n', " ").replace('|', "\\|")
                ));
            }
        }
        for p in docs.iter().filter(|p| !p.details.is_empty()) {
            s.push_str(&format!("\n```text\n{}\n```\n", p.details));
        }
        let alt: Vec<String> = compatible_kinds(reg, e).iter().map(|c| format!("`{}`", c.kind)).collect();
        if !alt.is_empty() {
            s.push_str(&format!("\nCan be replaced by (same wiring): {}.\n", alt.join(", ")));
        }
    }
    s
}
