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
