use super::*;
use pa_graph_engine::Harness;
use std::collections::BTreeMap;
use std::path::Path;

const DT: f64 = 1e-3;
/// A foreign file's clock: nanoseconds since the epoch.
const EPOCH: u64 = 1_700_000_000_000_000_000;

/// Writes `file` with a foreign-schema topic `/hand/pose` (every 5 ms from EPOCH + 2 ms:
/// position x = k, y = 2k, z = -k, grip = k odd) and a contract topic `/a/y` (every 1 ms
/// from EPOCH, value = k / 10).
fn write_file(file: &Path) {
    let mut w = mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(file).unwrap())).unwrap();
    let pose = w.add_schema("hand.Pose", "jsonschema", b"{}").unwrap();
    let pose = w.add_channel(pose, "/hand/pose", "json", &BTreeMap::new()).unwrap();
    let value = w.add_schema("pa_graph.f64", "jsonschema", b"{}").unwrap();
    let value = w.add_channel(value, "/a/y", "json", &BTreeMap::new()).unwrap();
    for k in 0..40u64 {
        let t = EPOCH + k * 1_000_000;
        let msg = format!(r#"{{"value":{:?}}}"#, k as f64 / 10.0);
        let header =
            mcap::records::MessageHeader { channel_id: value, sequence: k as u32, log_time: t, publish_time: t };
        w.write_to_known_channel(&header, msg.as_bytes()).unwrap();
        if k % 5 == 2 {
            let j = (k / 5) as f64;
            let msg =
                format!(r#"{{"position":{{"x":{j:?},"y":{:?},"z":{:?}}},"grip":{}}}"#, 2.0 * j, -j, k / 5 % 2 == 1);
            let header =
                mcap::records::MessageHeader { channel_id: pose, sequence: k as u32, log_time: t, publish_time: t };
            w.write_to_known_channel(&header, msg.as_bytes()).unwrap();
        }
    }
    w.finish().unwrap();
}

fn fixture() -> (tempfile::TempDir, BuildCtx) {
    let dir = tempfile::tempdir().unwrap();
    write_file(&dir.path().join("demo.mcap"));
    let ctx = BuildCtx::new(DT, dir.path().to_path_buf());
    (dir, ctx)
}

fn params(yaml: &str) -> McapSourceParams {
    serde_yaml::from_str(yaml).unwrap()
}

fn build(ctx: &BuildCtx, yaml: &str) -> Result<McapSource, ParamError> {
    McapSource::build(params(yaml), ctx)
}

#[test]
fn reads_a_foreign_schema_by_field_paths_relative_to_the_first_message() {
    let (_dir, ctx) = fixture();
    let src =
        build(&ctx, "{file: demo.mcap, topic: /hand/pose, fields: [position.x, position.y, position.z], type: vec3}")
            .unwrap();
    assert_eq!(src.track().first(), 2_000_000, "times count from the file's first message (of any topic)");
    let mut h = Harness::new(src, DT);
    h.run(7); // t = 6 ms: hold the sample of 2 ms
    assert_eq!(h.get("y"), [0.0, 0.0, -0.0]);
    h.run(1); // t = 7 ms: the second sample
    assert_eq!(h.get("y"), [1.0, 2.0, -1.0]);
    let mut h = Harness::new(
        build(&ctx, "{file: demo.mcap, topic: /hand/pose, fields: [position.x], interpolation: linear, offset: 0.002}")
            .unwrap(),
        DT,
    );
    h.run(3); // t = 2 ms: file time 4 ms, 2/5 of the way from 0 to 1
    assert_eq!(h.f64("y"), 0.4);
    let mut h = Harness::new(
        build(&ctx, "{file: demo.mcap, topic: /hand/pose, fields: [grip], type: bool, offset: 0.007}").unwrap(),
        DT,
    );
    h.output();
    assert!(h.bool("y"));
}

#[test]
fn the_contract_topic_replays_every_value_exactly_and_loops() {
    let (_dir, ctx) = fixture();
    let mut h = Harness::new(build(&ctx, "{file: demo.mcap, topic: /a/y, interpolation: linear}").unwrap(), DT);
    for k in 0..40 {
        h.output();
        assert_eq!(h.f64("y").to_bits(), (k as f64 / 10.0).to_bits(), "tick {k}");
        h.tick();
    }
    h.output();
    assert!(h.f64("y").is_nan(), "after the last sample: NaN, so the run stops");
    let mut h = Harness::new(build(&ctx, "{file: demo.mcap, topic: /a/y, loop: true}").unwrap(), DT);
    h.run(41); // period 40 ms: t = 40 ms is the first sample again
    assert_eq!(h.f64("y"), 0.0);
    h.run(5);
    assert_eq!(h.f64("y"), 0.5);
}

#[test]
fn bad_files_topics_and_fields_fail_clearly() {
    let (dir, ctx) = fixture();
    let e = build(&ctx, "{file: demo.mcap, topic: /hand/pos}").err().unwrap();
    assert_eq!(e.param.as_deref(), Some("topic"));
    assert!(e.message.contains("did you mean `/hand/pose`?") && e.message.contains("/a/y"), "{e}");
    let e = build(&ctx, "{file: demo.mcap, topic: /hand/pose, fields: [position.x, position.y], type: vec3}")
        .err()
        .unwrap();
    assert_eq!(e.param.as_deref(), Some("fields"));
    assert!(e.message.contains("give 2 number(s)") && e.message.contains("vec3"), "{e}");
    let e = build(&ctx, "{file: demo.mcap, topic: /hand/pose, fields: [position.w]}").err().unwrap();
    assert!(e.message.contains("no field `w`") && e.message.contains("x, y, z"), "{e}");
    let e = build(&ctx, "{file: nothere.mcap, topic: /a/y}").err().unwrap();
    assert_eq!(e.param.as_deref(), Some("file"));
    assert!(e.message.contains(&dir.path().join("nothere.mcap").display().to_string()), "{e}");
    let e = build(&ctx, "{file: demo.mcap, topic: /a/y, interpolation: cubic}").err().unwrap();
    assert_eq!(e.param.as_deref(), Some("interpolation"));
    let e = build(&ctx, "{topic: /a/y}").err().unwrap();
    assert_eq!(e.param.as_deref(), Some("file"));
}

#[test]
fn a_run_outside_the_topics_times_is_refused_before_tick_0_with_the_times() {
    let (dir, ctx) = fixture();
    let file = dir.path().join("demo.mcap").display().to_string();
    // `/a/y`: 0 to 39 ms. Ticks up to 39 ms fit, 40 ms do not.
    let src = build(&ctx, "{file: demo.mcap, topic: /a/y}").unwrap();
    assert_eq!(src.check_times(0.039), Ok(()));
    let e = src.check_times(0.040).unwrap_err();
    for part in [&file, "`/a/y`", "from 0 s to 0.039 s", "needs 0 s to 0.04 s", "shorten the run", "loop: true"] {
        assert!(e.contains(part), "`{part}` not in: {e}");
    }
    // `/hand/pose` starts 2 ms after the file's first message: t = 0 is before it.
    let src = build(&ctx, "{file: demo.mcap, topic: /hand/pose, fields: [position.x]}").unwrap();
    let e = src.check_times(0.010).unwrap_err();
    assert!(e.contains("from 0.002 s to 0.037 s") && e.contains("needs 0 s to 0.01 s"), "{e}");
    assert!(e.contains("an `offset` from 0.002 s to 0.027 s fits"), "{e}");
    let fits = build(&ctx, "{file: demo.mcap, topic: /hand/pose, fields: [position.x], offset: 0.027}").unwrap();
    assert_eq!(fits.check_times(0.010), Ok(()));
    // An offset past the end.
    let late = build(&ctx, "{file: demo.mcap, topic: /a/y, offset: 0.05}").unwrap();
    let e = late.check_times(0.0).unwrap_err();
    assert!(e.contains("needs 0.05 s to 0.05 s") && e.contains("offset 0.05 s"), "{e}");
    // Looped: any time.
    let looped = build(&ctx, "{file: demo.mcap, topic: /a/y, loop: true, offset: 0.05}").unwrap();
    assert_eq!(looped.check_times(100.0), Ok(()));
}
