//! `check`'s test of the `plots:` section: every topic a figure reads is recorded,
//! and every element it picks exists, before the run rather than after it.

use pa_graph::plot::expr::{Expr, Pick};
use pa_graph::plot::spec::{self, Body};
use pa_graph_engine::diagram::error::suggest;
use pa_graph_engine::diagram::{DiagramError, ErrorKind, Pos};
use pa_graph_engine::Diagram;

/// The errors of `d`'s `plots:` section (none if it has none), located in `d.file`.
pub fn check(d: &Diagram) -> Option<DiagramError> {
    if d.plots.is_null() {
        return None;
    }
    let text = std::fs::read_to_string(&d.file).unwrap_or_default();
    let at = |needle: &str| locate(&text, needle);
    let yaml = serde_yaml::to_string(&d.plots).unwrap_or_default();
    let figures = match spec::parse(&yaml, &d.file) {
        Ok(f) => f,
        Err(e) => {
            return Some(
                DiagramError::new(ErrorKind::Schema, &d.file, format!("plots: {e}")).at(at("plots:")).port("plots"),
            )
        }
    };
    let recorded: Vec<(String, usize)> = d
        .record
        .iter()
        .map(|p| {
            let b = &d.blocks[p.block];
            (format!("/{}/{}", b.name, b.outputs[p.port].name), b.outputs[p.port].ty.width())
        })
        .collect();
    let mut errs = Vec::new();
    for f in &figures {
        let exprs: Vec<&Expr> = match &f.body {
            Body::Time(panels) => panels.iter().flat_map(|p| p.series.iter().map(|s| &s.expr)).collect(),
            Body::Xy(v) => v.paths.iter().flat_map(|p| [&p.x, &p.y]).collect(),
        };
        for e in exprs {
            let place = format!("figure `{}`", f.file);
            match recorded.iter().find(|(t, _)| *t == e.topic) {
                None => errs.push(
                    DiagramError::new(
                        ErrorKind::UnknownPort,
                        &d.file,
                        format!("plots: {place} reads `{}`, which is not recorded", e.topic),
                    )
                    .at(at(&e.topic))
                    .port(&e.topic)
                    .help(format!(
                        "{}; record it under `record:` or fix the name",
                        suggest("recorded topics", &e.topic, recorded.iter().map(|(t, _)| t.as_str()))
                    )),
                ),
                Some((_, w)) => {
                    if let Pick::Element(i) = e.pick {
                        if i >= *w {
                            errs.push(
                                DiagramError::new(
                                    ErrorKind::UnknownPort,
                                    &d.file,
                                    format!("plots: {place} reads `{e}`, but `{}` has {w} element(s)", e.topic),
                                )
                                .at(at(&e.to_string()))
                                .port(&e.topic)
                                .help(format!("elements are numbered 0 to {}", w - 1)),
                            )
                        }
                    }
                }
            }
        }
    }
    errs.dedup_by(|a, b| a.message == b.message);
    DiagramError::collect(errs)
}

/// Line and column of the first `needle` after the `plots:` key (else the key itself).
fn locate(text: &str, needle: &str) -> Pos {
    let start = text.find("\nplots:").map_or(0, |i| i + 1);
    let off = text[start..].find(needle).map_or(start, |i| start + i);
    let line = text[..off].matches('\n').count() + 1;
    let col = text[..off].rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Pos { line, col }
}
