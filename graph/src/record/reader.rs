//! Reading a recording back (tests, plots): [`read`] gives a [`Recording`], one [`Series`] per
//! channel, values as `f64` (booleans as 0/1).

use super::error::RecordError;
use super::writer::META_NAME;
use super::RecordMeta;
use crate::port::PortType;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// The messages of one channel, in file (= time) order.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The channel's topic, `/<block>/<port>`.
    pub topic: String,
    /// The port type, from the channel's `port_type` metadata (`None` if absent or unknown).
    pub port_type: Option<PortType>,
    /// Log time of each message (s): `times_ns[i] / 1e9`.
    pub times: Vec<f64>,
    /// Log time of each message (ns), as in the file.
    pub times_ns: Vec<u64>,
    /// Value of each message: one number (`f64`, `bool` as 0/1) or the array's numbers.
    pub values: Vec<Vec<f64>>,
}

impl Series {
    /// Number of messages.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// True if the channel has no message.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Component `j` of every message (`None` if a message is shorter), e.g. `column(0)` of a
    /// scalar channel or the `z` of a `vec3` with `column(2)`.
    pub fn column(&self, j: usize) -> Option<Vec<f64>> {
        self.values.iter().map(|v| v.get(j).copied()).collect()
    }

    /// The last message's value.
    pub fn last(&self) -> Option<&[f64]> {
        self.values.last().map(Vec::as_slice)
    }
}

/// A whole recording: its metadata and every channel, in channel-id order.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// Diagram name, rate and duration, from the file's `pa-graph` metadata record.
    pub meta: RecordMeta,
    series: Vec<Series>,
    index: BTreeMap<String, usize>,
}

impl Recording {
    /// The channel of `topic`, e.g. `rec.series("/kappa/kappa")`.
    pub fn series(&self, topic: &str) -> Option<&Series> {
        self.index.get(topic).map(|&i| &self.series[i])
    }

    /// Every channel, in channel-id order (the recorder's spec order).
    pub fn all(&self) -> &[Series] {
        &self.series
    }

    /// Every topic, in channel-id order.
    pub fn topics(&self) -> impl Iterator<Item = &str> {
        self.series.iter().map(|s| s.topic.as_str())
    }
}

/// Parses a [`PortType`] as [`PortType`]'s `Display` writes it (`vec3`, `vector[7]`,
/// `matrix[6x7]`...).
fn parse_port_type(s: &str) -> Option<PortType> {
    let sized = |prefix: &str| s.strip_prefix(prefix).and_then(|r| r.strip_suffix(']'));
    Some(match s {
        "f64" => PortType::F64,
        "bool" => PortType::Bool,
        "vec3" => PortType::Vec3,
        "vec6" => PortType::Vec6,
        "quat" => PortType::Quat,
        "mat3" => PortType::Mat3,
        _ => {
            if let Some(n) = sized("vector[") {
                PortType::Vector(n.parse().ok()?)
            } else {
                let (r, c) = sized("matrix[")?.split_once('x')?;
                PortType::Matrix(r.parse().ok()?, c.parse().ok()?)
            }
        }
    })
}

/// Parses a message `{"value":V}`.
fn parse_value(data: &[u8]) -> Result<Vec<f64>, String> {
    let json: Value = serde_json::from_slice(data).map_err(|e| format!("message is not JSON: {e}"))?;
    let value = match json.as_object() {
        Some(o) if o.len() == 1 => o.get("value"),
        _ => None,
    };
    let number = |v: &Value| v.as_f64().ok_or_else(|| format!("{v} is not a number"));
    match value {
        Some(Value::Bool(b)) => Ok(vec![f64::from(u8::from(*b))]),
        Some(Value::Array(items)) => items.iter().map(number).collect(),
        Some(v) => Ok(vec![number(v)?]),
        None => Err(format!("message {json} is not {{\"value\": V}}")),
    }
}

fn parse_meta(fields: &BTreeMap<String, String>) -> Result<RecordMeta, String> {
    let get = |k: &str| fields.get(k).ok_or_else(|| format!("metadata has no {k:?}"));
    let number = |k: &str| get(k)?.parse::<f64>().map_err(|e| format!("metadata {k:?}: {e}"));
    Ok(RecordMeta {
        diagram: get("diagram")?.clone(),
        rate_hz: number("rate_hz")?,
        duration_s: number("duration_s")?,
        plots: get("plots").cloned().unwrap_or_default(),
    })
}

/// The bytes of the finished recording at `path` and its summary section.
fn open(path: &Path) -> Result<(Vec<u8>, mcap::read::Summary), RecordError> {
    let bad = |reason: String| RecordError::Malformed { path: path.to_path_buf(), reason };
    let bytes = std::fs::read(path).map_err(|source| RecordError::Read { path: path.to_path_buf(), source })?;
    let summary = mcap::read::Summary::read(&bytes)
        .map_err(|e| bad(super::error::mcap_detail(&e)))?
        .ok_or_else(|| bad("no summary section (was the recording finished?)".into()))?;
    Ok((bytes, summary))
}

/// Reads every channel of the recording at `path`.
pub fn read(path: &Path) -> Result<Recording, RecordError> {
    let bad = |reason: String| RecordError::Malformed { path: path.to_path_buf(), reason };
    let mcap_err = |e: mcap::McapError| bad(super::error::mcap_detail(&e));
    let (bytes, summary) = open(path)?;

    let index = summary.metadata_indexes.iter().find(|m| m.name == META_NAME);
    let index = index.ok_or_else(|| bad(format!("no {META_NAME:?} metadata record")))?;
    let meta = parse_meta(&mcap::read::metadata(&bytes, index).map_err(mcap_err)?.metadata).map_err(bad)?;

    let channels: BTreeMap<u16, _> = summary.channels.iter().map(|(id, c)| (*id, c.clone())).collect();
    let mut slot = BTreeMap::new();
    let mut series = Vec::with_capacity(channels.len());
    // Derived channels (a 3D scene, the robot description) are not signals: no `port_type`.
    for (id, c) in channels.iter().filter(|(_, c)| c.metadata.contains_key("port_type")) {
        if c.message_encoding != "json" {
            return Err(bad(format!("channel {} has message encoding {:?}, not json", c.topic, c.message_encoding)));
        }
        slot.insert(*id, series.len());
        series.push(Series {
            topic: c.topic.clone(),
            port_type: c.metadata.get("port_type").and_then(|s| parse_port_type(s)),
            times: Vec::new(),
            times_ns: Vec::new(),
            values: Vec::new(),
        });
    }
    for message in mcap::MessageStream::new(&bytes).map_err(mcap_err)? {
        let message = message.map_err(mcap_err)?;
        if !channels.contains_key(&message.channel.id) {
            return Err(bad(format!("message on channel {} missing from the summary", message.channel.id)));
        }
        let Some(s) = slot.get(&message.channel.id).map(|&i| &mut series[i]) else {
            continue;
        };
        let value =
            parse_value(&message.data).map_err(|e| bad(format!("{} at {} ns: {e}", s.topic, message.log_time)))?;
        s.times_ns.push(message.log_time);
        s.times.push(message.log_time as f64 / 1e9);
        s.values.push(value);
    }
    let index = series.iter().enumerate().map(|(i, s)| (s.topic.clone(), i)).collect();
    Ok(Recording { meta, series, index })
}

/// The metadata record `name` of the recording at `path` (`None` if it has none), e.g.
/// `pa-graph.provenance`.
pub fn read_metadata(path: &Path, name: &str) -> Result<Option<BTreeMap<String, String>>, RecordError> {
    let bad = |reason: String| RecordError::Malformed { path: path.to_path_buf(), reason };
    let mcap_err = |e: mcap::McapError| bad(super::error::mcap_detail(&e));
    let (bytes, summary) = open(path)?;
    match summary.metadata_indexes.iter().find(|m| m.name == name) {
        Some(index) => Ok(Some(mcap::read::metadata(&bytes, index).map_err(mcap_err)?.metadata)),
        None => Ok(None),
    }
}

/// The attachments of the recording at `path` whose name starts with `prefix`, in file order
/// (e.g. the input files `pa-graph run` embeds for `run --from`).
pub fn read_attachments(path: &Path, prefix: &str) -> Result<Vec<super::Attachment>, RecordError> {
    let bad = |reason: String| RecordError::Malformed { path: path.to_path_buf(), reason };
    let mcap_err = |e: mcap::McapError| bad(super::error::mcap_detail(&e));
    let (bytes, summary) = open(path)?;
    let mut out = Vec::new();
    for index in summary.attachment_indexes.iter().filter(|a| a.name.starts_with(prefix)) {
        let a = mcap::read::attachment(&bytes, index).map_err(mcap_err)?;
        out.push(super::Attachment { name: a.name, media_type: a.media_type, data: a.data.into_owned() });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn port_types_parse_back_from_their_names() {
        for ty in [
            PortType::F64,
            PortType::Bool,
            PortType::Vec3,
            PortType::Vec6,
            PortType::Quat,
            PortType::Mat3,
            PortType::Vector(7),
            PortType::Matrix(6, 7),
        ] {
            assert_eq!(parse_port_type(&ty.to_string()), Some(ty));
        }
        assert_eq!(parse_port_type("matrix[6]"), None);
        assert_eq!(parse_port_type("vector[x]"), None);
    }

    #[test]
    fn values_parse_or_fail_clearly() {
        assert_eq!(parse_value(br#"{"value":-0.5}"#), Ok(vec![-0.5]));
        assert_eq!(parse_value(br#"{"value":true}"#), Ok(vec![1.0]));
        assert_eq!(parse_value(br#"{"value":[1.0,2e-3]}"#), Ok(vec![1.0, 2e-3]));
        for bad in [&br#"{"val":1}"#[..], br#"{"value":1,"x":2}"#, br#"{"value":"a"}"#, br#"[1]"#, b"{"] {
            assert!(parse_value(bad).is_err(), "{}", String::from_utf8_lossy(bad));
        }
    }
}
