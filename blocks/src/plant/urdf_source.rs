//! Where a robot's URDF comes from: a built-in description (`builtin:<name>`, compiled into
//! the binary, so a diagram runs from any folder) or a file resolved against the diagram's
//! folder.

use pa_graph_engine::BuildCtx;
use std::path::Path;

/// Prefix of a built-in URDF in a `urdf` parameter: `builtin:kuka_lwr4plus`.
pub const BUILTIN_PREFIX: &str = "builtin:";

/// The default `urdf` parameter: the built-in KUKA LWR 4+ with its wiping tool.
pub const DEFAULT: &str = "builtin:kuka_lwr4plus";

/// The URDFs compiled into the binary, by name (`robots/<name>.urdf` of the repository).
pub const BUILTIN: &[(&str, &str)] = &[("kuka_lwr4plus", include_str!("../../../robots/kuka_lwr4plus.urdf"))];

/// A URDF's text and a name for it in messages (`builtin:<name>` or the absolute file path).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UrdfText {
    /// The URDF XML.
    pub text: String,
    /// Where it came from, for messages and for the recording (`builtin:kuka_lwr4plus`, or
    /// the file's absolute path).
    pub source: String,
}

/// The built-in URDF `name` (without the prefix), if there is one.
pub fn builtin(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Reads the URDF named by a `urdf` parameter: `builtin:<name>`, or a file, relative paths
/// resolved against the diagram's folder. A missing file's error shows the absolute path it
/// looked at and the folder it was relative to.
pub fn load(spec: &str, ctx: &BuildCtx) -> Result<UrdfText, String> {
    if let Some(name) = spec.strip_prefix(BUILTIN_PREFIX) {
        let names: Vec<&str> = BUILTIN.iter().map(|(n, _)| *n).collect();
        return builtin(name)
            .map(|t| UrdfText { text: t.to_string(), source: spec.to_string() })
            .ok_or_else(|| format!("no built-in URDF `{name}`; built in: {}", names.join(", ")));
    }
    // through the build context: the recording's provenance holds the file (`run --from`)
    let (absolute, bytes) = ctx.read_file(spec);
    let text = bytes.and_then(|b| {
        String::from_utf8(b).map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e.utf8_error()))
    });
    text.map(|text| UrdfText { text, source: absolute.display().to_string() }).map_err(|e| {
        let relative = if Path::new(spec).is_absolute() {
            String::new()
        } else {
            let base = std::path::absolute(&ctx.base_dir).unwrap_or_else(|_| ctx.base_dir.clone());
            format!(" (`{spec}` relative to the diagram's folder `{}`)", base.display())
        };
        format!("cannot read URDF file `{}`{relative}: {e}; or use the built-in arm `{DEFAULT}`", absolute.display())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn ctx(dir: &str) -> BuildCtx {
        BuildCtx::new(1e-3, PathBuf::from(dir))
    }

    #[test]
    fn the_builtin_arm_is_the_repository_file() {
        let repo = concat!(env!("CARGO_MANIFEST_DIR"), "/../robots/kuka_lwr4plus.urdf");
        let u = load(DEFAULT, &ctx("/nowhere")).unwrap();
        assert_eq!(u.text, std::fs::read_to_string(repo).unwrap());
        assert_eq!(u.source, DEFAULT);
        let e = load("builtin:ur5", &ctx(".")).unwrap_err();
        assert!(e.contains("`ur5`") && e.contains("kuka_lwr4plus"), "{e}");
    }

    #[test]
    fn files_resolve_against_the_diagram_folder_and_fail_with_the_absolute_path() {
        let u = load("../robots/kuka_lwr4plus.urdf", &ctx(env!("CARGO_MANIFEST_DIR"))).unwrap();
        assert!(Path::new(&u.source).is_absolute() && u.text.contains("<robot"), "{}", u.source);
        let e = load("arm.urdf", &ctx("some/folder")).unwrap_err();
        let cwd = std::env::current_dir().unwrap();
        let abs = cwd.join("some/folder/arm.urdf");
        assert!(e.contains(&format!("`{}`", abs.display())), "{e}");
        assert!(
            e.contains(&format!("relative to the diagram's folder `{}`", cwd.join("some/folder").display())),
            "{e}"
        );
        assert!(e.contains(DEFAULT), "{e}");
        let e = load("/abs/arm.urdf", &ctx("x")).unwrap_err();
        assert!(e.contains("`/abs/arm.urdf`") && !e.contains("relative to"), "{e}");
    }
}
