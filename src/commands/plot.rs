//! `pa-graph plot RUN.mcap`: the figures of a recording, as PNG and SVG.

use std::path::Path;

/// Draws the figures of `file` (its own `plots:` section, or the one of `plots`) into `out`
/// (default: the recording's folder), printing each file written.
pub fn plot(file: &Path, out: Option<&Path>, plots: Option<&Path>) -> Result<(), String> {
    let folder = file.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let out = out.unwrap_or(folder);
    let written = pa_graph::plot::plot_recording(file, plots, out).map_err(|e| e.to_string())?;
    for f in written {
        outln!("{}", f.display());
    }
    Ok(())
}
