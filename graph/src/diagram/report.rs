//! Diagram errors as rustc-like reports (ariadne): the source line with a caret
//! under the offending key or value, the block and port, notes and help; and
//! as JSON for editors and CI.

use super::error::DiagramError;
use super::marks::Pos;
use ariadne::{Config, Label, Report, ReportKind};
use std::collections::BTreeMap;
use std::ops::Range;

/// Every error of `err` (the first and [`DiagramError::also`]) as reports with
/// source snippets, in colour if `color`. Files are read from disk; an error
/// whose file cannot be read (or a `--set` override) prints as plain text.
pub fn render(err: &DiagramError, color: bool) -> String {
    let mut sources: BTreeMap<String, Option<String>> = BTreeMap::new();
    let mut out = String::new();
    for e in err.all() {
        out.push_str(&render_one(e, color, &mut sources));
    }
    if !err.also.is_empty() {
        out.push_str(&format!("error: {} errors in the diagram\n", 1 + err.also.len()));
    }
    out
}

fn read<'a>(sources: &'a mut BTreeMap<String, Option<String>>, file: &str) -> Option<&'a str> {
    sources
        .entry(file.to_string())
        .or_insert_with(|| std::fs::read_to_string(file).ok().map(|t| cut_lines(t.trim_start_matches('\u{feff}'))))
        .as_deref()
}

/// Longest source line a snippet shows (chars); a longer one is cut (a 10 MB line would be
/// printed whole otherwise).
const MAX_SNIPPET_LINE: usize = 200;

/// `text` with every line over [`MAX_SNIPPET_LINE`] characters cut, saying how long it was.
fn cut_lines(text: &str) -> String {
    if text.lines().all(|l| l.len() <= MAX_SNIPPET_LINE) {
        return text.to_string();
    }
    let mut out = String::with_capacity(text.len().min(1 << 16));
    for line in text.split_inclusive('\n') {
        let n = line.trim_end_matches(['\n', '\r']).chars().count();
        if n > MAX_SNIPPET_LINE {
            out.extend(line.chars().take(MAX_SNIPPET_LINE));
            out.push_str(&format!("... ({n} characters)"));
            if line.ends_with('\n') {
                out.push('\n');
            }
        } else {
            out.push_str(line);
        }
    }
    out
}

/// Char range of the token at `pos` (up to whitespace or YAML punctuation), at least one char.
fn span(text: &str, pos: Pos) -> Range<usize> {
    let mut start = 0;
    for (i, line) in text.split_inclusive('\n').enumerate() {
        if i + 1 == pos.line {
            let col = pos.col.saturating_sub(1).min(line.trim_end_matches(['\n', '\r']).chars().count());
            let len =
                line.chars().skip(col).take_while(|c| !c.is_whitespace() && !":,{}[]#".contains(*c)).count().max(1);
            return start + col..start + col + len;
        }
        start += line.chars().count();
    }
    let n = text.chars().count();
    n.saturating_sub(1)..n.max(1)
}

fn render_one(e: &DiagramError, color: bool, sources: &mut BTreeMap<String, Option<String>>) -> String {
    let here = match (e.pos, read(sources, &e.file)) {
        (Some(p), Some(t)) => Some(span(t, p)),
        _ => None,
    };
    let Some(here) = here else { return format!("{}\n\n", one_plain(e)) };
    let label = match (&e.block, &e.port) {
        (Some(b), Some(p)) => format!("block `{b}`, `{p}`"),
        (Some(b), None) => format!("block `{b}`"),
        _ => "here".to_string(),
    };
    // rustc's header: `error[code]: message`
    let head = format!("error[{}]", e.kind.code());
    let kind = ReportKind::Custom(&head, ariadne::Color::Red);
    let mut report = Report::build(kind, (e.file.clone(), here.clone()))
        .with_config(Config::default().with_color(color))
        .with_message(&e.message)
        .with_label(Label::new((e.file.clone(), here)).with_message(label));
    let mut files = vec![e.file.clone()];
    for (file, pos, note) in &e.related {
        match read(sources, file).map(|t| span(t, *pos)) {
            Some(s) => {
                report = report.with_label(Label::new((file.clone(), s)).with_message(note));
                files.push(file.clone());
            }
            None => report = report.with_note(format!("{file}:{}:{}: {note}", pos.line, pos.col)),
        }
    }
    if let Some(h) = &e.help {
        report = report.with_help(h);
    }
    let cache = ariadne::sources(files.into_iter().filter_map(|f| sources.get(&f).cloned().flatten().map(|t| (f, t))));
    let mut buf = Vec::new();
    match report.finish().write(cache, &mut buf) {
        Ok(()) if color => String::from_utf8_lossy(&buf).into_owned() + "\n",
        Ok(()) => strip_ansi(&String::from_utf8_lossy(&buf)) + "\n",
        Err(_) => format!("{}\n\n", one_plain(e)),
    }
}

/// `text` without ANSI escape sequences (ariadne colours a custom header regardless of the config).
fn strip_ansi(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars();
    while let Some(c) = chars.next() {
        if c == '\u{1b}' {
            for d in chars.by_ref() {
                if d.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

fn one_plain(e: &DiagramError) -> String {
    let mut alone = e.clone();
    alone.also.clear();
    alone.to_string()
}

/// Every error of `err` as JSON: `{"errors": [{"code", "file", "line", "col", "block",
/// "port", "message", "help", "related": [{"file", "line", "col", "note"}]}]}`.
pub fn to_json(err: &DiagramError) -> serde_json::Value {
    let one = |e: &DiagramError| {
        serde_json::json!({
            "code": e.kind.code(),
            "file": e.file,
            "line": e.pos.map(|p| p.line),
            "col": e.pos.map(|p| p.col),
            "block": e.block,
            "port": e.port,
            "message": e.message,
            "help": e.help,
            "related": e.related.iter().map(|(f, p, n)| serde_json::json!({
                "file": f, "line": p.line, "col": p.col, "note": n
            })).collect::<Vec<_>>(),
        })
    };
    serde_json::json!({ "errors": err.all().map(one).collect::<Vec<_>>() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagram::ErrorKind;

    #[test]
    fn report_shows_the_line_and_a_caret_under_the_token() {
        let dir = std::env::temp_dir().join(format!("pa-graph-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("d.yaml");
        std::fs::write(&file, "blocks:\n  g:\n    kind: gian\n").unwrap();
        let f = file.display().to_string();
        let e = DiagramError::new(ErrorKind::UnknownKind, &f, "unknown block kind `gian`")
            .at(Pos { line: 3, col: 11 })
            .block("g")
            .help("did you mean `gain`?");
        let text = render(&e, false);
        assert!(text.starts_with("error[unknown-kind]: unknown block kind `gian`"), "{text}");
        assert!(text.contains("3 │     kind: gian"), "{text}");
        assert!(text.contains("──┬─") && text.contains("╰─── block `g`"), "{text}");
        assert!(text.contains("did you mean `gain`?"), "{text}");
        assert!(!text.contains('\u{1b}'), "no colour when asked for none: {text}");
        assert!(render(&e, true).contains('\u{1b}'));
        let j = to_json(&e);
        assert_eq!(j["errors"][0]["line"], 3);
        assert_eq!(j["errors"][0]["code"], "unknown-kind");
    }

    #[test]
    fn spans_cover_the_token() {
        let t = "a: 1\n  inputs: {u: src.y}\n";
        assert_eq!(span(t, Pos { line: 2, col: 3 }), 7..13);
        assert_eq!(span(t, Pos { line: 2, col: 15 }), 19..24);
    }
}
