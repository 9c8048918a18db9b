//! The registry maps `kind:` names to block constructors.

use crate::block::{Block, BlockKind, BuildCtx};
use crate::params::{ParamDoc, ParamError, Params};
use std::collections::BTreeMap;

/// Constructor of a block from its YAML `params:` (`Null` when absent).
pub type MakeFn = fn(&serde_yaml::Value, &BuildCtx) -> Result<Box<dyn Block>, ParamError>;

/// One registered kind.
#[derive(Clone)]
pub struct KindEntry {
    /// The `kind:` name.
    pub kind: &'static str,
    /// One-line description.
    pub summary: &'static str,
    /// Documentation of the parameters.
    pub params: fn() -> Vec<ParamDoc>,
    /// Constructor.
    pub make: MakeFn,
    /// The parameters with every default filled in, as JSON (for the recording's provenance).
    pub resolve: ResolveFn,
}

/// The parameters of a block after defaults, from its YAML `params:` (`Null` when absent).
pub type ResolveFn = fn(&serde_yaml::Value) -> Result<serde_json::Value, ParamError>;

fn resolve<B: BlockKind>(value: &serde_yaml::Value) -> Result<serde_json::Value, ParamError> {
    let params: B::Params = if value.is_null() {
        B::Params::default()
    } else {
        serde_path_to_error::deserialize(value.clone()).map_err(deser_error)?
    };
    serde_json::to_value(&params).map_err(|e| ParamError::general(e.to_string()))
}

/// All block kinds a diagram may use, sorted by name.
#[derive(Clone, Default)]
pub struct Registry {
    kinds: BTreeMap<&'static str, KindEntry>,
}

fn make<B: BlockKind>(value: &serde_yaml::Value, ctx: &BuildCtx) -> Result<Box<dyn Block>, ParamError> {
    let params: B::Params = if value.is_null() {
        B::Params::default()
    } else {
        serde_path_to_error::deserialize(value.clone()).map_err(deser_error)?
    };
    Ok(Box::new(B::build(params, ctx)?))
}

/// A deserialization error as a [`ParamError`] naming the parameter's path.
fn deser_error(e: serde_path_to_error::Error<serde_yaml::Error>) -> ParamError {
    let path = e.path().to_string();
    let inner = e.into_inner().to_string();
    // serde names an unknown field in its message; blame that field.
    let unknown = inner.split('`').nth(1).filter(|_| inner.starts_with("unknown field"));
    let param = match (unknown, path.as_str()) {
        (Some(f), "." | "") => f.to_string(),
        (Some(f), p) if !p.ends_with(f) => format!("{p}.{f}"),
        (_, p) => p.to_string(),
    };
    if param.is_empty() || param == "." {
        ParamError::general(inner)
    } else {
        ParamError::new(&param, inner)
    }
}

impl Registry {
    /// An empty registry.
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers kind `B`. A second registration of the same name replaces the first.
    pub fn add<B: BlockKind>(&mut self) -> &mut Self {
        self.kinds.insert(
            B::KIND,
            KindEntry {
                kind: B::KIND,
                summary: B::SUMMARY,
                params: <B::Params as Params>::docs,
                make: make::<B>,
                resolve: resolve::<B>,
            },
        );
        self
    }

    /// The entry of `kind`, if registered.
    pub fn get(&self, kind: &str) -> Option<&KindEntry> {
        self.kinds.get(kind)
    }

    /// Every entry, sorted by kind name.
    pub fn entries(&self) -> impl Iterator<Item = &KindEntry> {
        self.kinds.values()
    }

    /// Every kind name, sorted.
    pub fn names(&self) -> Vec<&'static str> {
        self.kinds.keys().copied().collect()
    }
}
