//! `pa-graph plot RUN.mcap`: the figures of a recording, as PNG and SVG.

use pa_graph_engine::limits::MAX_RECORDING_BYTES;
use std::io::{Read, Seek, SeekFrom};
use std::path::Path;

/// Draws the figures of `file` (its own `plots:` section, or the one of `plots`) into `out`
/// (default: the recording's folder), printing each file written.
pub fn plot(file: &Path, out: Option<&Path>, plots: Option<&Path>) -> Result<(), String> {
    check_recording(file)?;
    let folder = file.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let out = out.unwrap_or(folder);
    let written = pa_graph::plot::plot_recording(file, plots, out).map_err(|e| e.to_string())?;
    for f in written {
        outln!("{}", f.display());
    }
    Ok(())
}

/// Tells apart what is not a readable recording: a missing file, a folder, an empty file, a
/// file that is not MCAP, one too large, and a truncated one (with the `recover` hint).
fn check_recording(file: &Path) -> Result<(), String> {
    let name = file.display();
    let meta = std::fs::metadata(file).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => format!("error: recording {name} does not exist"),
        _ => format!("error: cannot read recording {name}: {e}"),
    })?;
    if meta.is_dir() {
        return Err(format!("error: {name} is a folder, not a recording\n  help: give its .mcap file"));
    }
    let mut f = std::fs::File::open(file).map_err(|e| format!("error: cannot read recording {name}: {e}"))?;
    let mut head = Vec::new();
    f.by_ref().take(8).read_to_end(&mut head).map_err(|e| format!("error: cannot read recording {name}: {e}"))?;
    if head.is_empty() {
        return Err(format!("error: recording {name} is empty (0 bytes)"));
    }
    if head != mcap::MAGIC {
        return Err(format!("error: {name} is not an MCAP recording (it does not start with the MCAP magic bytes)"));
    }
    if meta.len() > MAX_RECORDING_BYTES {
        return Err(format!(
            "error: recording {name} is {} bytes, more than the limit of {MAX_RECORDING_BYTES} bytes (limits::MAX_RECORDING_BYTES)",
            meta.len()
        ));
    }
    let mut tail = Vec::new();
    let ends = meta.len() >= 16
        && f.seek(SeekFrom::End(-8)).is_ok()
        && f.take(8).read_to_end(&mut tail).is_ok()
        && tail == mcap::MAGIC;
    if !ends {
        return Err(format!(
            "error: recording {name} is truncated (no MCAP footer: was the run killed, or the disk full?)\n  \
             help: `pa-graph recover {name} FIXED.mcap` rebuilds a valid recording from its complete chunks"
        ));
    }
    Ok(())
}
