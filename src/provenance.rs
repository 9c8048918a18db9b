//! Provenance: what a recording needs to be told apart from another and to be rerun exactly.
//!
//! `pa-graph run` writes a second metadata record, [`META_NAME`], next to the recording
//! contract's `pa-graph` record:
//!
//! | key | value |
//! |---|---|
//! | `diagram_yaml` | the diagram's text as loaded |
//! | `diagram_file` | the diagram's path as given on the command line |
//! | `diagram_folder` | the absolute folder relative file parameters resolved against |
//! | `set` | every `--set`, as a JSON array of strings, in order |
//! | `duration_s` | the `--duration` override (s), empty if none |
//! | `version` | the pa-graph version |
//! | `git_commit` | the commit it was built from (only when built from a git checkout) |
//! | `blocks` | JSON array of `{"name", "kind", "params"}`, the parameters after defaults |
//!
//! `pa-graph run --from RUN.mcap` loads the diagram text, the subsystem files' texts, `--set`s
//! and duration from this record and runs them again: the same binary gives a byte-identical
//! file, even if the diagram's subsystem files have changed or gone since.

use pa_graph_engine::diagram::{self, DiagramError, Override};
use pa_graph_engine::{record, Diagram, Registry};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Name of the provenance metadata record.
pub const META_NAME: &str = "pa-graph.provenance";

/// The pa-graph version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit the binary was built from, if it was built from a git checkout.
pub const GIT_COMMIT: Option<&str> = option_env!("PA_GRAPH_GIT_COMMIT");

/// A run's configuration: the diagram text, where it came from, the overrides.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// The diagram's text as loaded.
    pub text: String,
    /// The diagram's path as given (names it in errors; its stem is the default name).
    pub file: String,
    /// Absolute folder relative file parameters resolve against.
    pub folder: PathBuf,
    /// Every `--set`, in order.
    pub set: Vec<String>,
    /// The `--duration` override (s).
    pub duration: Option<f64>,
    /// Subsystem files' texts to use instead of the files (by resolved path; empty: read them).
    pub files: BTreeMap<String, String>,
}

impl Config {
    /// The configuration of diagram file `path` with `--set`s `set` and a duration override.
    pub fn from_file(path: &Path, set: &[String], duration: Option<f64>) -> Result<Self, String> {
        let file = path.display().to_string();
        // the size limit, a located UTF-8 error: as `check` reads it
        let text = diagram::read_text(path).map_err(|e| e.to_string())?;
        let parent = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let folder = std::path::absolute(&parent).unwrap_or(parent);
        Ok(Self { text, file, folder, set: set.to_vec(), duration, files: BTreeMap::new() })
    }

    /// The configuration a recording was made with (its [`META_NAME`] record), with further
    /// `--set`s `more` appended.
    pub fn from_recording(path: &Path, more: &[String]) -> Result<Self, String> {
        let fields = record::read_metadata(path, META_NAME).map_err(|e| format!("error: {e}"))?.ok_or_else(|| {
            format!("error: {} has no {META_NAME:?} metadata record (made by an older pa-graph?)", path.display())
        })?;
        let bad = |k: &str, why: String| format!("error: {}: provenance {k:?}: {why}", path.display());
        let get = |k: &str| fields.get(k).cloned().ok_or_else(|| bad(k, "missing".into()));
        let mut set: Vec<String> = serde_json::from_str(&get("set")?).map_err(|e| bad("set", e.to_string()))?;
        set.extend(more.iter().cloned());
        let duration = match get("duration_s")?.as_str() {
            "" => None,
            s => Some(s.parse::<f64>().map_err(|e| bad("duration_s", e.to_string()))?),
        };
        // absent from recordings made before it was recorded: the files are read again
        let files = match fields.get("subsystem_files") {
            Some(t) => serde_json::from_str(t).map_err(|e| bad("subsystem_files", e.to_string()))?,
            None => BTreeMap::new(),
        };
        Ok(Self {
            text: get("diagram_yaml")?,
            file: get("diagram_file")?,
            folder: PathBuf::from(get("diagram_folder")?),
            set,
            duration,
            files,
        })
    }

    /// Loads and checks the diagram, as a printable error.
    pub fn load(&self, registry: &Registry) -> Result<Diagram, DiagramError> {
        let overrides = self.set.iter().map(|s| Override::parse(s)).collect::<Result<Vec<_>, _>>()?;
        diagram::load_str_with(&self.text, &self.file, &self.folder, registry, &overrides, Some(&self.files))
    }

    /// The [`META_NAME`] record of a run of this configuration, `d` the diagram it loaded.
    pub fn metadata(&self, d: &Diagram) -> (String, BTreeMap<String, String>) {
        let blocks: Vec<serde_json::Value> =
            d.blocks.iter().map(|b| serde_json::json!({"name": b.name, "kind": b.kind, "params": b.params})).collect();
        let mut fields = BTreeMap::from([
            ("diagram_yaml".to_string(), self.text.clone()),
            ("diagram_file".to_string(), self.file.clone()),
            ("diagram_folder".to_string(), self.folder.display().to_string()),
            ("subsystem_files".to_string(), serde_json::to_string(&d.subsystem_files).unwrap_or_default()),
            ("set".to_string(), serde_json::to_string(&self.set).unwrap_or_default()),
            ("duration_s".to_string(), self.duration.map(|s| format!("{s:?}")).unwrap_or_default()),
            ("version".to_string(), VERSION.to_string()),
            ("blocks".to_string(), serde_json::Value::Array(blocks).to_string()),
        ]);
        if let Some(c) = GIT_COMMIT {
            fields.insert("git_commit".to_string(), c.to_string());
        }
        (META_NAME.to_string(), fields)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_record_holds_the_text_the_sets_and_the_parameters_after_defaults() {
        let text = "name: p\nrate: 100\nduration: 1\nblocks:\n  g: {kind: gain, params: {k: 2}, inputs: {u: c.y}}\n  c: {kind: constant}\n";
        let c = Config {
            text: text.into(),
            file: "p.yaml".into(),
            folder: PathBuf::from("/x"),
            set: vec!["g.k=3.5".into()],
            duration: Some(0.25),
            files: BTreeMap::new(),
        };
        let d = c.load(&pa_graph_blocks::registry()).unwrap();
        let (name, f) = c.metadata(&d);
        assert_eq!(name, META_NAME);
        assert_eq!(f["diagram_yaml"], text);
        assert_eq!(f["set"], r#"["g.k=3.5"]"#);
        assert_eq!(f["duration_s"], "0.25");
        assert_eq!(f["subsystem_files"], "{}", "no subsystem");
        assert_eq!(f["version"], VERSION);
        let blocks: serde_json::Value = serde_json::from_str(&f["blocks"]).unwrap();
        assert_eq!(blocks[0]["name"], "g");
        assert_eq!(blocks[0]["params"]["k"], 3.5, "the --set value");
        assert_eq!(blocks[1]["kind"], "constant");
        assert!(blocks[1]["params"].as_object().is_some_and(|o| !o.is_empty()), "defaults filled in: {blocks}");
    }
}
