//! Series extraction: the lines of a series expression in a time window, from any [`Source`]
//! (a recording, or hand-made data in tests), and thinning to what a figure can show.

use super::expr::{Expr, Pick};
use super::spec::Window;

/// The recorded samples of one topic: time of each message (s) and its numbers.
#[derive(Clone, Copy, Debug)]
pub struct Samples<'a> {
    /// Time of each message (s), increasing.
    pub times: &'a [f64],
    /// Numbers of every message, message after message (`width` each).
    pub values: &'a [f64],
    /// Numbers per message.
    pub width: usize,
}

impl<'a> Samples<'a> {
    /// The numbers of message `k`.
    pub fn row(&self, k: usize) -> &'a [f64] {
        &self.values[k * self.width..(k + 1) * self.width]
    }
}

/// Where series come from.
pub trait Source {
    /// Every topic, in recording order.
    fn topics(&self) -> Vec<&str>;
    /// The samples of `topic`, if recorded.
    fn samples(&self, topic: &str) -> Option<Samples<'_>>;
    /// The samples of `topic` for an XY path of its elements `axes` in `window`: a source may
    /// thin them to what the path draws, with rows of NaN where the path breaks (default: all).
    fn path_samples(&self, topic: &str, window: Window, axes: (usize, usize)) -> Option<Samples<'_>> {
        let _ = (window, axes);
        self.samples(topic)
    }
}

/// One drawn line: its legend text and its points `(t, value)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Line {
    /// Legend text.
    pub label: String,
    /// Points, in time order.
    pub points: Vec<(f64, f64)>,
}

/// The lines of `expr` inside `window`: one per element for a whole topic, else one.
/// `label` replaces the expression in the legend (a whole topic's lines get `[i]` appended).
pub fn extract(src: &dyn Source, expr: &Expr, label: Option<&str>, window: Window) -> Result<Vec<Line>, String> {
    let s = src.samples(&expr.topic).ok_or_else(|| unknown_topic(src, &expr.topic))?;
    lines(s, expr, label, window, false)
}

/// Like [`extract`], for one coordinate of an XY path whose other coordinate is element
/// `other` of the same topic (or of another topic, `None`); NaN points mark breaks.
pub fn extract_path(src: &dyn Source, expr: &Expr, other: Option<&Expr>, window: Window) -> Result<Vec<Line>, String> {
    let axes = match (&expr.pick, other.map(|o| (&o.pick, &o.topic))) {
        (Pick::Element(i), Some((Pick::Element(j), topic))) if *topic == expr.topic => Some((*i, *j)),
        _ => None,
    };
    let s = match axes {
        Some(a) => src.path_samples(&expr.topic, window, a),
        None => src.samples(&expr.topic),
    };
    let s = s.ok_or_else(|| unknown_topic(src, &expr.topic))?;
    lines(s, expr, None, window, true)
}

fn lines(s: Samples, expr: &Expr, label: Option<&str>, window: Window, breaks: bool) -> Result<Vec<Line>, String> {
    let width = s.width;
    if s.times.is_empty() {
        return Err(format!("`{expr}`: the recording has no message on {}", expr.topic));
    }
    let inside: Vec<usize> = (0..s.times.len()).filter(|&k| window.contains(s.times[k])).collect();
    if inside.is_empty() {
        return Err(format!(
            "`{expr}`: no sample in {} (recorded from {} s to {} s)",
            show_window(window),
            s.times[0],
            s.times[s.times.len() - 1]
        ));
    }
    let column = |j: usize| -> Vec<(f64, f64)> {
        inside
            .iter()
            .filter_map(|&k| s.row(k).get(j).map(|&v| (s.times[k], v)))
            .filter(|p| p.1.is_finite() || (breaks && p.1.is_nan()))
            .collect()
    };
    let base = label.map_or_else(|| expr.to_string(), str::to_string);
    Ok(match expr.pick {
        Pick::All if width == 1 => vec![Line { label: base, points: column(0) }],
        Pick::All => {
            let base = label.unwrap_or(&expr.topic);
            (0..width).map(|j| Line { label: format!("{base}[{j}]"), points: column(j) }).collect()
        }
        Pick::Element(i) if i >= width => {
            return Err(format!("`{expr}`: {} has {width} element(s), numbered 0 to {}", expr.topic, width - 1))
        }
        Pick::Element(i) => vec![Line { label: base, points: column(i) }],
        Pick::Norm => {
            let norm = inside.iter().map(|&k| (s.times[k], s.row(k).iter().map(|v| v * v).sum::<f64>().sqrt()));
            vec![Line { label: base, points: norm.filter(|p| p.1.is_finite()).collect() }]
        }
    })
}

/// Pairs two lines by equal sample times (within 1 ns): the points `(x, y)` of a path.
pub fn join(x: &Line, y: &Line) -> Vec<(f64, f64)> {
    let (mut i, mut j, mut out) = (0, 0, Vec::with_capacity(x.points.len().min(y.points.len())));
    while i < x.points.len() && j < y.points.len() {
        let (tx, ty) = (x.points[i].0, y.points[j].0);
        if (tx - ty).abs() <= 1e-9 {
            out.push((x.points[i].1, y.points[j].1));
            i += 1;
            j += 1;
        } else if tx < ty {
            i += 1;
        } else {
            j += 1;
        }
    }
    out
}

/// Keeps, of every run of points falling in one of `columns` equal slices of the time span,
/// the first, the lowest, the highest and the last: the drawn line looks the same at that
/// resolution (spikes are kept) with at most `4 * columns` points.
pub fn thin(points: &[(f64, f64)], columns: usize) -> Vec<(f64, f64)> {
    if points.len() <= 4 * columns.max(1) {
        return points.to_vec();
    }
    let (t0, t1) = (points[0].0, points[points.len() - 1].0);
    let slice = |t: f64| (((t - t0) / (t1 - t0) * columns as f64) as usize).min(columns - 1);
    let mut out = Vec::with_capacity(4 * columns);
    let mut start = 0;
    while start < points.len() {
        let c = slice(points[start].0);
        let mut end = start;
        while end + 1 < points.len() && slice(points[end + 1].0) == c {
            end += 1;
        }
        let run = &points[start..=end];
        let lo = start + (0..run.len()).min_by(|&a, &b| run[a].1.total_cmp(&run[b].1)).unwrap_or(0);
        let hi = start + (0..run.len()).max_by(|&a, &b| run[a].1.total_cmp(&run[b].1)).unwrap_or(0);
        let mut keep = [start, lo, hi, end];
        keep.sort_unstable();
        let mut last = usize::MAX;
        for k in keep {
            if k != last {
                out.push(points[k]);
                last = k;
            }
        }
        start = end + 1;
    }
    out
}

/// `no topic ... ; near: ...` with the closest recorded topics.
fn unknown_topic(src: &dyn Source, topic: &str) -> String {
    let topics = src.topics();
    if topics.is_empty() {
        return format!("no topic `{topic}`: the recording has no topic at all");
    }
    let block = |t: &str| t.split('/').nth(1).unwrap_or("").to_string();
    let mut scored: Vec<(f64, &str)> = topics
        .iter()
        .map(|t| {
            let same_block = block(t) == block(topic);
            (strsim::normalized_damerau_levenshtein(t, topic) + if same_block { 0.5 } else { 0.0 }, *t)
        })
        .filter(|(score, _)| *score >= 0.5)
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(b.1)));
    let list = |ts: &[&str]| ts.iter().map(|t| format!("`{t}`")).collect::<Vec<_>>().join(", ");
    let near: Vec<&str> = scored.iter().take(6).map(|s| s.1).collect();
    if near.is_empty() {
        let shown: Vec<&str> = topics.iter().take(12).copied().collect();
        let more = topics.len().saturating_sub(shown.len());
        let tail = if more > 0 { format!(" and {more} more") } else { String::new() };
        format!("no topic `{topic}` in the recording; recorded topics: {}{tail}", list(&shown))
    } else {
        format!("no topic `{topic}` in the recording; near topics: {}", list(&near))
    }
}

fn show_window(w: Window) -> String {
    let end = |v: Option<f64>| v.map_or("the end".to_string(), |v| format!("{v} s"));
    match (w.from, w.to) {
        (None, None) => "the recording".to_string(),
        (from, to) => format!("t from {} to {}", from.map_or("the start".to_string(), |v| format!("{v} s")), end(to)),
    }
}

/// Hand-made data for tests.
#[cfg(test)]
pub mod table {
    use super::{Samples, Source};

    /// Topics with their times, values (flat) and widths, in insertion order.
    #[derive(Default)]
    pub struct Table(pub Vec<(String, Vec<f64>, Vec<f64>, usize)>);

    impl Table {
        /// Adds a topic sampled at `times` with `f(t)` as the message.
        pub fn with(mut self, topic: &str, times: &[f64], f: impl Fn(f64) -> Vec<f64>) -> Self {
            let rows: Vec<Vec<f64>> = times.iter().map(|&t| f(t)).collect();
            let width = rows.first().map_or(0, Vec::len);
            self.0.push((topic.to_string(), times.to_vec(), rows.concat(), width));
            self
        }
    }

    impl Source for Table {
        fn topics(&self) -> Vec<&str> {
            self.0.iter().map(|e| e.0.as_str()).collect()
        }
        fn samples(&self, topic: &str) -> Option<Samples<'_>> {
            self.0.iter().find(|e| e.0 == topic).map(|e| Samples { times: &e.1, values: &e.2, width: e.3 })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::table::Table;
    use super::*;

    fn times(n: usize, dt: f64) -> Vec<f64> {
        (0..n).map(|k| k as f64 * dt).collect()
    }

    fn data() -> Table {
        let t = times(11, 0.1);
        Table::default()
            .with("/robot/p", &t, |t| vec![t, 2.0 * t, -1.0])
            .with("/robot/q", &t, |t| vec![t; 7])
            .with("/observer/F_h", &t, |t| vec![3.0 * t, 4.0 * t, 0.0])
            .with("/kappa/kappa", &t, |t| vec![t * t])
    }

    fn ex(s: &str) -> Expr {
        Expr::parse(s).unwrap()
    }

    #[test]
    fn an_element_is_one_line_of_that_element() {
        let lines = extract(&data(), &ex("/robot/p[1]"), None, Window::default()).unwrap();
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].label, "/robot/p[1]");
        assert_eq!(lines[0].points.len(), 11);
        for &(t, v) in &lines[0].points {
            assert_eq!(v, 2.0 * t);
        }
    }

    #[test]
    fn a_whole_topic_is_one_line_per_element() {
        let lines = extract(&data(), &ex("/robot/p"), Some("p"), Window::default()).unwrap();
        let labels: Vec<&str> = lines.iter().map(|l| l.label.as_str()).collect();
        assert_eq!(labels, ["p[0]", "p[1]", "p[2]"]);
        assert!(lines[2].points.iter().all(|p| p.1 == -1.0));
        let scalar = extract(&data(), &ex("/kappa/kappa"), None, Window::default()).unwrap();
        assert_eq!(scalar.len(), 1);
        assert_eq!(scalar[0].label, "/kappa/kappa");
    }

    #[test]
    fn the_norm_is_euclidean() {
        // |(3t, 4t, 0)| = 5t
        let lines = extract(&data(), &ex("norm(/observer/F_h)"), Some("|F_h|"), Window::default()).unwrap();
        assert_eq!(lines[0].label, "|F_h|");
        for &(t, v) in &lines[0].points {
            assert!((v - 5.0 * t).abs() < 1e-12, "{t}: {v}");
        }
    }

    #[test]
    fn the_window_keeps_its_ends() {
        let w = Window { from: Some(0.3), to: Some(0.6) };
        let lines = extract(&data(), &ex("/kappa/kappa"), None, w).unwrap();
        let t: Vec<f64> = lines[0].points.iter().map(|p| p.0).collect();
        assert_eq!(t.len(), 4, "{t:?}");
        assert!((t[0] - 0.3).abs() < 1e-12 && (t[3] - 0.6).abs() < 1e-12);
        let open = extract(&data(), &ex("/kappa/kappa"), None, Window { from: Some(0.85), to: None }).unwrap();
        assert_eq!(open[0].points.len(), 2);
        let e = extract(&data(), &ex("/kappa/kappa"), None, Window { from: Some(5.0), to: None }).unwrap_err();
        assert!(e.contains("no sample in t from 5 s to the end") && e.contains("recorded from 0 s to 1 s"), "{e}");
    }

    #[test]
    fn unknown_topics_and_elements_say_what_exists() {
        let e = extract(&data(), &ex("/robot/pp"), None, Window::default()).unwrap_err();
        assert!(e.contains("no topic `/robot/pp`") && e.contains("near topics: `/robot/p`"), "{e}");
        let e = extract(&data(), &ex("/zzzzzz/www"), None, Window::default()).unwrap_err();
        assert!(e.contains("recorded topics: `/robot/p`, `/robot/q`, `/observer/F_h`, `/kappa/kappa`"), "{e}");
        let e = extract(&data(), &ex("/robot/p[3]"), None, Window::default()).unwrap_err();
        assert!(e.contains("/robot/p has 3 element(s), numbered 0 to 2"), "{e}");
        let e = extract(&Table::default(), &ex("/a/b"), None, Window::default()).unwrap_err();
        assert!(e.contains("no topic at all"), "{e}");
        let empty = Table::default().with("/a/b", &[], |_| vec![]);
        assert!(extract(&empty, &ex("/a/b"), None, Window::default()).unwrap_err().contains("no message"));
    }

    #[test]
    fn join_pairs_equal_times_only() {
        let x = Line { label: "x".into(), points: vec![(0.0, 1.0), (0.1, 2.0), (0.2, 3.0), (0.3, 4.0)] };
        let y = Line { label: "y".into(), points: vec![(0.0, 10.0), (0.2, 30.0), (0.4, 50.0)] };
        assert_eq!(join(&x, &y), vec![(1.0, 10.0), (3.0, 30.0)]);
    }

    #[test]
    fn thinning_keeps_ends_and_extremes_within_budget() {
        let pts: Vec<(f64, f64)> = (0..10_000).map(|k| (k as f64 * 1e-3, (k as f64 * 0.01).sin())).collect();
        let mut spiky = pts.clone();
        spiky[5003].1 = 40.0;
        let thin = thin(&spiky, 100);
        assert!(thin.len() <= 400, "{}", thin.len());
        assert_eq!(thin[0], spiky[0]);
        assert_eq!(thin[thin.len() - 1], spiky[9999]);
        assert!(thin.contains(&spiky[5003]), "the spike survives");
        assert!(thin.windows(2).all(|w| w[0].0 < w[1].0), "time order");
        let lo = thin.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        assert_eq!(lo, spiky.iter().map(|p| p.1).fold(f64::INFINITY, f64::min));
        let few = &pts[..50];
        assert_eq!(super::thin(few, 100), few.to_vec());
    }
}
