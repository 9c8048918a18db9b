//! The tick allocates nothing on the heap after start-up, recording on or off:
//! a counting global allocator counts the allocations made on the tick thread.

mod common;

use pa_graph_engine::Simulation;

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations_in;

/// Allocations on this thread during `n` ticks after `warmup` ticks.
fn allocations_per_run(rel: &str, record: bool, warmup: u64, n: u64) -> u64 {
    let dir = tempfile::tempdir().unwrap();
    let d = common::load(rel, &[]);
    let path = dir.path().join(format!("{}.mcap", d.name));
    let mut sim = Simulation::new(d);
    if record {
        sim.record_to(&path).unwrap();
    }
    sim.run_ticks(warmup).unwrap();
    let (result, count) = allocations_in(|| sim.run_ticks(n));
    result.unwrap();
    sim.finish().unwrap();
    count
}

#[test]
fn the_counter_sees_allocations() {
    let (v, count) = allocations_in(|| std::hint::black_box(Vec::<u64>::with_capacity(10)));
    drop(v);
    assert!(count >= 1);
}

#[test]
fn examples_tick_without_allocating() {
    for rel in [
        "diagrams/examples/filtered_sine.yaml",
        "diagrams/examples/pi_loop.yaml",
        "diagrams/examples/learn_from_signal.yaml",
        "diagrams/examples/hold_contact.yaml",
    ] {
        for record in [false, true] {
            assert_eq!(allocations_per_run(rel, record, 10, 3000), 0, "{rel}, recording {record}");
        }
    }
}

#[test]
fn the_experiments_tick_without_allocating() {
    // Every block of the paper's Fig. 2, from the start (approach and the first contact).
    for rel in ["diagrams/wipe.yaml", "diagrams/rotating_surface.yaml"] {
        assert_eq!(allocations_per_run(rel, true, 10, 5000), 0, "{rel}");
    }
}

#[test]
fn the_whole_of_experiment_1_ticks_without_allocating() {
    // Every phase of the script: the first demonstration, the takeover, the grab (where
    // `reseeded_frequency`'s estimators take over), the pause, the rotation and the resume.
    assert_eq!(allocations_per_run("diagrams/wipe.yaml", true, 10, 124_900), 0);
}

#[test]
fn declared_metrics_tick_without_allocating() {
    // Every reducer and function, gates and windows, on a recorded run.
    let text = r#"
name: metered
rate: 1000
duration: 10
blocks:
  s: {kind: sine, params: {amplitude: 2.0, omega: 3.0, type: vec3}}
  k: {kind: step, params: {at: 0.5}}
record: [s]
metrics:
  a: {rms: "norm(s.y - 1) + abs(s.y[0])", when: "k.y > 0.5 && !(s.y[1] > 1.5) || t < 0.1"}
  b: {mean: "dot(s.y, s.y * 2) / 3", after: 0.2, before: 5}
  c: {max: "angle_deg(s.y, s.y + 1)"}
  d: {min: "sqrt(abs(s.y[2])) - min(s.y[0], max(s.y[1], 0))"}
  e: {final: t}
  f: {first_time: "s.y[0] > 1.9", occurrence: 2}
  g: {time_between: {from: "k.y > 0.5", to: "s.y[1] < -1"}}
  h: {count: "s.y[0] > 1"}
  i: {duration: "s.y[0] >= 0 || s.y[0] != s.y[0]"}
checks:
  - {metric: a, max: 10}
"#;
    let d = pa_graph_engine::diagram::load_str(
        text,
        "metered.yaml",
        std::path::Path::new("."),
        &pa_graph_blocks::registry(),
        &[],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let dir = tempfile::tempdir().unwrap();
    let mut sim = Simulation::new(d);
    sim.record_to(&dir.path().join("metered.mcap")).unwrap();
    sim.run_ticks(10).unwrap();
    let (result, count) = allocations_in(|| sim.run_ticks(5000));
    result.unwrap();
    sim.finish().unwrap();
    assert_eq!(count, 0);
    assert!(sim.metrics().iter().all(|m| m.value.is_some()), "{:?}", sim.metrics());
}
