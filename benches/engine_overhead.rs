//! `engine_overhead`: a diagram of 100 small arithmetic blocks (33 units of
//! sum -> gain -> delay, each sum fed by the previous unit and by its own
//! delay, plus a source) for 10 000 ticks, against the same arithmetic
//! written by hand in one function. The ratio of the two is the engine's
//! overhead per tick. A third run calls the blocks' own pure cores
//! (`signed_sum`, `gain`, `UnitDelay`) by hand in the same order: the ratio
//! of the diagram to it is the cost of the engine's wiring and dispatch alone.
//!
//! The diagram runs three ways: `run` (the chain is fused whole into native
//! code and, unrecorded, stores its signals on the last tick only), `step`
//! one tick at a time (every signal stored each tick, as when recording or
//! when other blocks read them), and `Simulation::interpreted` (every block
//! called through its trait: the engine before the compiled schedule).
//!
//! Measured as CPU time of the benchmark's thread (as issue #10 asks: on a shared machine
//! wall time also counts the time other processes hold the core).

#[path = "common/cpu_time.rs"]
mod cpu_time;

use cpu_time::ThreadCpu;
use criterion::{criterion_group, criterion_main, Criterion};
use pa_graph_engine::diagram::load_str;
use pa_graph_engine::{Diagram, Simulation};
use std::hint::black_box;
use std::path::Path;

const UNITS: usize = 33;
const TICKS: u64 = 10_000;
const GAIN: f64 = 0.5;

/// The diagram: `src` then UNITS x (sum, gain, delay) = 100 blocks.
fn diagram_yaml() -> String {
    let mut s = format!(
        "name: chain\nrate: 1000\nduration: {}\nblocks:\n  src:\n    kind: constant\n    params: {{value: 1.0}}\n",
        TICKS as f64 / 1000.0
    );
    let mut prev = "src.y".to_string();
    for i in 0..UNITS {
        s +=
            &format!("  s{i}:\n    kind: sum\n    params: {{signs: \"++\"}}\n    inputs: {{u0: {prev}, u1: d{i}.y}}\n");
        s += &format!("  g{i}:\n    kind: gain\n    params: {{k: {GAIN}}}\n    inputs: {{u: s{i}.y}}\n");
        s += &format!("  d{i}:\n    kind: delay\n    inputs: {{u: g{i}.y}}\n");
        prev = format!("g{i}.y");
    }
    s
}

fn diagram() -> Diagram {
    let d = load_str(&diagram_yaml(), "chain.yaml", Path::new("."), &pa_graph_blocks::registry(), &[])
        .expect("valid chain");
    assert_eq!(d.blocks.len(), 3 * UNITS + 1);
    d
}

fn engine() -> Simulation {
    let sim = Simulation::new(diagram());
    assert_eq!(sim.fused_blocks(), 3 * UNITS + 1, "the chain is fused whole");
    sim
}

fn interpreted() -> Simulation {
    Simulation::interpreted(diagram())
}

/// The same arithmetic by hand: returns the last unit's output.
fn by_hand(ticks: u64, src: f64) -> f64 {
    let mut delay = [0.0f64; UNITS];
    let mut out = 0.0;
    for _ in 0..ticks {
        let mut x = src;
        for d in delay.iter_mut() {
            let g = GAIN * (x + *d);
            *d = g;
            x = g;
        }
        out = x;
    }
    out
}

/// The same chain through the blocks' pure cores, called by hand.
fn by_cores(ticks: u64, src: f64) -> f64 {
    use pa_graph_blocks::math::{delay::UnitDelay, gain::gain, sum::signed_sum};
    let signs = [1.0, 1.0];
    let k = [GAIN];
    let mut delays: Vec<UnitDelay> = (0..UNITS).map(|_| UnitDelay { x: vec![0.0] }).collect();
    let (mut s, mut g, mut d) = ([0.0], [0.0], [0.0]);
    for _ in 0..ticks {
        let mut x = [src];
        for delay in delays.iter_mut() {
            delay.output(&mut d);
            signed_sum(&signs, [&x[..], &d[..]].into_iter(), &mut s);
            gain(&k, &s, &mut g);
            delay.update(&g);
            x = g;
        }
    }
    g[0]
}

fn bench(c: &mut Criterion<ThreadCpu>) {
    // Both compute the same thing: check it once.
    let last_g = format!("g{}.y", UNITS - 1);
    let mut sim = engine();
    sim.run().unwrap();
    let last = sim.value(&last_g).unwrap()[0];
    assert_eq!(last, by_hand(TICKS, 1.0), "engine and hand-written chain agree");
    assert_eq!(last, by_cores(TICKS, 1.0), "engine and hand-called cores agree");
    let mut slow = interpreted();
    slow.run().unwrap();
    assert_eq!(slow.value(&last_g).unwrap()[0], last, "fused and interpreted agree");

    let mut g = c.benchmark_group("engine_overhead");
    g.bench_function("hand_written_10k_ticks", |b| b.iter(|| black_box(by_hand(black_box(TICKS), black_box(1.0)))));
    g.bench_function("block_cores_by_hand_10k_ticks", |b| {
        b.iter(|| black_box(by_cores(black_box(TICKS), black_box(1.0))))
    });
    // Each diagram run starts from a freshly built simulation; building it and dropping it
    // (its blocks, its compiled code's executable memory given back to the OS) are not timed:
    // the routine returns the simulation, and criterion drops the outputs after the clock stops.
    let timed = |b: &mut criterion::Bencher<ThreadCpu>, make: fn() -> Simulation, step_by_step: bool| {
        b.iter_batched(
            make,
            |mut sim| {
                if step_by_step {
                    (0..TICKS).for_each(|_| sim.step().unwrap());
                } else {
                    sim.run().unwrap();
                }
                black_box(sim.signals()[0]);
                sim
            },
            criterion::BatchSize::LargeInput,
        )
    };
    g.bench_function("diagram_100_blocks_10k_ticks", |b| timed(b, engine, false));
    g.bench_function("diagram_100_blocks_step_by_step_10k_ticks", |b| timed(b, engine, true));
    g.bench_function("diagram_100_blocks_interpreted_10k_ticks", |b| timed(b, interpreted, false));
    g.finish();
}

criterion_group! {
    name = benches;
    // No HTML plots: they need system fonts, and the ratio is what the bench reports.
    config = Criterion::default().with_measurement(ThreadCpu::new()).without_plots();
    targets = bench
}
criterion_main!(benches);
