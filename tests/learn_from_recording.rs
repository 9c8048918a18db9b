//! Learning from recordings through `mcap_source`: a replay of a closed-loop run's inputs
//! gives its learned signals bit for bit, and a foreign-schema recording teaches the known
//! frequency of its motion.

mod common;

use pa_graph_engine::diagram::{load_str, Override};
use pa_graph_engine::{record, Simulation};
use std::collections::BTreeMap;
use std::path::Path;

/// What the learning blocks read from the rest of wipe.yaml, and what they learn.
const INPUTS: [&str; 7] =
    ["robot.p", "robot.v", "ft.F_c", "observer.F_h", "supervisor.p_ref", "supervisor.hold", "surface.point"];
const LEARNED: [&str; 4] = ["dmp.p_d", "frequency.Omega", "force.F_d", "normal.n_c"];
const SECONDS: f64 = 40.0;

/// `text` with its `record:` section (and what follows) replaced by every tick of `signals`.
fn record_every_tick(text: &str, signals: &[&str]) -> String {
    let head = &text[..text.find("\nrecord:").expect("a record section")];
    let rows: String = signals.iter().map(|s| format!("  - {{signal: {s}, every: 1}}\n")).collect();
    format!("{head}\nrecord:\n{rows}")
}

fn run(d: pa_graph_engine::Diagram, path: &Path) -> record::Recording {
    let mut sim = Simulation::new(d);
    sim.set_duration(SECONDS);
    sim.record_to(path).unwrap();
    sim.run().unwrap_or_else(|e| panic!("{e}"));
    sim.finish().unwrap();
    record::read(path).unwrap()
}

#[test]
fn replayed_inputs_teach_the_learning_blocks_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let registry = pa_graph_blocks::registry();
    let wipe = std::fs::read_to_string(common::repo("diagrams/wipe.yaml")).unwrap();
    let all: Vec<&str> = INPUTS.iter().chain(&LEARNED).copied().collect();
    // the diagrams' folder: wipe.yaml's subsystem file (fig2.yaml) is there
    let closed =
        load_str(&record_every_tick(&wipe, &all), "wipe.yaml", &common::repo("diagrams"), &registry, &[]).unwrap();
    let original = run(closed, &dir.path().join("original.mcap"));

    let example = common::repo("diagrams/examples/learn_from_recording.yaml");
    let text = record_every_tick(&std::fs::read_to_string(&example).unwrap(), &LEARNED);
    let file = dir.path().join("original.mcap");
    let set: Vec<Override> = ["p", "v", "F_c", "F_h", "p_ref", "hold", "point"]
        .iter()
        .map(|b| Override::parse(&format!("{b}.file={}", file.display())).unwrap())
        .collect();
    let open = load_str(&text, "learn_from_recording.yaml", example.parent().unwrap(), &registry, &set).unwrap();
    let replay = run(open, &dir.path().join("replay.mcap"));

    for signal in LEARNED {
        let topic = format!("/{}", signal.replace('.', "/"));
        let (a, b) = (original.series(&topic).unwrap(), replay.series(&topic).unwrap());
        assert_eq!(a.len(), (SECONDS * 1000.0) as usize, "{topic}");
        assert_eq!(a.times_ns, b.times_ns, "{topic}");
        for (k, (x, y)) in a.values.iter().zip(&b.values).enumerate() {
            let (x, y): (Vec<u64>, Vec<u64>) =
                (x.iter().map(|v| v.to_bits()).collect(), y.iter().map(|v| v.to_bits()).collect());
            assert_eq!(x, y, "{topic} differs at tick {k}");
        }
    }
    // Something was learned: the circle's 3 s period by t = 20 s (the figure-8 follows).
    let omega = original.series("/frequency/Omega").unwrap().values[20_000][0];
    assert!((omega - std::f64::consts::TAU / 3.0).abs() < 0.05, "Omega = {omega}");
}

/// Writes a recording with other field names: `/mocap/hand` (`{"pose": {"position": {"x",
/// "y", "z"}}}`) at 200 Hz on an epoch clock, a circle of radius 5 cm with period `period`.
fn write_foreign(path: &Path, period: f64, seconds: f64) {
    let mut w = mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(path).unwrap())).unwrap();
    let schema = w.add_schema("mocap.Hand", "jsonschema", br#"{"type":"object"}"#).unwrap();
    let hand = w.add_channel(schema, "/mocap/hand", "json", &BTreeMap::new()).unwrap();
    let epoch = 1_750_000_000_000_000_000u64;
    for k in 0..(seconds * 200.0) as u64 {
        let t = k as f64 / 200.0;
        let a = std::f64::consts::TAU * t / period;
        let msg = serde_json::json!({"stamp": t, "pose": {"position": {"x": 0.5 + 0.05 * a.cos(), "y": 0.05 * a.sin(), "z": 0.3}}});
        let time = epoch + k * 5_000_000;
        let header =
            mcap::records::MessageHeader { channel_id: hand, sequence: k as u32, log_time: time, publish_time: time };
        w.write_to_known_channel(&header, msg.to_string().as_bytes()).unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn a_foreign_schema_recording_teaches_its_known_frequency() {
    let dir = tempfile::tempdir().unwrap();
    let period = 2.5;
    write_foreign(&dir.path().join("mocap.mcap"), period, 31.0);
    let text = "
name: foreign
rate: 1000
duration: 30.0
blocks:
  hand:
    kind: mcap_source
    params: {file: mocap.mcap, topic: /mocap/hand, fields: [pose.position.x, pose.position.y, pose.position.z], type: vec3, interpolation: linear}
  kappa: {kind: constant, params: {value: 0.0}}
  hold: {kind: constant, params: {value: false}}
  oscillators:
    kind: afo_bank
    inputs: {p: hand.y, kappa: kappa.y, hold: hold.y}
  frequency:
    kind: frequency_extractor
    inputs: {p: hand.y, omega: oscillators.omega, kappa: kappa.y, hold: hold.y}
record:
  - {signal: frequency.Omega, every: 100}
";
    let d =
        load_str(text, "foreign.yaml", dir.path(), &pa_graph_blocks::registry(), &[]).unwrap_or_else(|e| panic!("{e}"));
    let mut sim = Simulation::new(d);
    sim.run().unwrap_or_else(|e| panic!("{e}"));
    let omega = sim.value("frequency.Omega").unwrap()[0];
    let known = std::f64::consts::TAU / period;
    assert!((omega - known).abs() < 0.01 * known, "Omega = {omega}, the motion's {known}");
}

#[test]
fn a_run_longer_than_the_recording_is_refused_before_tick_0() {
    let dir = tempfile::tempdir().unwrap();
    let mocap = dir.path().join("mocap.mcap");
    write_foreign(&mocap, 2.5, 2.0); // samples from 0 to 1.995 s
    let diagram = dir.path().join("short.yaml");
    std::fs::write(
        &diagram,
        "name: short\nrate: 1000\nduration: 1.0\nblocks:\n  hand:\n    kind: mcap_source\n    \
         params: {file: mocap.mcap, topic: /mocap/hand, fields: [pose.position.x]}\nrecord:\n  - {signal: hand.y}\n",
    )
    .unwrap();
    let cli = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_pa-graph")).args(args).output().unwrap();
        (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let (d, out) = (diagram.to_str().unwrap(), dir.path().join("out"));
    let out = out.to_str().unwrap();
    // Within the file: runs.
    let (code, err) = cli(&["run", d, "--out", out]);
    assert_eq!(code, Some(0), "{err}");
    std::fs::remove_dir_all(out).unwrap();
    let shown = std::path::absolute(&mocap).unwrap().display().to_string();
    let named = |err: &str, needs: &str| {
        for part in ["block `hand`", &shown, "`/mocap/hand`", "from 0 s to 1.995 s", needs] {
            assert!(err.contains(part), "`{part}` not in: {err}");
        }
    };
    // Longer than the file, by --duration: refused before tick 0, no recording made.
    let (code, err) = cli(&["run", d, "--out", out, "--duration", "3"]);
    assert_eq!(code, Some(1), "{err}");
    named(&err, "needs 0 s to 2.999 s");
    assert!(err.contains("--duration 3"), "{err}");
    assert!(!Path::new(out).join("short.mcap").exists(), "a recording was started");
    // An offset past the end, by --set: `check` refuses it too.
    for mut args in [vec!["check", d], vec!["run", d, "--out", out]] {
        args.extend(["--set", "hand.offset=1.5"]);
        let (code, err) = cli(&args);
        assert_ne!(code, Some(0), "{args:?}: {err}");
        named(&err, "needs 1.5 s to 2.499 s");
        assert!(err.contains("an `offset` from 0 s to 0.996 s fits"), "{args:?}: {err}");
    }
}
