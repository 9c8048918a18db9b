//! Foxglove 3D output: the arm, the surface and the F/T force in Foxglove's 3D panel.
//!
//! A diagram asks for it with a top-level section
//! ```yaml
//! foxglove:
//!   every: 20          # ticks per 3D frame (50 Hz at 1 kHz); a multiple of the inputs' record `every`
//!   robot: robot       # the `robot` block: its URDF and its joint angles `q`
//!   surface: surface   # optional: a block with `normal` and `point` outputs, drawn as a plate
//!   force: ft.F_c      # optional: a vec3 force (N) drawn as an arrow at the tool tip
//! ```
//! The signals it reads are added to the recording (at `every`) if the diagram does not
//! record them already; the messages are made by a [`scene::Scene`] on the recorder's writer
//! thread, never on the tick. The URDF is attached to the file (`<name>.urdf`) and published
//! once on `/robot_description`. `docs/foxglove/wipe-layout.json` is a layout for it.

pub mod kinematics;
pub mod scene;

use pa_graph_blocks::plant::urdf_source;
use pa_graph_engine::diagram::Probe;
use pa_graph_engine::input_files::InputFiles;
use pa_graph_engine::record::{Attachment, Extras};
use pa_graph_engine::{BuildCtx, Diagram};
use scene::{Scene, Topics};
use serde_yaml::Value;
use std::path::Path;

/// Reads the diagram's `foxglove:` section (in `text`, the diagram as loaded) and, if there is
/// one, adds the 3D scene to `extras` and the signals it needs to `d`'s recording. Errors name
/// the section's key.
pub fn add(text: &str, d: &mut Diagram, folder: &Path, extras: &mut Extras) -> Result<(), String> {
    let top: Value = serde_yaml::from_str(text).map_err(|e| format!("error: {}: {e}", d.file))?;
    let Some(section) = top.get("foxglove") else {
        return Ok(());
    };
    let file = d.file.clone();
    let bad = |key: &str, why: String| format!("error: {file}: foxglove.{key}: {why}");
    let every = match section.get("every") {
        None => 20,
        Some(v) => v
            .as_u64()
            .filter(|&n| n >= 1)
            .ok_or_else(|| bad("every", format!("must be a whole number >= 1, got {v:?}")))?,
    };
    let name = |key: &str| section.get(key).and_then(Value::as_str).map(str::to_string);
    let robot = name("robot").ok_or_else(|| bad("robot", "names the `robot` block (required)".into()))?;
    let ri = d.block_index(&robot).ok_or_else(|| bad("robot", format!("no block `{robot}`")))?;
    if d.blocks[ri].kind != "robot" {
        return Err(bad("robot", format!("block `{robot}` is a `{}`, not a `robot`", d.blocks[ri].kind)));
    }
    let params = &d.blocks[ri].params;
    let text_param = |k: &str| params[k].as_str().unwrap_or_default().to_string();
    let (base, tip) = (text_param("base_link"), text_param("tip_link"));
    // the bytes the robot block read (a rerun's recorded URDF), not the file as it is now
    let ctx = BuildCtx {
        files: InputFiles::replaying(&d.input_files),
        ..BuildCtx::new(1.0 / d.rate_hz, folder.to_path_buf())
    };
    let urdf = urdf_source::load(&text_param("urdf"), &ctx).map_err(|e| bad("robot", e))?;
    let joints = kinematics::joints(&urdf.text, &base, &tip).map_err(|e| bad("robot", e))?;

    let q = record(d, &format!("{robot}.q"), every).map_err(|e| bad("robot", e))?;
    let surface = match name("surface") {
        Some(s) => Some((
            record(d, &format!("{s}.normal"), every).map_err(|e| bad("surface", e))?,
            record(d, &format!("{s}.point"), every).map_err(|e| bad("surface", e))?,
        )),
        None => None,
    };
    let force = match name("force") {
        Some(f) => Some(record(d, &f, every).map_err(|e| bad("force", e))?),
        None => None,
    };
    let urdf_name = urdf.source.rsplit(['/', ':']).next().unwrap_or("robot").trim_end_matches(".urdf");
    extras.attachments.push(Attachment {
        name: format!("{urdf_name}.urdf"),
        media_type: "application/xml".into(),
        data: urdf.text.clone().into_bytes(),
    });
    let topics = Topics { q, surface, force };
    extras.publishers.push(Box::new(Scene { every, joints, urdf: urdf.text, base, tip, topics }));
    Ok(())
}

/// Makes sure output `signal` (`block.port`) is recorded on every `every`-th tick; its topic.
fn record(d: &mut Diagram, signal: &str, every: u64) -> Result<String, String> {
    let (b, p) = signal.split_once('.').ok_or_else(|| format!("`{signal}` is not `block.port`"))?;
    let block = d.block_index(b).ok_or_else(|| format!("no block `{b}`"))?;
    let port = d.blocks[block].outputs.iter().position(|o| o.name == p).ok_or_else(|| {
        let names: Vec<&str> = d.blocks[block].outputs.iter().map(|o| o.name.as_str()).collect();
        format!("block `{b}` has no output `{p}` (outputs: {})", names.join(", "))
    })?;
    match d.record.iter().find(|r| r.block == block && r.port == port) {
        Some(r) if !every.is_multiple_of(r.every) => {
            return Err(format!(
                "`{signal}` is recorded every {} ticks; `every: {every}` must be a multiple of it",
                r.every
            ))
        }
        Some(_) => {}
        None => d.record.push(Probe { block, port, every }),
    }
    Ok(format!("/{b}/{p}"))
}
