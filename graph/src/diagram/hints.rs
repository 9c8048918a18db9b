//! Hints for the common YAML mistakes behind a parser error: a line indented
//! to no enclosing level, a `{` or `[` never closed (pointing to where it opened).

use super::error::DiagramError;
use super::marks::Pos;

/// `err` (a syntax error in `text`) with the parser's words explained and a
/// hint where one of the common mistakes explains it.
pub fn syntax(text: &str, err: DiagramError) -> DiagramError {
    let Some(pos) = err.pos else { return err };
    if let Some(open) = unclosed(text, pos) {
        let c = line_of(text, open.line).chars().nth(open.col - 1).unwrap_or('{');
        let close = if c == '[' { ']' } else { '}' };
        let file = err.file.clone();
        let mut e = err.related(&file, open, format!("this `{c}` is never closed"));
        e.message = format!("unclosed `{c}` (opened on line {}); the YAML parser says: {}", open.line, e.message);
        return e.help(format!(
            "close it with `{close}` at the end of its last entry, on line {}",
            last_entry(text, open, pos)
        ));
    }
    if let Some(h) = indentation(text, pos) {
        let mut e = err;
        e.message = format!("bad indentation; the YAML parser says: {}", e.message);
        return e.help(h);
    }
    err
}

fn line_of(text: &str, line: usize) -> &str {
    text.lines().nth(line.saturating_sub(1)).unwrap_or("")
}

fn indent(line: &str) -> usize {
    line.len() - line.trim_start_matches(' ').len()
}

fn content(line: &str) -> bool {
    let t = line.trim();
    !t.is_empty() && !t.starts_with('#')
}

/// The innermost `{` or `[` still open before `pos` (outside quotes and comments) whose
/// line is before `pos`'s line: flow collections on one line that the parser ran past.
fn unclosed(text: &str, pos: Pos) -> Option<Pos> {
    let mut stack: Vec<Pos> = Vec::new();
    for (i, line) in text.lines().enumerate().take(pos.line) {
        let mut quote: Option<char> = None;
        for (j, c) in line.chars().enumerate() {
            if i + 1 == pos.line && j + 1 >= pos.col {
                break;
            }
            match (quote, c) {
                (Some(q), c) if c == q => quote = None,
                (Some(_), _) => {}
                (None, '"' | '\'') => quote = Some(c),
                (None, '#') => break,
                (None, '{' | '[') => stack.push(Pos { line: i + 1, col: j + 1 }),
                (None, '}' | ']') => {
                    stack.pop();
                }
                _ => {}
            }
        }
    }
    stack.into_iter().rev().find(|o| o.line < pos.line)
}

/// The last content line from `open` on, before the line of `pos`.
fn last_entry(text: &str, open: Pos, pos: Pos) -> usize {
    (open.line..pos.line).rev().find(|&l| content(line_of(text, l))).unwrap_or(open.line)
}

/// A hint if the line of `pos` (or the one before, where the parser stopped
/// short) is indented to a column that matches no enclosing mapping.
fn indentation(text: &str, pos: Pos) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let candidates = [pos.line, pos.line.saturating_sub(1)];
    for l in candidates.into_iter().filter(|&l| l >= 1 && l <= lines.len()) {
        let here = lines[l - 1];
        if !content(here) {
            continue;
        }
        // Indentation levels open at line l: walk back keeping each smaller indent.
        let mut levels: Vec<usize> = Vec::new();
        for prev in lines[..l - 1].iter().rev().filter(|p| content(p)) {
            let n = indent(prev);
            if levels.last().is_none_or(|&m| n < m) {
                levels.push(n);
            }
            if n == 0 {
                break;
            }
        }
        let n = indent(here);
        // A key one deeper than its parent is fine: the parent line ends with `:`.
        let parent_opens = lines[..l - 1]
            .iter()
            .rev()
            .find(|p| content(p))
            .is_some_and(|p| p.trim_end().ends_with(':') && indent(p) < n);
        if levels.contains(&n) || parent_opens || levels.is_empty() {
            continue;
        }
        let mut cols: Vec<usize> = levels.iter().map(|c| c + 1).collect();
        cols.sort_unstable();
        let cols = cols.iter().map(|c| c.to_string()).collect::<Vec<_>>().join(", ");
        let mut near: Vec<usize> = levels.clone();
        near.sort_by_key(|&m| m.abs_diff(n));
        let best = near[0].abs_diff(n);
        near.retain(|&m| m.abs_diff(n) == best);
        near.sort_unstable();
        let to = near.iter().map(|m| format!("column {} ({m} spaces)", m + 1)).collect::<Vec<_>>().join(" or ");
        return Some(format!(
            "line {l} starts in column {}, but the keys around it start in column {cols}: move it to {to}, the column of the keys it belongs with",
            n + 1
        ));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagram::ErrorKind;

    fn at(line: usize, col: usize) -> DiagramError {
        DiagramError::new(ErrorKind::Syntax, "d.yaml", "parser says no").at(Pos { line, col })
    }

    #[test]
    fn an_unclosed_brace_points_to_where_it_opened() {
        let text = "blocks:\n  src:\n    kind: step\n    params: {at: 0.5\n  g:\n    kind: gain\n";
        let e = syntax(text, at(5, 4));
        assert_eq!(e.related[0].1, Pos { line: 4, col: 13 }, "{e}");
        assert!(e.message.contains("unclosed `{`"), "{e}");
        assert!(e.help.as_deref().unwrap_or("").contains("on line 4"), "{e}");
    }

    #[test]
    fn a_misindented_key_is_named() {
        let text = "name: x\nblocks:\n  src:\n    kind: step\n   g:\n    kind: gain\n";
        let e = syntax(text, at(5, 5));
        let help = e.help.clone().unwrap_or_default();
        assert!(help.contains("line 5 starts in column 4") && help.contains("column 3 (2 spaces)"), "{e}");
        // a correct file's positions give no hint
        assert!(syntax("a:\n  b: 1\n", at(2, 3)).help.is_none());
    }
}
