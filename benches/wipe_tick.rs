//! `wipe_tick`: the whole Experiment 1 diagram (`diagrams/wipe.yaml`, every block of
//! the paper's Fig. 2, recording on) per 1 kHz tick, side by side with the same
//! robot alone (its inputs constant: no torque, the wipe's table 5 cm below the tip,
//! not recorded) as the baseline. Time is the tick thread's CPU time (the recording's
//! writer thread excluded, as is the load of other processes); a timed stretch of
//! ticks continues one run of the 125 s experiment and starts a new one when it
//! ends (the start-up not timed), so the figure is the mean over all of the
//! experiment's phases.

#[path = "common/cpu_time.rs"]
mod cpu_time;

use cpu_time::{thread_cpu, ThreadCpu};
use criterion::{criterion_group, criterion_main, Criterion};
use pa_graph_engine::diagram::{load_file, load_str};
use pa_graph_engine::{Diagram, Simulation};
use std::path::{Path, PathBuf};
use std::time::Duration;

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn wipe() -> Diagram {
    load_file(&repo("diagrams/wipe.yaml"), &pa_graph_blocks::registry(), &[]).unwrap_or_else(|e| panic!("{e}"))
}

/// The robot of wipe.yaml alone: default parameters, constant inputs.
fn robot_alone() -> Diagram {
    let text = "
name: robot_alone
rate: 1000
duration: 125.0
blocks:
  normal: {kind: constant, params: {value: [0, 0, -1], type: vec3}}
  point: {kind: constant, params: {value: [0.55, 0.0, 0.30], type: vec3}}
  material: {kind: constant, params: {value: [20000, 100, 0.2, 0.01], type: vector}}
  tau: {kind: constant, params: {value: [0, 0, 0, 0, 0, 0, 0], type: vector}}
  person: {kind: constant, params: {value: [0, 0, 0], type: vec3}}
  wrench: {kind: constant, params: {value: [0, 0, 0, 0, 0, 0], type: vec6}}
  robot:
    kind: robot
    inputs: {tau: tau.y, F_h: person.y, T_h: person.y, normal: normal.y, point: point.y, material: material.y, disturbance: wrench.y}
";
    load_str(text, "robot_alone.yaml", &repo("diagrams"), &pa_graph_blocks::registry(), &[])
        .unwrap_or_else(|e| panic!("{e}"))
}

/// One diagram run after another, ticked in timed stretches.
struct Runs {
    make: fn() -> Diagram,
    record: Option<PathBuf>,
    sim: Simulation,
}

impl Runs {
    fn new(make: fn() -> Diagram, record: Option<PathBuf>) -> Self {
        let sim = Self::start(make, &record);
        Self { make, record, sim }
    }

    fn start(make: fn() -> Diagram, record: &Option<PathBuf>) -> Simulation {
        let mut sim = Simulation::new(make());
        if let Some(path) = record {
            sim.record_to(path).unwrap();
        }
        sim
    }

    /// Thread CPU time of `n` ticks.
    fn ticks(&mut self, mut n: u64) -> Duration {
        let mut total = Duration::ZERO;
        while n > 0 {
            if self.sim.done() {
                self.sim.finish().unwrap();
                self.sim = Self::start(self.make, &self.record);
            }
            let chunk = n.min(self.sim.ticks_total() - self.sim.tick_index());
            let t0 = thread_cpu();
            self.sim.run_ticks(chunk).unwrap();
            total += thread_cpu().saturating_sub(t0);
            n -= chunk;
        }
        total
    }
}

fn bench(c: &mut Criterion<ThreadCpu>) {
    let dir = tempfile::tempdir().unwrap();
    let mut g = c.benchmark_group("wipe_tick");
    g.sample_size(20).measurement_time(Duration::from_secs(10));
    let mut wipe = Runs::new(wipe, Some(dir.path().join("wipe.mcap")));
    g.bench_function("wipe_diagram_recorded", |b| b.iter_custom(|n| wipe.ticks(n)));
    let mut alone = Runs::new(robot_alone, None);
    g.bench_function("robot_alone", |b| b.iter_custom(|n| alone.ticks(n)));
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(ThreadCpu::new()).without_plots();
    targets = bench
}
criterion_main!(benches);
