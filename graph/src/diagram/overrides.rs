//! `--set block.param=value` command-line overrides.

use super::error::{suggest, DiagramError, ErrorKind};
use super::marks::{self, Pos};
use crate::limits::quote;
use serde_yaml::Value;

/// One override of a block parameter (`block.param=value`), or of its kind (`block.kind=KIND`).
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// Block name.
    pub block: String,
    /// Parameter name.
    pub param: String,
    /// New value (parsed as YAML, so `[1, 2, 3]` is a vector).
    pub value: Value,
    /// The override as written, for error messages.
    pub text: String,
}

impl Override {
    /// Parses `block.param=value`.
    pub fn parse(text: &str) -> Result<Self, DiagramError> {
        let err = |m: String| {
            DiagramError::new(ErrorKind::BadOverride, &format!("--set {}", quote(text)), m)
                .help("write `--set block.param=value`, the value in YAML, e.g. `--set robot.q0=[0,0.5,0,-1,0,1,0]`")
        };
        let (lhs, rhs) = text.split_once('=').ok_or_else(|| err("missing `=`".into()))?;
        let (block, param) =
            lhs.trim().split_once('.').ok_or_else(|| err(format!("`{}` is not `block.param`", quote(lhs))))?;
        if block.is_empty() || param.is_empty() {
            return Err(err(format!("`{}` is not `block.param`", quote(lhs))));
        }
        let value: Value =
            serde_yaml::from_str(rhs).map_err(|e| err(format!("value `{}` is not YAML: {e}", quote(rhs))))?;
        Ok(Self { block: block.to_string(), param: param.to_string(), value, text: text.to_string() })
    }

    /// How errors name the override: `--set block.param=value`, a long value cut.
    pub fn label(&self) -> String {
        format!("--set {}", quote(&self.text))
    }

    /// Paths of the value and of everything nested in it, relative to the parameter: `""`,
    /// then `/0`, `/1/t`... (as [`marks::Marks`] numbers them), so that an error about any part
    /// of the value is blamed on the override, not on the file.
    pub fn value_paths(&self) -> Vec<String> {
        fn walk(v: &Value, path: String, out: &mut Vec<String>) {
            match v {
                Value::Sequence(items) => {
                    for (i, x) in items.iter().enumerate() {
                        walk(x, format!("{path}/{i}"), out);
                    }
                }
                Value::Mapping(m) => {
                    for (k, x) in m {
                        if let Some(k) = k.as_str() {
                            walk(x, format!("{path}/{k}"), out);
                        }
                    }
                }
                _ => {}
            }
            out.push(path);
        }
        let mut out = Vec::new();
        walk(&self.value, String::new(), &mut out);
        out
    }

    /// Position (line 1, column in the whole `block.param=value` text) of the part of the value
    /// that parameter path `param` names (`q0[2]`, `schedule[0].t`: as blocks report them).
    pub fn locate(&self, param: &str) -> Pos {
        let start = self.text.find('=').map_or(0, |i| self.text[..=i].chars().count());
        let rhs = self.text.split_once('=').map_or("", |(_, r)| r);
        let rel = param.strip_prefix(self.param.as_str()).unwrap_or("");
        let rel = rel.replace(['.', '['], "/").replace(']', "");
        let rel = rel.trim_start_matches('/');
        let at = match marks::mark(rhs) {
            Ok(m) if rel.is_empty() => m.value(""),
            Ok(m) => m.key(rel),
            Err(_) => Pos { line: 1, col: 1 },
        };
        if at.line > 1 {
            return at; // a multi-line value: its own line and column
        }
        let lead = rhs.chars().take_while(|c| c.is_whitespace()).count();
        Pos { line: 1, col: start + if rel.is_empty() { lead + 1 } else { at.col } }
    }

    /// Writes the value into the diagram tree.
    pub fn apply(&self, root: &mut Value) -> Result<(), DiagramError> {
        let blocks = root.get_mut("blocks").and_then(Value::as_mapping_mut);
        let Some(blocks) = blocks else {
            return Err(DiagramError::new(ErrorKind::BadOverride, &self.label(), "the diagram has no blocks"));
        };
        let names: Vec<String> = blocks.keys().filter_map(|k| k.as_str().map(str::to_string)).collect();
        let Some(block) = blocks.get_mut(self.block.as_str()).and_then(Value::as_mapping_mut) else {
            return Err(DiagramError::new(
                ErrorKind::BadOverride,
                &self.label(),
                format!("no block `{}` in the diagram", self.block),
            )
            .block(&self.block)
            .help(suggest("blocks", &self.block, names.iter().map(String::as_str))));
        };
        // `--set block.kind=KIND` swaps the block's kind (no block has a parameter `kind`)
        if self.param == "kind" {
            if !self.value.is_string() {
                return Err(DiagramError::new(
                    ErrorKind::BadOverride,
                    &self.label(),
                    format!("the kind of block `{}` must be a kind's name (see `pa-graph blocks`)", self.block),
                )
                .block(&self.block));
            }
            block.insert(Value::from("kind"), self.value.clone());
            return Ok(());
        }
        let params = block.entry(Value::from("params")).or_insert_with(|| Value::Mapping(Default::default()));
        if params.is_null() {
            *params = Value::Mapping(Default::default());
        }
        match params.as_mapping_mut() {
            Some(m) => {
                m.insert(Value::from(self.param.as_str()), self.value.clone());
                Ok(())
            }
            None => Err(DiagramError::new(
                ErrorKind::BadOverride,
                &self.label(),
                format!("`params` of block `{}` is not a mapping", self.block),
            )
            .block(&self.block)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_applies_yaml_values() {
        let o = Override::parse("robot.q0=[0, 1, 2]").unwrap();
        assert_eq!(o.block, "robot");
        let mut root: Value = serde_yaml::from_str("blocks: {robot: {kind: robot}}").unwrap();
        o.apply(&mut root).unwrap();
        assert_eq!(root["blocks"]["robot"]["params"]["q0"], serde_yaml::from_str::<Value>("[0, 1, 2]").unwrap());
    }

    #[test]
    fn kind_swaps_the_blocks_kind() {
        let mut root: Value = serde_yaml::from_str("blocks: {f: {kind: frequency_extractor}}").unwrap();
        Override::parse("f.kind=zero_crossing_frequency").unwrap().apply(&mut root).unwrap();
        assert_eq!(root["blocks"]["f"]["kind"], Value::from("zero_crossing_frequency"));
        assert!(root["blocks"]["f"].get("params").is_none());
        assert!(Override::parse("f.kind=[1]").unwrap().apply(&mut root).is_err());
    }

    #[test]
    fn unknown_block_suggests() {
        let o = Override::parse("robto.q0=1").unwrap();
        let mut root: Value = serde_yaml::from_str("blocks: {robot: {kind: robot}}").unwrap();
        let e = o.apply(&mut root).unwrap_err();
        assert!(e.to_string().contains("did you mean `robot`"), "{e}");
        assert!(Override::parse("robot=1").is_err());
        assert!(Override::parse("robot.q0").is_err());
    }
}
