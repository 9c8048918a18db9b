//! Subsystems: `diagrams/wipe.yaml` and `rotating_surface.yaml` use the paper's Fig. 2 as one
//! `kind: subsystem` block (diagrams/fig2.yaml). Each records, channel by channel and message
//! by message, exactly what its flat copy from before the change (tests/fixtures/flat/) records
//! on the same code; subsystem errors are located in the inner file and at the outer use.

mod common;

use pa_graph_engine::diagram::{load_file, load_str, ErrorKind, Override};
use pa_graph_engine::Simulation;
use std::collections::BTreeMap;
use std::path::Path;

/// Every channel's messages: topic -> [(log time, payload)].
type Messages = BTreeMap<String, Vec<(u64, Vec<u8>)>>;

fn messages(file: &Path) -> Messages {
    let bytes = std::fs::read(file).unwrap();
    let mut out = Messages::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        out.entry(m.channel.topic.clone()).or_default().push((m.log_time, m.data.into_owned()));
    }
    out
}

fn record(d: pa_graph_engine::Diagram, out: &Path) -> Messages {
    std::fs::create_dir_all(out).unwrap();
    let path = out.join(format!("{}.mcap", d.name));
    let mut sim = Simulation::new(d);
    sim.record_to(&path).unwrap();
    sim.run().unwrap();
    sim.finish().unwrap();
    messages(&path)
}

fn same_as_flat(name: &str) {
    let dir = tempfile::tempdir().unwrap();
    let short = record(common::load(&format!("diagrams/{name}.yaml"), &[]), &dir.path().join("short"));
    let flat_file = common::repo(&format!("tests/fixtures/flat/{name}.yaml"));
    let text = std::fs::read_to_string(&flat_file).unwrap();
    // resolved against diagrams/, as the original was (the URDF path is relative)
    let flat =
        load_str(&text, &flat_file.display().to_string(), &common::repo("diagrams"), &pa_graph_blocks::registry(), &[])
            .unwrap();
    let flat = record(flat, &dir.path().join("flat"));
    assert_eq!(short.keys().collect::<Vec<_>>(), flat.keys().collect::<Vec<_>>(), "{name}: the same topics");
    assert!(short.contains_key("/robot/p") && short.contains_key("/kappa/kappa"), "{name}: topics keep their names");
    for (topic, msgs) in &short {
        assert!(msgs.len() > 100, "{name}: {topic} has {} messages", msgs.len());
        assert!(*msgs == flat[topic], "{name}: {topic} differs from the flat diagram's");
    }
}

#[test]
fn wipe_records_what_its_flat_copy_records() {
    same_as_flat("wipe");
}

#[test]
fn rotating_surface_records_what_its_flat_copy_records() {
    same_as_flat("rotating_surface");
}

#[test]
fn overrides_reach_inner_blocks_and_subsystem_params() {
    let o = |s: &str| Override::parse(s).unwrap();
    let reg = pa_graph_blocks::registry();
    let file = common::repo("diagrams/wipe.yaml");
    let d = load_file(&file, &reg, &[o("dmp.h=100"), o("robot.joint_damping=0.4")]).unwrap();
    assert_eq!(d.block_index("dmp").map(|i| d.blocks[i].kind.as_str()), Some("periodic_dmp"));
    // a parameter error in an inner block through --set names the command line
    let e = load_file(&file, &reg, &[o("dmp.h=-1")]).err().expect("an error");
    assert!(e.file.contains("--set dmp.h=-1"), "{e}");
    // the subsystem's own parameter, passed through to dmp.h and force.h
    let e = load_file(&file, &reg, &[o("fig2.h=-1")]).err().expect("an error");
    assert_eq!(e.kind, ErrorKind::BadParam, "{e}");
    assert!(e.file.ends_with("fig2.yaml"), "located in the inner file: {e}");
    assert!(e.related.iter().any(|(f, _, n)| f.ends_with("wipe.yaml") && n.contains("used as a subsystem")), "{e}");
    let e = load_file(&file, &reg, &[o("fig2.hh=1")]).err().expect("an error");
    assert!(e.to_string().contains("has no parameter `hh`") && e.to_string().contains("did you mean `h`"), "{e}");
}

/// A subsystem file and a diagram using it, in a temporary folder.
fn pair(inner: &str, outer: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("inner.yaml"), inner).unwrap();
    std::fs::write(dir.path().join("outer.yaml"), outer).unwrap();
    let p = dir.path().join("outer.yaml");
    (dir, p)
}

const INNER: &str = "name: inner\ninputs:\n  u: \"the input\"\noutputs:\n  y: g2.y\nparams:\n  k: [g1.k]\nblocks:\n  g1:\n    kind: gain\n    inputs: {u: in.u}\n  g2:\n    kind: gain\n    params: {k: 3}\n    inputs: {u: g1.y}\n";

#[test]
fn subsystems_nest_with_prefixes_and_pass_values() {
    let outer = "name: outer\nrate: 10\nduration: 1\nblocks:\n  src:\n    kind: constant\n    params: {value: 2.0}\n  a:\n    kind: subsystem\n    file: inner.yaml\n    prefix: a_\n    params: {k: 5}\n    inputs: {u: src.y}\n  b:\n    kind: subsystem\n    file: inner.yaml\n    prefix: b_\n    inputs: {u: a.y}\nrecord: [b.y]\n";
    let (dir, p) = pair(INNER, outer);
    // a third level: a diagram using `outer`'s pattern as a subsystem is the same code path
    let d = load_file(&p, &pa_graph_blocks::registry(), &[]).unwrap();
    let names: Vec<&str> = d.blocks.iter().map(|b| b.name.as_str()).collect();
    assert_eq!(names, ["src", "a_g1", "a_g2", "b_g1", "b_g2"]);
    let mut sim = Simulation::new(d);
    sim.run_ticks(1).unwrap();
    // 2 * 5 * 3 = 30, then * 1 * 3 = 90
    assert_eq!(sim.value("b_g2.y").unwrap(), &[90.0]);
    assert_eq!(sim.diagram().record.len(), 1);
    // nested: the outer file used as a subsystem of a third one
    let outer2 = "name: outer2\ninputs:\n  u: \"x\"\noutputs:\n  y: s.y\nblocks:\n  s:\n    kind: subsystem\n    file: inner.yaml\n    inputs: {u: in.u}\n";
    std::fs::write(dir.path().join("outer2.yaml"), outer2).unwrap();
    let top = "name: top\nrate: 10\nduration: 1\nblocks:\n  src:\n    kind: constant\n    params: {value: 1.0}\n  t:\n    kind: subsystem\n    file: outer2.yaml\n    inputs: {u: src.y}\n  out:\n    kind: gain\n    inputs: {u: t.y}\n";
    std::fs::write(dir.path().join("top.yaml"), top).unwrap();
    let d = load_file(&dir.path().join("top.yaml"), &pa_graph_blocks::registry(), &[]).unwrap();
    let mut sim = Simulation::new(d);
    sim.run_ticks(1).unwrap();
    assert_eq!(sim.value("out.y").unwrap(), &[3.0]);
}

#[test]
fn errors_name_the_inner_file_and_the_outer_use() {
    let outer = "name: outer\nrate: 10\nduration: 1\nblocks:\n  src:\n    kind: step\n  s:\n    kind: subsystem\n    file: inner.yaml\n    inputs: {u: src.y}\n  h:\n    kind: gain\n    inputs: {u: s.z}\n";
    let bad_inner = INNER.replace("inputs: {u: g1.y}", "inputs: {u: g1.yy}");
    let (_dir, p) = pair(&bad_inner, outer);
    let e = load_file(&p, &pa_graph_blocks::registry(), &[]).err().expect("an error");
    let all: Vec<_> =
        e.all().map(|e| (e.kind, e.file.rsplit('/').next().unwrap().to_string(), e.pos.map(|p| p.line))).collect();
    // the outer reference to a missing output is found first (before the inner build)
    assert_eq!(all, [(ErrorKind::UnknownPort, "outer.yaml".to_string(), Some(13))], "{e}");
    assert!(
        e.to_string().contains("subsystem `s` has no output `z`") && e.to_string().contains("did you mean `y`"),
        "{e}"
    );
    let (_dir, p) = pair(&bad_inner, &outer.replace("s.z", "s.y"));
    let e = load_file(&p, &pa_graph_blocks::registry(), &[]).err().expect("an error");
    assert_eq!((e.kind, e.pos.map(|p| p.line)), (ErrorKind::UnknownPort, Some(15)), "{e}");
    assert!(e.file.ends_with("inner.yaml"), "{e}");
    assert_eq!(e.related.len(), 1, "{e}");
    assert!(e.related[0].0.ends_with("outer.yaml") && e.related[0].1.line == 7, "{e}");
    let (_dir, p) = pair(INNER, &outer.replace("s.z", "s.y").replace("    inputs: {u: src.y}\n  h:", "  h:"));
    let e = load_file(&p, &pa_graph_blocks::registry(), &[]).err().expect("an error");
    assert_eq!((e.kind, e.port.as_deref()), (ErrorKind::Unconnected, Some("u")), "{e}");
}
