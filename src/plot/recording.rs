//! A recording as a [`Source`] of series, read as a stream: the summary and the `pa-graph`
//! metadata (the `plots:` section) by seeking, then the messages one by one, keeping only the
//! topics the figures draw, decimated to the figures' pixel columns. Memory does not grow
//! with the recording's length for time figures: per topic and window, a slice of time per
//! quarter pixel column keeps its first and last message and the messages holding each
//! element's (and the norm's) minimum and maximum, so spikes survive; `thin` then does the
//! same per pixel column. An XY path of one topic (`x` and `y` elements of it) is read twice:
//! once for its range, which sets the figure's pixel size, then keeping a message only where
//! the path draws a segment between two pixels it has not drawn yet; where it retraces itself
//! the path is broken (a row of NaN, which the drawing skips). A path of two topics keeps
//! every message.

use super::error::PlotError;
use super::expr::Pick;
use super::series::{Samples, Source};
use super::spec::{Body, Figure, Window};
use mcap::sans_io::summary_reader::{SummaryReadEvent, SummaryReader};
use pa_graph_engine::record::META_NAME;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read, Seek};
use std::path::Path;

/// What the summary section says: topics, time span and the `plots:` text.
#[derive(Clone, Debug, PartialEq)]
pub struct Header {
    /// Every topic, in channel-id order, with its channel id.
    pub channels: Vec<(u16, String)>,
    /// First and last message time (s).
    pub span: (f64, f64),
    /// The `plots:` YAML text stored by the run (empty if none).
    pub plots: String,
}

fn read_err(path: &Path, e: impl std::fmt::Display) -> PlotError {
    PlotError::Read(format!("{}: {e}", path.display()))
}

/// Reads the summary and the `pa-graph` metadata of the recording at `path` (seeks; reads
/// no message).
pub fn header(path: &Path) -> Result<Header, PlotError> {
    let mut file = File::open(path).map_err(|e| read_err(path, e))?;
    let size = file.metadata().map_err(|e| read_err(path, e))?.len();
    let options = mcap::sans_io::summary_reader::SummaryReaderOptions::default().with_file_size(size);
    let mut reader = SummaryReader::new_with_options(options);
    while let Some(event) = reader.next_event() {
        match event.map_err(|e| read_err(path, e))? {
            SummaryReadEvent::SeekRequest(to) => {
                let pos = file.seek(to).map_err(|e| read_err(path, e))?;
                reader.notify_seeked(pos);
            }
            SummaryReadEvent::ReadRequest(n) => {
                let buf = reader.insert(n);
                let got = file.read(buf).map_err(|e| read_err(path, e))?;
                reader.notify_read(got);
            }
        }
    }
    let summary = reader.finish().ok_or_else(|| read_err(path, "no summary section (was the recording finished?)"))?;
    let mut channels: Vec<(u16, String)> = summary.channels.iter().map(|(id, c)| (*id, c.topic.clone())).collect();
    channels.sort();
    let span = summary
        .stats
        .as_ref()
        .map_or((0.0, 0.0), |s| (s.message_start_time as f64 / 1e9, s.message_end_time as f64 / 1e9));
    let plots = match summary.metadata_indexes.iter().find(|m| m.name == META_NAME) {
        None => String::new(),
        Some(index) => {
            let mut bytes = vec![0; index.length as usize];
            file.seek(std::io::SeekFrom::Start(index.offset)).map_err(|e| read_err(path, e))?;
            file.read_exact(&mut bytes).map_err(|e| read_err(path, e))?;
            let local = mcap::records::MetadataIndex { offset: 0, ..index.clone() };
            let meta = mcap::read::metadata(&bytes, &local).map_err(|e| read_err(path, e))?;
            meta.metadata.get("plots").cloned().unwrap_or_default()
        }
    };
    Ok(Header { channels, span, plots })
}

/// The recording's `plots:` YAML text, if it has one (not empty, not `null`).
pub fn plots_text(h: &Header) -> Option<&str> {
    Some(h.plots.as_str()).filter(|t| !matches!(t.trim(), "" | "null" | "~"))
}

/// One use of a topic by a figure: its time window and, for a time figure, its pixel columns.
#[derive(Clone, Copy, Debug)]
struct Use {
    window: Window,
    /// `None`: keep every message (XY paths of two topics).
    columns: Option<usize>,
}

/// An XY path drawn from elements `x` and `y` of one topic, in a plot area of `area` pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
struct PathUse {
    window: Window,
    x: usize,
    y: usize,
    area: (f64, f64),
}

/// The messages of a [`PathUse`]: every new pixel-to-pixel segment, NaN rows where it breaks.
struct PathKeep {
    u: PathUse,
    /// Pixel size (data units), from the first pass's range.
    cell: f64,
    seen: std::collections::HashSet<[i64; 4]>,
    cur: Option<[i64; 2]>,
    prev: (f64, Vec<f64>),
    broken: bool,
    times: Vec<f64>,
    values: Vec<f64>,
    width: usize,
    range: [(f64, f64); 2],
}

impl PathKeep {
    fn new(u: PathUse) -> Self {
        let range = [(f64::INFINITY, f64::NEG_INFINITY); 2];
        Self {
            u,
            cell: 0.0,
            seen: Default::default(),
            cur: None,
            prev: (0.0, Vec::new()),
            broken: false,
            times: Vec::new(),
            values: Vec::new(),
            width: 0,
            range,
        }
    }

    /// First pass: the range of the path.
    fn measure(&mut self, t: f64, v: &[f64]) {
        if let (true, Some(&x), Some(&y)) = (self.u.window.contains(t), v.get(self.u.x), v.get(self.u.y)) {
            for (r, z) in self.range.iter_mut().zip([x, y]) {
                *r = (r.0.min(z), r.1.max(z));
            }
        }
    }

    /// Between the passes: one pixel of the figure's equal scales (as `xy::prepare` pads them).
    fn scale(&mut self) {
        let [x, y] = self.range.map(|r| super::look::pad(r.0, r.1));
        self.cell = ((x.1 - x.0) / self.u.area.0).max((y.1 - y.0) / self.u.area.1).max(1e-300);
    }

    fn push(&mut self, t: f64, v: &[f64]) {
        self.width = v.len();
        self.times.push(t);
        self.values.extend_from_slice(v);
    }

    /// Second pass: keeps the message if it draws a new segment.
    fn take(&mut self, t: f64, v: &[f64]) {
        let (Some(&x), Some(&y)) = (v.get(self.u.x), v.get(self.u.y)) else { return };
        if !self.u.window.contains(t) || !x.is_finite() || !y.is_finite() {
            return;
        }
        let c = [(x / self.cell).floor() as i64, (y / self.cell).floor() as i64];
        let Some(cur) = self.cur else {
            self.cur = Some(c);
            self.push(t, v);
            return;
        };
        if c != cur {
            let (a, b) = if cur < c { (cur, c) } else { (c, cur) };
            if self.seen.insert([a[0], a[1], b[0], b[1]]) {
                if self.broken {
                    let gap = vec![f64::NAN; v.len()];
                    self.push(self.prev.0 - 1e-6, &gap);
                    let (tp, vp) = std::mem::take(&mut self.prev);
                    self.push(tp, &vp);
                    self.broken = false;
                }
                self.push(t, v);
            } else {
                self.broken = true;
            }
            self.cur = Some(c);
        }
        self.prev.0 = t;
        self.prev.1.clear();
        self.prev.1.extend_from_slice(v);
    }
}

/// The kept messages of one topic.
#[derive(Default)]
struct Kept {
    /// (message number, time) of each kept message.
    at: Vec<(u64, f64)>,
    values: Vec<f64>,
    width: usize,
}

impl Kept {
    /// Keeps message `seq`; uses keep in their own order, [`Kept::finish`] sorts.
    fn push(&mut self, seq: u64, t: f64, v: &[f64]) {
        if self.at.last().is_some_and(|l| l.0 == seq) {
            return;
        }
        self.width = v.len();
        self.at.push((seq, t));
        self.values.extend_from_slice(v);
    }

    /// Sorts by message number and drops duplicates (several uses keep one message).
    fn finish(self) -> (Vec<f64>, Vec<f64>, usize) {
        let w = self.width;
        let mut order: Vec<usize> = (0..self.at.len()).collect();
        order.sort_by_key(|&k| self.at[k].0);
        order.dedup_by_key(|k| self.at[*k].0);
        let times = order.iter().map(|&k| self.at[k].1).collect();
        let mut values = Vec::with_capacity(order.len() * w);
        for k in order {
            values.extend_from_slice(&self.values[k * w..(k + 1) * w]);
        }
        (times, values, w)
    }
}

/// The running slice of one use: the candidate messages of the current time slice.
struct Slicer {
    u: Use,
    t0: f64,
    scale: f64,
    slice: i64,
    /// Candidates: first, last, then min and max of each element, then min and max of the norm.
    cand: Vec<(u64, f64, f64)>,
    vals: Vec<f64>,
    width: usize,
}

impl Slicer {
    fn new(u: Use, span: (f64, f64)) -> Self {
        let (t0, t1) = (u.window.from.unwrap_or(span.0), u.window.to.unwrap_or(span.1));
        let n = (4 * u.columns.unwrap_or(1)) as f64;
        Self { u, t0, scale: n / (t1 - t0).max(1e-9), slice: i64::MIN, cand: Vec::new(), vals: Vec::new(), width: 0 }
    }

    fn set(&mut self, k: usize, seq: u64, t: f64, key: f64, v: &[f64]) {
        self.cand[k] = (seq, t, key);
        self.vals[k * self.width..(k + 1) * self.width].copy_from_slice(v);
    }

    fn take(&mut self, seq: u64, t: f64, v: &[f64], out: &mut Kept) {
        if !self.u.window.contains(t) {
            return;
        }
        if self.u.columns.is_none() {
            out.push(seq, t, v);
            return;
        }
        let slice = ((t - self.t0) * self.scale).floor() as i64;
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if slice != self.slice || v.len() != self.width {
            self.flush(out);
            self.slice = slice;
            self.width = v.len();
            let n = 2 * self.width + 4;
            self.cand.clear();
            self.cand.resize(n, (seq, t, 0.0));
            self.vals.resize(n * self.width, 0.0);
            for k in 0..n {
                let key = match k {
                    0 | 1 => 0.0,
                    k if k < 2 + 2 * self.width => v[(k - 2) / 2],
                    _ => norm,
                };
                self.set(k, seq, t, key, v);
            }
            return;
        }
        self.set(1, seq, t, 0.0, v);
        for e in 0..self.width {
            if v[e] < self.cand[2 + 2 * e].2 {
                self.set(2 + 2 * e, seq, t, v[e], v);
            }
            if v[e] > self.cand[3 + 2 * e].2 {
                self.set(3 + 2 * e, seq, t, v[e], v);
            }
        }
        let k = 2 + 2 * self.width;
        if norm < self.cand[k].2 {
            self.set(k, seq, t, norm, v);
        }
        if norm > self.cand[k + 1].2 {
            self.set(k + 1, seq, t, norm, v);
        }
    }

    /// Moves the current slice's candidates, in time order, to `out`.
    fn flush(&mut self, out: &mut Kept) {
        if self.cand.is_empty() {
            return;
        }
        let mut order: Vec<usize> = (0..self.cand.len()).collect();
        order.sort_by_key(|&k| self.cand[k].0);
        order.dedup_by_key(|k| self.cand[*k].0);
        for k in order {
            let (seq, t, _) = self.cand[k];
            out.push(seq, t, &self.vals[k * self.width..(k + 1) * self.width]);
        }
        self.cand.clear();
    }
}

/// The series the figures need, streamed from a recording.
pub struct Streamed {
    topics: Vec<String>,
    data: BTreeMap<String, (Vec<f64>, Vec<f64>, usize)>,
    paths: Vec<(String, PathUse, PathKeep)>,
}

impl Source for Streamed {
    fn topics(&self) -> Vec<&str> {
        self.topics.iter().map(String::as_str).collect()
    }

    fn samples(&self, topic: &str) -> Option<Samples<'_>> {
        self.data.get(topic).map(|(t, v, w)| Samples { times: t, values: v, width: *w })
    }

    fn path_samples(&self, topic: &str, window: Window, axes: (usize, usize)) -> Option<Samples<'_>> {
        // either coordinate asks: `axes` is (its element, the other's)
        let found = self
            .paths
            .iter()
            .find(|(t, u, _)| t == topic && u.window == window && ((u.x, u.y) == axes || (u.y, u.x) == axes));
        match found {
            Some((_, _, k)) => Some(Samples { times: &k.times, values: &k.values, width: k.width }),
            None => self.samples(topic),
        }
    }
}

/// Pixel columns of a time figure, as [`super::panels`] thins its lines.
pub fn columns(fig: &Figure, panels: usize) -> usize {
    let title_h = if fig.title.is_some() { 50 } else { 10 };
    let size = fig.size.unwrap_or((super::panels::WIDTH, title_h + super::panels::PANEL_H * panels as u32 + 20));
    (size.0.saturating_sub(super::look::LEGEND_W + 100)).max(100) as usize
}

/// The plot area of an XY figure (pixels), as [`super::xy::prepare`] sizes it.
fn xy_area(fig: &Figure) -> (f64, f64) {
    let size = fig.size.unwrap_or(super::xy::SIZE);
    let title_h = if fig.title.is_some() { 50 } else { 10 };
    let w = size.0.saturating_sub(super::look::LEGEND_W + super::xy::Y_AXIS_W + 30).max(50);
    let h = size.1.saturating_sub(title_h + super::xy::X_AXIS_H + 20).max(50);
    (f64::from(w), f64::from(h))
}

fn path_uses(figures: &[Figure]) -> Vec<(String, PathUse)> {
    let mut out = Vec::new();
    for f in figures {
        let Body::Xy(v) = &f.body else { continue };
        for p in &v.paths {
            if let (Pick::Element(x), Pick::Element(y), true) = (&p.x.pick, &p.y.pick, p.x.topic == p.y.topic) {
                let u = PathUse { window: f.t, x: *x, y: *y, area: xy_area(f) };
                if !out.iter().any(|(t, q)| *t == p.x.topic && *q == u) {
                    out.push((p.x.topic.clone(), u));
                }
            }
        }
    }
    out
}

fn uses(figures: &[Figure]) -> BTreeMap<String, Vec<Use>> {
    let mut out: BTreeMap<String, Vec<Use>> = BTreeMap::new();
    for f in figures {
        match &f.body {
            Body::Time(panels) => {
                let columns = Some(columns(f, panels.len()));
                for p in panels {
                    for s in &p.series {
                        let u = Use { window: p.t.within(f.t), columns };
                        out.entry(s.expr.topic.clone()).or_default().push(u);
                    }
                }
            }
            Body::Xy(v) => {
                for p in v.paths.iter().filter(|p| {
                    !matches!((&p.x.pick, &p.y.pick), (Pick::Element(_), Pick::Element(_))) || p.x.topic != p.y.topic
                }) {
                    for e in [&p.x, &p.y] {
                        out.entry(e.topic.clone()).or_default().push(Use { window: f.t, columns: None });
                    }
                }
            }
        }
    }
    out
}

/// Parses a message `{"value": V}` into `out` (booleans as 0 and 1).
fn parse_value(data: &[u8], out: &mut Vec<f64>) -> Result<(), String> {
    #[derive(serde::Deserialize)]
    #[serde(untagged)]
    enum V {
        B(bool),
        N(f64),
        L(Vec<f64>),
    }
    #[derive(serde::Deserialize)]
    struct M {
        value: V,
    }
    let m: M = serde_json::from_slice(data).map_err(|e| format!("message is not {{\"value\": V}}: {e}"))?;
    out.clear();
    match m.value {
        V::B(b) => out.push(f64::from(u8::from(b))),
        V::N(x) => out.push(x),
        V::L(l) => out.extend(l),
    }
    Ok(())
}

/// Calls `f(channel id, time, value)` for every message of the channels in `wanted`.
fn each_message(
    path: &Path,
    wanted: &std::collections::BTreeSet<u16>,
    mut f: impl FnMut(u16, f64, &[f64]),
) -> Result<(), PlotError> {
    let file = File::open(path).map_err(|e| read_err(path, e))?;
    let mut v = Vec::new();
    for message in mcap::io::MessageReader::new(BufReader::with_capacity(1 << 16, file)) {
        let message = message.map_err(|e| read_err(path, e))?;
        if !wanted.contains(&message.channel.id) {
            continue;
        }
        parse_value(&message.data, &mut v)
            .map_err(|e| read_err(path, format!("{} at {} ns: {e}", message.channel.topic, message.log_time)))?;
        f(message.channel.id, message.log_time as f64 / 1e9, &v);
    }
    Ok(())
}

/// Streams the messages of the recording at `path` that `figures` draw (twice if an XY
/// figure needs its range first).
pub fn stream(path: &Path, header: &Header, figures: &[Figure]) -> Result<Streamed, PlotError> {
    let uses = uses(figures);
    let id_of = |topic: &str| header.channels.iter().find(|c| c.1 == topic).map(|c| c.0);
    let mut paths: Vec<(String, PathUse, PathKeep)> =
        path_uses(figures).into_iter().map(|(t, u)| (t, u, PathKeep::new(u))).collect();
    let path_ids: Vec<Option<u16>> = paths.iter().map(|p| id_of(&p.0)).collect();
    if !paths.is_empty() {
        let wanted = path_ids.iter().flatten().copied().collect();
        each_message(path, &wanted, |id, t, v| {
            for (p, pid) in paths.iter_mut().zip(&path_ids) {
                if *pid == Some(id) {
                    p.2.measure(t, v);
                }
            }
        })?;
        paths.iter_mut().for_each(|p| p.2.scale());
    }
    let mut slot: BTreeMap<u16, (Kept, Vec<Slicer>)> = BTreeMap::new();
    for (id, topic) in &header.channels {
        if let Some(u) = uses.get(topic) {
            let slicers = u.iter().map(|&u| Slicer::new(u, header.span)).collect();
            slot.insert(*id, (Kept::default(), slicers));
        }
    }
    let mut counts: BTreeMap<u16, u64> = BTreeMap::new();
    let wanted = slot.keys().copied().chain(path_ids.iter().flatten().copied()).collect();
    each_message(path, &wanted, |id, t, v| {
        for (p, pid) in paths.iter_mut().zip(&path_ids) {
            if *pid == Some(id) {
                p.2.take(t, v);
            }
        }
        if let Some((kept, slicers)) = slot.get_mut(&id) {
            let seq = counts.entry(id).or_default();
            *seq += 1;
            for s in slicers.iter_mut() {
                s.take(*seq, t, v, kept);
            }
        }
    })?;
    let mut data = BTreeMap::new();
    for (id, (mut kept, mut slicers)) in slot {
        slicers.iter_mut().for_each(|s| s.flush(&mut kept));
        let topic = header.channels.iter().find(|c| c.0 == id).map(|c| c.1.clone()).unwrap_or_default();
        data.insert(topic, kept.finish());
    }
    let topics = header.channels.iter().map(|c| c.1.clone()).collect();
    Ok(Streamed { topics, data, paths })
}
