//! `mcap_source`: a topic of an MCAP recording as a signal, resampled onto the tick.
//!
//! The whole topic is read when the diagram is built (never in the tick): either this
//! project's recording contract (`{"value": V}` messages, the default `fields: [value]`) or
//! any JSON-encoded topic, the numbers picked by field paths (`fields: [position.x,
//! position.y, position.z]`; `a.b[2]` or `a.b.2` index an array). Each field gives a number,
//! a boolean (1/0) or an array of numbers; together they give the output's `width` values.
//!
//! Time: the file time of tick time `t` is `t + offset` from the file's first message (of any
//! topic, so several sources of one file stay aligned). With `loop`, the topic repeats with the
//! period of its span plus one mean sample interval. Outside the topic's samples (before the
//! first, after the last) the output would be NaN: before tick 0 the diagram's loader (and
//! `run` for a `--duration`) refuses a run whose ticks, shifted by `offset`, leave the topic's
//! times, naming this block, the file, the times the topic holds and the times the run needs
//! ([`Block::check_times`]). Should a tick still fall outside, the NaN stops the run there.
//!
//! | port | dir | type | meaning |
//! |---|---|---|---|
//! | `y` | out | `type` (`width`) | the topic's value at `t` |
//!
//! # Parameters
//! | name | default | unit | meaning |
//! |---|---|---|---|
//! | `file` | (required) | | the MCAP file, relative to the diagram's folder |
//! | `topic` | (required) | | the topic, e.g. `/robot/p` |
//! | `fields` | `[value]` | | field paths of the numbers in each JSON message |
//! | `type`, `width` | `f64` | | output type: `f64`, `bool`, `vec3`, `vec6`, `quat`, `mat3` or `vector` (with `width`) |
//! | `interpolation` | `hold` | | `hold` (zero-order hold) or `linear` |
//! | `offset` | 0 | s | file time (from its first message) at `t = 0` |
//! | `loop` | false | | repeat the topic |
//!
//! Equations: hold `y(t) = v_i` with `t_i <= t < t_{i+1}`; linear
//! `y(t) = v_i + (v_{i+1} - v_i) (t - t_i) / (t_{i+1} - t_i)` (exactly `v_i` at `t_i`).
//! Times are compared in integer nanoseconds, so a recording of every tick replays bit for bit.

use super::track::{Interpolation, Track};
use crate::math::signal_type::{signal_type, Family};
use pa_graph_engine::diagram::error::did_you_mean;
use pa_graph_engine::{
    params, Block, BlockKind, BuildCtx, InputPort, Inputs, OutputPort, Outputs, ParamError, PortType, Tick,
};
use serde_json::Value;
use std::collections::BTreeMap;

params! {
    /// Parameters of [`McapSource`].
    pub struct McapSourceParams {
        /// The MCAP file, relative to the diagram's folder.
        file: String = String::new(), "";
        /// The topic to read, e.g. `/robot/p`.
        topic: String = String::new(), "";
        /// Field paths of the numbers in each JSON message (`value` for pa-graph recordings).
        fields: Vec<String> = vec!["value".to_string()], "";
        /// Output type: `f64`, `bool`, `vec3`, `vec6`, `quat`, `mat3` or `vector` (with `width`).
        r#type: String = "f64".into(), "";
        /// Number of elements, required with `type: vector`.
        width: Option<usize> = None, "1";
        /// Resampling: `hold` (zero-order hold) or `linear`.
        interpolation: String = "hold".into(), "";
        /// File time (from the file's first message) at t = 0.
        offset: f64 = 0.0, "s";
        /// Repeat the topic (period: its span plus one mean sample interval).
        r#loop: bool = false, "";
    }
}

/// The `mcap_source` block (see the module documentation).
pub struct McapSource {
    track: Track,
    how: Interpolation,
    ty: PortType,
    offset_ns: i64,
    looped: bool,
    /// The file (absolute path) and topic, for messages.
    file: String,
    topic: String,
}

/// The numbers at `path` of `msg` appended to `out`, or why not.
fn pick(msg: &Value, path: &str, out: &mut Vec<f64>) -> Result<(), String> {
    let mut v = msg;
    for seg in path.replace('[', ".").replace(']', "").split('.').filter(|s| !s.is_empty()) {
        v = match v {
            Value::Object(o) => o.get(seg).ok_or_else(|| {
                let keys: Vec<&str> = o.keys().map(String::as_str).collect();
                let hint = did_you_mean(seg, keys.iter().copied()).map(|h| format!("; {h}")).unwrap_or_default();
                format!("has no field `{seg}` (fields: {}){hint}", keys.join(", "))
            })?,
            Value::Array(a) => seg
                .parse::<usize>()
                .ok()
                .and_then(|i| a.get(i))
                .ok_or_else(|| format!("`{seg}` is not an index of an array of {}", a.len()))?,
            other => return Err(format!("`{seg}` goes into {other}, which has no fields")),
        };
    }
    let number = |x: &Value| x.as_f64().ok_or_else(|| format!("`{path}` holds {x}, not a number"));
    match v {
        Value::Bool(b) => out.push(f64::from(u8::from(*b))),
        Value::Array(items) => {
            for x in items {
                out.push(number(x)?);
            }
        }
        x => out.push(number(x)?),
    }
    Ok(())
}

/// Reads `topic` of the MCAP `bytes` into a track of `width` values per message, times from
/// the file's first message.
fn read_track(bytes: &[u8], file: &str, topic: &str, fields: &[String], ty: PortType) -> Result<Track, ParamError> {
    let mcap_err = |e: mcap::McapError| ParamError::new("file", format!("`{file}` is not a readable MCAP file: {e}"));
    let mut topics = BTreeMap::new();
    let mut start = i64::MAX;
    let (mut times, mut values) = (Vec::new(), Vec::new());
    let width = ty.width();
    for message in mcap::MessageStream::new(bytes).map_err(mcap_err)? {
        let message = message.map_err(mcap_err)?;
        let t = i64::try_from(message.log_time).unwrap_or(i64::MAX);
        start = start.min(t);
        if message.channel.topic != topic {
            topics.entry(message.channel.topic.clone()).or_insert(());
            continue;
        }
        if message.channel.message_encoding != "json" {
            let enc = &message.channel.message_encoding;
            return Err(ParamError::new(
                "topic",
                format!("`{topic}` of `{file}` is {enc}-encoded; mcap_source reads JSON"),
            ));
        }
        let at = |why: String| {
            ParamError::new(
                "fields",
                format!("`{topic}` of `{file}`, message {} (log time {t} ns): {why}", times.len()),
            )
        };
        let msg: Value = serde_json::from_slice(&message.data).map_err(|e| at(format!("not JSON: {e}")))?;
        let before = values.len();
        for f in fields {
            pick(&msg, f, &mut values).map_err(|e| at(format!("`{f}` {e}")))?;
        }
        let got = values.len() - before;
        if got != width {
            return Err(at(format!("fields {fields:?} give {got} number(s), the output `{ty}` needs {width}")));
        }
        if times.last().is_some_and(|&l| t < l) {
            return Err(at("log times go backwards".into()));
        }
        times.push(t);
    }
    if times.is_empty() {
        let names: Vec<&str> = topics.keys().map(String::as_str).collect();
        let hint = did_you_mean(topic, names.iter().copied()).map(|h| format!("{h} ")).unwrap_or_default();
        return Err(ParamError::new(
            "topic",
            format!(
                "`{file}` has no messages on `{topic}`; {hint}topics: {}",
                if names.is_empty() { "none".into() } else { names.join(", ") }
            ),
        ));
    }
    for t in &mut times {
        *t -= start;
    }
    Ok(Track::new(times, values, width))
}

impl BlockKind for McapSource {
    const KIND: &'static str = "mcap_source";
    const SUMMARY: &'static str = "a topic of an MCAP recording, resampled onto the tick (hold or linear)";
    type Params = McapSourceParams;

    fn build(p: McapSourceParams, ctx: &BuildCtx) -> Result<Self, ParamError> {
        if p.file.is_empty() {
            return Err(ParamError::new("file", "is required: the MCAP file to read"));
        }
        if p.topic.is_empty() {
            return Err(ParamError::new("topic", "is required, e.g. `/robot/p`"));
        }
        if p.fields.is_empty() {
            return Err(ParamError::new("fields", "needs at least one field path, e.g. `[value]`"));
        }
        let how = match p.interpolation.as_str() {
            "hold" => Interpolation::Hold,
            "linear" => Interpolation::Linear,
            other => {
                return Err(ParamError::new("interpolation", format!("must be `hold` or `linear`, got `{other}`")))
            }
        };
        let ty = signal_type(&p.r#type, p.width, Family::Any)?;
        if ty == PortType::Bool && how == Interpolation::Linear {
            return Err(ParamError::new("interpolation", "must be `hold` for a `bool` output"));
        }
        pa_graph_engine::check::finite("offset", p.offset)?;
        // through the build context: the recording's provenance holds the file (`run --from`)
        let (path, bytes) = ctx.read_file(&p.file);
        let shown = path.display().to_string();
        let bytes = bytes.map_err(|e| ParamError::new("file", format!("cannot read `{shown}`: {e}")))?;
        let track = read_track(&bytes, &shown, &p.topic, &p.fields, ty)?;
        let offset_ns = (p.offset * 1e9).round() as i64;
        Ok(Self { track, how, ty, offset_ns, looped: p.r#loop, file: shown, topic: p.topic })
    }
}

impl McapSource {
    /// The samples read from the file.
    pub fn track(&self) -> &Track {
        &self.track
    }

    /// File time (ns from the first message) of tick time `t` (s).
    fn file_time(&self, t: f64) -> i64 {
        let ft = (t * 1e9).round() as i64 + self.offset_ns;
        if !self.looped {
            return ft;
        }
        let first = self.track.first();
        first + (ft - first).rem_euclid(self.track.period())
    }
}

impl Block for McapSource {
    fn inputs(&self) -> Vec<InputPort> {
        Vec::new()
    }

    fn outputs(&self) -> Vec<OutputPort> {
        vec![OutputPort::new("y", self.ty, "", "the topic's value at t (NaN outside the file)")]
    }

    fn check_times(&self, t_last: f64) -> Result<(), String> {
        if self.looped {
            return Ok(());
        }
        let (first, last) = (self.track.first(), self.track.last());
        let (from, to) = (self.file_time(0.0), self.file_time(t_last));
        if first <= from && to <= last {
            return Ok(());
        }
        let s = |ns: i64| ns as f64 / 1e9;
        let help = if last - first >= to - from {
            format!("an `offset` from {} s to {} s fits", s(first), s(last - (to - from)))
        } else {
            format!(
                "the run's ticks span {t_last} s, the topic only {} s: shorten the run (`duration`) or set `loop: true`",
                s(last - first)
            )
        };
        Err(format!(
            "`{}` holds `{}` from {} s to {} s (file time, from its first message), the run needs {} s to {} s \
             (offset {} s + tick times 0 s to {t_last} s); {help}",
            self.file,
            self.topic,
            s(first),
            s(last),
            s(from),
            s(to),
            s(self.offset_ns)
        ))
    }

    fn output(&mut self, tick: &Tick, _u: &Inputs, y: &mut Outputs) {
        let ft = self.file_time(tick.t);
        let out = y.slice_mut(0);
        if !self.track.sample(ft, self.how, out) {
            out.fill(f64::NAN);
        }
    }
}

#[cfg(test)]
mod tests;
