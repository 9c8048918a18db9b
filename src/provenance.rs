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
//! | `subsystem_files` | JSON object: every subsystem file's text as loaded, by resolved path |
//! | `input_files` | JSON object: every file a block read (a user's URDF, a recording an `mcap_source` replays), by absolute path: `{"bytes", "sha256", "attachment"}` |
//!
//! The input files' bytes are MCAP attachments named [`INPUT_PREFIX`]`<absolute path>`
//! (`attachment` names it), unless a file is longer than
//! [`MAX_EMBEDDED_INPUT_BYTES`](pa_graph_engine::limits::MAX_EMBEDDED_INPUT_BYTES): then only
//! its length and SHA-256 are recorded (`attachment` is null).
//!
//! `pa-graph run --from RUN.mcap` loads the diagram text, the subsystem files' texts, the input
//! files' bytes, `--set`s and duration from the recording and runs them again: the same binary
//! gives a byte-identical file, even if the diagram's subsystem files, URDF or replayed
//! recording have changed or gone since. An input file recorded by hash only is read again,
//! and refused if its SHA-256 differs.

use pa_graph_engine::diagram::{self, DiagramError, ErrorKind, Override};
use pa_graph_engine::input_files::{InputFiles, InputMap};
use pa_graph_engine::record::Attachment;
use pa_graph_engine::{record, Diagram, Registry};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Name of the provenance metadata record.
pub const META_NAME: &str = "pa-graph.provenance";

/// Name prefix of the attachments holding the input files' bytes (then the absolute path).
pub const INPUT_PREFIX: &str = "pa-graph.input:";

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
    /// Input files' bytes to use instead of the files (by absolute path; empty: read them).
    pub inputs: BTreeMap<String, Vec<u8>>,
    /// The input files' SHA-256 a rerun must find (by absolute path): the recorded ones.
    pub input_hashes: BTreeMap<String, String>,
}

impl Config {
    /// The configuration of diagram file `path` with `--set`s `set` and a duration override.
    pub fn from_file(path: &Path, set: &[String], duration: Option<f64>) -> Result<Self, String> {
        let file = path.display().to_string();
        // the size limit, a located UTF-8 error: as `check` reads it
        let text = diagram::read_text(path).map_err(|e| e.to_string())?;
        let parent = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let folder = std::path::absolute(&parent).unwrap_or(parent);
        let (files, inputs, input_hashes) = Default::default();
        Ok(Self { text, file, folder, set: set.to_vec(), duration, files, inputs, input_hashes })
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
        // absent from recordings made before they were recorded: the files are read again
        let recorded: BTreeMap<String, serde_json::Value> = match fields.get("input_files") {
            Some(t) => serde_json::from_str(t).map_err(|e| bad("input_files", e.to_string()))?,
            None => BTreeMap::new(),
        };
        let input_hashes = recorded
            .iter()
            .map(|(k, v)| {
                Ok((
                    k.clone(),
                    v["sha256"].as_str().ok_or_else(|| bad("input_files", format!("{k}: no sha256")))?.to_string(),
                ))
            })
            .collect::<Result<_, String>>()?;
        let attached = record::read_attachments(path, INPUT_PREFIX).map_err(|e| format!("error: {e}"))?;
        let inputs = attached
            .into_iter()
            .filter_map(|a| Some((a.name.strip_prefix(INPUT_PREFIX)?.to_string(), a.data)))
            .collect();
        Ok(Self {
            text: get("diagram_yaml")?,
            file: get("diagram_file")?,
            folder: PathBuf::from(get("diagram_folder")?),
            set,
            duration,
            files,
            inputs,
            input_hashes,
        })
    }

    /// Loads and checks the diagram, as a printable error. A rerun refuses an input file
    /// recorded by hash only whose SHA-256 has changed.
    pub fn load(&self, registry: &Registry) -> Result<Diagram, DiagramError> {
        let overrides = self.set.iter().map(|s| Override::parse(s)).collect::<Result<Vec<_>, _>>()?;
        let inputs = InputFiles::with_given(self.inputs.clone());
        let d = diagram::load_str_with(
            &self.text,
            &self.file,
            &self.folder,
            registry,
            &overrides,
            Some(&self.files),
            &inputs,
        )?;
        for (path, f) in &d.input_files {
            match self.input_hashes.get(path) {
                Some(want) if *want != f.sha256 => {
                    return Err(DiagramError::new(
                        ErrorKind::MissingFile,
                        &self.file,
                        format!(
                            "input file `{path}` is not the one the recording used: its SHA-256 is {}, the recording's {want}",
                            f.sha256
                        ),
                    )
                    .help("a file that large is recorded by its hash only: restore it to rerun the recording"))
                }
                _ => {}
            }
        }
        Ok(d)
    }

    /// The attachments of a run of this configuration: the bytes of every input file `d`'s
    /// blocks read that is small enough to embed.
    pub fn attachments(d: &Diagram) -> Vec<Attachment> {
        d.input_files
            .iter()
            .filter_map(|(path, f)| {
                let data = f.bytes.as_deref()?.clone();
                Some(Attachment {
                    name: format!("{INPUT_PREFIX}{path}"),
                    media_type: "application/octet-stream".into(),
                    data,
                })
            })
            .collect()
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
            ("input_files".to_string(), input_files_json(&d.input_files)),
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

/// The `input_files` field: length, SHA-256 and attachment name of every input file.
fn input_files_json(files: &InputMap) -> String {
    let entries: serde_json::Map<String, serde_json::Value> = files
        .iter()
        .map(|(path, f)| {
            let attachment = f.bytes.as_ref().map(|_| format!("{INPUT_PREFIX}{path}"));
            (path.clone(), serde_json::json!({"bytes": f.len, "sha256": f.sha256, "attachment": attachment}))
        })
        .collect();
    serde_json::Value::Object(entries).to_string()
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
            inputs: BTreeMap::new(),
            input_hashes: BTreeMap::new(),
        };
        let d = c.load(&pa_graph_blocks::registry()).unwrap();
        let (name, f) = c.metadata(&d);
        assert_eq!(name, META_NAME);
        assert_eq!(f["diagram_yaml"], text);
        assert_eq!(f["set"], r#"["g.k=3.5"]"#);
        assert_eq!(f["duration_s"], "0.25");
        assert_eq!(f["subsystem_files"], "{}", "no subsystem");
        assert_eq!(f["input_files"], "{}", "no file read");
        assert_eq!(f["version"], VERSION);
        let blocks: serde_json::Value = serde_json::from_str(&f["blocks"]).unwrap();
        assert_eq!(blocks[0]["name"], "g");
        assert_eq!(blocks[0]["params"]["k"], 3.5, "the --set value");
        assert_eq!(blocks[1]["kind"], "constant");
        assert!(blocks[1]["params"].as_object().is_some_and(|o| !o.is_empty()), "defaults filled in: {blocks}");
    }

    #[test]
    fn an_input_file_whose_hash_differs_from_the_recorded_one_is_refused() {
        // what `--from` does for a file too large to embed: read it again, compare the hash
        let dir = std::env::temp_dir().join(format!("pa-graph-provenance-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let reg = pa_graph_blocks::registry();
        let source = "name: src\nrate: 10\nduration: 1\nblocks:\n  c: {kind: constant}\nrecord: [c]\n";
        let mut sim = pa_graph_engine::Simulation::new(diagram::load_str(source, "src.yaml", &dir, &reg, &[]).unwrap());
        sim.record_to(&dir.join("src.mcap")).unwrap();
        sim.run().unwrap();
        sim.finish().unwrap();
        let text = "name: r\nrate: 10\nduration: 0.5\nblocks:\n  \
                    s: {kind: mcap_source, params: {file: src.mcap, topic: /c/y}}\nrecord: [s]\n";
        let mut c = Config {
            text: text.into(),
            file: "r.yaml".into(),
            folder: dir.clone(),
            set: Vec::new(),
            duration: None,
            files: BTreeMap::new(),
            inputs: BTreeMap::new(),
            input_hashes: BTreeMap::new(),
        };
        let d = c.load(&reg).unwrap();
        let (path, file) = d.input_files.iter().next().expect("the recording read is logged");
        assert_eq!(
            file.sha256,
            pa_graph_engine::input_files::sha256_hex(&std::fs::read(dir.join("src.mcap")).unwrap())
        );
        // the recorded hash: accepted; another: refused, naming the file and both hashes
        c.input_hashes = BTreeMap::from([(path.clone(), file.sha256.clone())]);
        assert!(c.load(&reg).is_ok());
        c.input_hashes = BTreeMap::from([(path.clone(), "0".repeat(64))]);
        let e = c.load(&reg).err().expect("refused").to_string();
        assert!(e.contains(path.as_str()) && e.contains(&file.sha256) && e.contains(&"0".repeat(64)), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
