//! Foxglove 3D output of wipe.yaml: link transforms that put the tool tip where the simulator
//! says it is, messages that follow Foxglove's published schemas (docs/foxglove/schemas/,
//! copied from github.com/foxglove/schemas), the URDF attached and published, the layout valid.

mod common;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion, Vector3};
use pa_graph_engine::record;
use serde_json::Value;
use std::collections::BTreeMap;
use std::process::Command;

fn schema(name: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(common::repo(&format!("docs/foxglove/schemas/{name}.json"))).unwrap())
        .unwrap()
}

/// `v` against JSON schema `s` as Foxglove's schemas use it (types, properties, items, oneOf
/// consts, integer bounds): every declared property present, no undeclared one.
fn validate(v: &Value, s: &Value, at: &str) -> Result<(), String> {
    if let Some(options) = s.get("oneOf").and_then(Value::as_array) {
        return match options.iter().any(|o| o.get("const") == Some(v)) {
            true => Ok(()),
            false => Err(format!("{at}: {v} is none of the allowed constants")),
        };
    }
    let ty = s["type"].as_str().unwrap_or("");
    let fits = match ty {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "number" => v.is_number(),
        "integer" => v.is_u64() || v.is_i64(),
        "string" => v.is_string(),
        "boolean" => v.is_boolean(),
        _ => return Err(format!("{at}: schema type {ty:?} not handled")),
    };
    if !fits {
        return Err(format!("{at}: {v} is not a(n) {ty}"));
    }
    if let (Some(min), Some(x)) = (s.get("minimum").and_then(Value::as_f64), v.as_f64()) {
        if x < min {
            return Err(format!("{at}: {x} < minimum {min}"));
        }
    }
    if let (Some(max), Some(x)) = (s.get("maximum").and_then(Value::as_f64), v.as_f64()) {
        if x > max {
            return Err(format!("{at}: {x} > maximum {max}"));
        }
    }
    if let Some(props) = s.get("properties").and_then(Value::as_object) {
        let obj = v.as_object().unwrap();
        for (k, sub) in props {
            let field = obj.get(k).ok_or_else(|| format!("{at}: field `{k}` missing"))?;
            validate(field, sub, &format!("{at}.{k}"))?;
        }
        if let Some(extra) = obj.keys().find(|k| !props.contains_key(*k)) {
            return Err(format!("{at}: field `{extra}` is not in the schema"));
        }
    }
    if let (Some(items), Some(arr)) = (s.get("items"), v.as_array()) {
        for (i, x) in arr.iter().enumerate() {
            validate(x, items, &format!("{at}[{i}]"))?;
        }
    }
    Ok(())
}

fn pose_of(tf: &Value) -> Isometry3<f64> {
    let (t, r) = (&tf["translation"], &tf["rotation"]);
    let f = |v: &Value, k: &str| v[k].as_f64().unwrap();
    Isometry3::from_parts(
        Translation3::new(f(t, "x"), f(t, "y"), f(t, "z")),
        UnitQuaternion::from_quaternion(Quaternion::new(f(r, "w"), f(r, "x"), f(r, "y"), f(r, "z"))),
    )
}

#[test]
fn the_3d_scene_follows_the_arm_and_foxglove_s_schemas() {
    let dir = tempfile::tempdir().unwrap();
    let wipe = common::repo("diagrams/wipe.yaml");
    let out = Command::new(env!("CARGO_BIN_EXE_pa-graph"))
        .args(["run", wipe.to_str().unwrap(), "--duration", "12", "--out", dir.path().to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    // 3: the run ended, a check of the diagram failed (12 s do not take over)
    assert!(matches!(out.status.code(), Some(0 | 3)), "{}", String::from_utf8_lossy(&out.stderr));
    let path = dir.path().join("wipe.mcap");
    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::read::Summary::read(&bytes).unwrap().unwrap();
    let schemas: BTreeMap<String, (String, Vec<u8>)> = summary
        .channels
        .values()
        .filter_map(|c| c.schema.as_ref().map(|s| (c.topic.clone(), (s.name.clone(), s.data.to_vec()))))
        .collect();
    let (tf_schema, scene_schema) = (schema("FrameTransform"), schema("SceneUpdate"));
    assert_eq!(schemas["/tf"].0, "foxglove.FrameTransform");
    assert_eq!(
        serde_json::from_slice::<Value>(&schemas["/tf"].1).unwrap(),
        tf_schema,
        "the published schema, unchanged"
    );
    assert_eq!(schemas["/scene"].0, "foxglove.SceneUpdate");
    assert_eq!(serde_json::from_slice::<Value>(&schemas["/scene"].1).unwrap(), scene_schema);
    assert!(summary
        .attachment_indexes
        .iter()
        .any(|a| a.name == "kuka_lwr4plus.urdf" && a.media_type == "application/xml"));

    let rec = record::read(&path).unwrap();
    let p = rec.series("/robot/p").unwrap();
    let p_at: BTreeMap<u64, &Vec<f64>> = p.times_ns.iter().copied().zip(&p.values).collect();
    let force = rec.series("/ft/F_c").unwrap();
    let f_at: BTreeMap<u64, &Vec<f64>> = force.times_ns.iter().copied().zip(&force.values).collect();
    let mut frames: BTreeMap<u64, Vec<Value>> = BTreeMap::new();
    let (mut scenes, mut descriptions, mut pushed) = (0, 0, 0);
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        match m.channel.topic.as_str() {
            "/tf" => {
                validate(&v, &tf_schema, "/tf").unwrap();
                frames.entry(m.log_time).or_default().push(v);
            }
            "/scene" => {
                validate(&v, &scene_schema, "/scene").unwrap();
                scenes += 1;
                let arrow = &v["entities"][1]["arrows"][0];
                let len = arrow["shaft_length"].as_f64().unwrap();
                let f = f_at[&m.log_time];
                assert!((len - 0.01 * Vector3::new(f[0], f[1], f[2]).norm()).abs() < 1e-12);
                pushed += usize::from(len > 0.05); // more than 5 N: in contact
            }
            "/robot_description" => {
                descriptions += 1;
                assert!(v["data"].as_str().unwrap().contains("<robot name=\"kuka_lwr4plus\">"));
            }
            _ => {}
        }
    }
    assert_eq!(descriptions, 1);
    assert_eq!(frames.len(), 12 * 1000 / 20, "one 3D frame per 20 ticks");
    assert_eq!(scenes, frames.len());
    assert!(pushed > 100, "the tool is in contact for most of the run: {pushed}");
    let mut worst: f64 = 0.0;
    for (t, tfs) in &frames {
        assert_eq!(tfs.len(), 10, "the URDF's 7 revolute and 3 fixed joints");
        let by_child: BTreeMap<&str, &Value> =
            tfs.iter().map(|tf| (tf["child_frame_id"].as_str().unwrap(), tf)).collect();
        let (mut at, mut pose) = ("tool_tip", Isometry3::identity());
        while at != "base_link" {
            let tf = by_child[at];
            pose = pose_of(tf) * pose;
            at = tf["parent_frame_id"].as_str().unwrap();
        }
        let p = p_at[t];
        worst = worst.max((pose.translation.vector - Vector3::new(p[0], p[1], p[2])).norm());
    }
    assert!(worst < 1e-9, "tool tip from /tf is {worst} m from /robot/p");

    let layout: Value =
        serde_json::from_str(&std::fs::read_to_string(common::repo("docs/foxglove/wipe-layout.json")).unwrap())
            .unwrap();
    let panels = layout["configById"].as_object().unwrap();
    assert_eq!(panels["3D!arm"]["layers"]["arm"]["topic"], "/robot_description");
    for (id, panel) in panels.iter().filter(|(id, _)| id.starts_with("Plot!")) {
        for path in panel["paths"].as_array().unwrap() {
            let topic = path["value"].as_str().unwrap().split(".value").next().unwrap();
            assert!(rec.series(topic).is_some(), "{id} plots {topic}, which wipe.yaml does not record");
        }
    }
}
