//! The compiled schedule (`pa_graph_engine::kernel`) computes bit for bit what
//! the blocks' own `output`/`update` compute: every diagram of the project,
//! and one that uses every lowered kind, run fused and interpreted in lock
//! step, compared slot by slot after every tick. Also: a non-finite value in
//! fused code is reported like anywhere else.

mod common;

use pa_graph_engine::diagram::load_str;
use pa_graph_engine::{Diagram, RunError, Simulation};
use std::path::Path;

/// Every lowered kind, with vectors, non-default signs and an interpreted
/// block (`derivative`) splitting the diagram into fused groups. `late` is
/// an integrator fed by a block after that split: its update cannot join its
/// group's output code, so the separate update path runs too.
const EVERY_LOWERED_KIND: &str = r#"
name: every_lowered_kind
rate: 1000
duration: 3
blocks:
  a: {kind: sine, params: {amplitude: 2.0, omega: 3.0, type: vec3}}
  late: {kind: integrator, params: {initial: -1, type: vec3}, inputs: {u: g2.y}}
  b: {kind: sine, params: {amplitude: [1, 0.5, 3], omega: [5, 7, 11], phase: 0.3, type: vec3}}
  k: {kind: constant, params: {value: [0.5, -1.5, 2.0]}}
  sum: {kind: sum, params: {signs: "+-+", type: vec3}, inputs: {u0: a.y, u1: b.y, u2: k.y}}
  neg_first: {kind: sum, params: {signs: "-+", type: vec3}, inputs: {u0: a.y, u1: sum.y}}
  prod: {kind: product, params: {n: 3, type: vec3}, inputs: {u0: sum.y, u1: b.y, u2: neg_first.y}}
  gain: {kind: gain, params: {k: [0.1, -3, 7], type: vec3}, inputs: {u: prod.y}}
  sat: {kind: saturation, params: {lower: -1.0, upper: [0.5, 2, 1], type: vec3}, inputs: {u: gain.y}}
  lp: {kind: lowpass, params: {tau: [0.01, 0.05, 0.2], initial: 0.3, type: vec3}, inputs: {u: sat.y}}
  int_e: {kind: integrator, params: {initial: [1, 2, 3], type: vec3}, inputs: {u: lp.y}}
  int_t: {kind: integrator, params: {method: trapezoidal, type: vec3}, inputs: {u: sat.y}}
  del: {kind: delay, params: {initial: [0.1, 0.2, 0.3], type: vec3}, inputs: {u: int_t.y}}
  n: {kind: norm, inputs: {u: del.y}}
  split: {kind: demux, params: {type: vec3}, inputs: {u: int_e.y}}
  join: {kind: mux, params: {width: 2}, inputs: {u0: split.y0, u1: n.y}}
  fb: {kind: sum, params: {signs: "+-"}, inputs: {u0: split.y2, u1: fbd.y}}
  fbd: {kind: delay, inputs: {u: fb.y}}
  deriv: {kind: derivative, params: {type: vec3}, inputs: {u: del.y}}
  switch: {kind: step, params: {at: 1.5, before: -1, after: 2}}
  switched: {kind: product, inputs: {u0: switch.y, u1: n.y}}
  g2: {kind: gain, params: {k: 0.5, type: vec3}, inputs: {u: deriv.y}}
"#;

fn load(yaml: &str) -> Diagram {
    load_str(yaml, "inline.yaml", Path::new("."), &pa_graph_blocks::registry(), &[]).unwrap_or_else(|e| panic!("{e}"))
}

/// The first slot where the two signal buffers differ, bit for bit.
fn first_difference(a: &Simulation, b: &Simulation) -> Option<usize> {
    let (a, b) = (a.signals(), b.signals());
    (0..a.len()).find(|&s| a[s].to_bits() != b[s].to_bits())
}

/// Runs `fused` and `interpreted` side by side for `ticks` ticks, asserting
/// the signal buffers are bit-identical after each; returns the blocks fused.
fn lockstep(name: &str, mut fused: Simulation, mut interpreted: Simulation, ticks: u64) -> usize {
    assert_eq!(interpreted.fused_blocks(), 0);
    for k in 0..ticks {
        fused.step().unwrap_or_else(|e| panic!("{name}, fused: {e}"));
        interpreted.step().unwrap_or_else(|e| panic!("{name}, interpreted: {e}"));
        if let Some(s) = first_difference(&fused, &interpreted) {
            let (f, i) = (fused.signals()[s], interpreted.signals()[s]);
            panic!("{name}: tick {k}, slot {s}: fused {f} vs interpreted {i}");
        }
    }
    fused.fused_blocks()
}

#[test]
fn every_lowered_kind_matches_its_blocks_bit_for_bit() {
    let fused = Simulation::new(load(EVERY_LOWERED_KIND));
    let n = lockstep("every_lowered_kind", fused, Simulation::interpreted(load(EVERY_LOWERED_KIND)), 3000);
    // All but the two sines and the derivative.
    assert_eq!(n, 22 - 3);
}

#[test]
fn every_diagram_of_the_project_runs_the_same_fused() {
    for rel in [
        "diagrams/examples/filtered_sine.yaml",
        "diagrams/examples/pi_loop.yaml",
        "diagrams/examples/learn_from_signal.yaml",
        "diagrams/examples/hold_contact.yaml",
        "diagrams/wipe.yaml",
        "diagrams/rotating_surface.yaml",
    ] {
        let (a, b) = (common::load(rel, &[]), common::load(rel, &[]));
        let ticks = a.rate_hz as u64 * 3;
        let n = lockstep(rel, Simulation::new(a), Simulation::interpreted(b), ticks);
        println!("{rel}: {n} blocks fused");
    }
}

/// A chain of `units` (sum -> gain -> delay) from a constant: the shape of
/// the `engine_overhead` bench, fused whole, so `run` takes the path that
/// stores signals only on the last tick.
fn chain(units: usize, k: f64) -> String {
    let mut s =
        "name: chain\nrate: 1000\nduration: 2\nblocks:\n  src: {kind: constant, params: {value: 1.0}}\n".to_string();
    let mut prev = "src.y".to_string();
    for i in 0..units {
        s += &format!("  s{i}: {{kind: sum, inputs: {{u0: {prev}, u1: d{i}.y}}}}\n");
        s += &format!("  g{i}: {{kind: gain, params: {{k: {k}}}, inputs: {{u: s{i}.y}}}}\n");
        s += &format!("  d{i}: {{kind: delay, inputs: {{u: g{i}.y}}}}\n");
        prev = format!("g{i}.y");
    }
    s
}

#[test]
fn a_wholly_fused_run_ends_with_every_signal_as_interpreted() {
    let y = chain(10, 0.7);
    let mut fused = Simulation::new(load(&y));
    assert_eq!(fused.fused_blocks(), 31);
    let mut interpreted = Simulation::interpreted(load(&y));
    // In pieces, as the CLI's progress bar runs it.
    for _ in 0..4 {
        fused.run_ticks(499).unwrap();
        interpreted.run_ticks(499).unwrap();
        assert_eq!(fused.tick_index(), interpreted.tick_index());
        let diff = first_difference(&fused, &interpreted);
        assert_eq!(diff, None, "signals differ at tick {}", fused.tick_index());
    }
}

#[test]
fn declared_metrics_leave_a_wholly_fused_run_bit_identical() {
    // With metrics the run cannot skip storing signals between ticks (the
    // metrics read them every tick), so it takes the per-tick fused path.
    let y = chain(10, 0.7);
    let with = format!("{y}metrics:\n  last: {{final: g9.y}}\n  big: {{first_time: \"g9.y > 1\"}}\n");
    let mut lean = Simulation::new(load(&y));
    let mut metered = Simulation::new(load(&with));
    for _ in 0..4 {
        lean.run_ticks(499).unwrap();
        metered.run_ticks(499).unwrap();
        assert_eq!(first_difference(&lean, &metered), None, "signals differ at tick {}", lean.tick_index());
        let last = metered.metrics()[0].value.unwrap();
        assert_eq!(last.to_bits(), metered.value("g9.y").unwrap()[0].to_bits());
    }
    assert!(metered.metrics()[1].value.is_some());
}

fn failure(sim: &mut Simulation) -> RunError {
    let e = sim.run().expect_err("the run overflows");
    // The simulation stays at the failed tick.
    assert_eq!(sim.step().expect_err("still failed"), e);
    e
}

#[test]
fn an_overflow_in_fused_code_is_reported_like_in_the_blocks() {
    // Gain 2 per unit and per tick: the chain doubles until it overflows, in
    // the middle of a run, on a fused path that stores no signals.
    let y = chain(5, 2.0);
    let fused = failure(&mut Simulation::new(load(&y)));
    let interpreted = failure(&mut Simulation::interpreted(load(&y)));
    assert_eq!(fused, interpreted);
    assert!(fused.value.is_infinite() && fused.tick > 100, "{fused}");
    assert_eq!((fused.kind.as_str(), fused.port.as_str()), ("gain", "y"), "{fused}");
    // And in a diagram where fused groups sit between called blocks.
    let mixed = EVERY_LOWERED_KIND.replace("k: [0.1, -3, 7]", "k: [0.1, -3, 1e308]");
    let fused = failure(&mut Simulation::new(load(&mixed)));
    let interpreted = failure(&mut Simulation::interpreted(load(&mixed)));
    assert_eq!(fused, interpreted);
    assert_eq!(fused.block, "gain", "{fused}");
}

#[test]
fn check_shows_which_blocks_run_as_native_code() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_pa-graph"))
        .args(["check", common::repo("diagrams/examples/learn_from_signal.yaml").to_str().unwrap()])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("native code: 4 of 12 blocks, in 2 fused group(s)"), "{text}");
    assert!(text.contains("p (sum)  [fused group 1]"), "{text}");
    assert!(text.contains("oscillators (afo_bank)\n"), "{text}");
}

/// A small deterministic generator (64-bit LCG), so the random diagrams are
/// the same on every run.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        self.0 >> 33
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn real(&mut self) -> f64 {
        (self.next() % 2001) as f64 / 500.0 - 2.0
    }
}

/// A random diagram of `n` scalar blocks: feedthrough inputs wired to earlier
/// blocks, state inputs (delay, Euler integrator) to any block, so feedback
/// loops close through state but no algebraic loop forms. With `called`,
/// it also holds blocks that are not lowered (sine, derivative).
fn random_diagram(rng: &mut Lcg, n: usize, called: bool) -> String {
    let b0 = if called { "{kind: sine, params: {omega: 7}}" } else { "{kind: step, params: {at: 0.2}}" };
    let mut s = format!("name: random\nrate: 1000\nduration: 1\nblocks:\n  b0: {b0}\n");
    for i in 1..n {
        let earlier = |rng: &mut Lcg| format!("b{}.y", rng.below(i));
        let block = match rng.below(if called { 11 } else { 9 }) {
            0 => format!("{{kind: gain, params: {{k: {}}}, inputs: {{u: {}}}}}", rng.real(), earlier(rng)),
            1 => {
                let signs: String = (0..1 + rng.below(3)).map(|_| if rng.below(2) == 0 { '+' } else { '-' }).collect();
                let inputs: Vec<String> = (0..signs.len()).map(|j| format!("u{j}: {}", earlier(rng))).collect();
                format!("{{kind: sum, params: {{signs: \"{signs}\"}}, inputs: {{{}}}}}", inputs.join(", "))
            }
            2 => format!("{{kind: product, inputs: {{u0: {}, u1: {}}}}}", earlier(rng), earlier(rng)),
            3 => format!("{{kind: saturation, params: {{lower: -0.5, upper: 0.7}}, inputs: {{u: {}}}}}", earlier(rng)),
            4 => format!("{{kind: lowpass, params: {{tau: 0.03}}, inputs: {{u: {}}}}}", earlier(rng)),
            5 => format!("{{kind: integrator, params: {{method: trapezoidal}}, inputs: {{u: {}}}}}", earlier(rng)),
            6 => format!("{{kind: integrator, inputs: {{u: b{}.y}}}}", rng.below(n)),
            7 => format!("{{kind: delay, params: {{initial: {}}}, inputs: {{u: b{}.y}}}}", rng.real(), rng.below(n)),
            8 => format!("{{kind: constant, params: {{value: {}}}}}", rng.real()),
            9 => format!("{{kind: step, params: {{at: 0.{}, after: {}}}}}", rng.below(10), rng.real()),
            _ => format!("{{kind: derivative, inputs: {{u: {}}}}}", earlier(rng)),
        };
        s += &format!("  b{i}: {block}\n");
    }
    s
}

#[test]
fn random_diagrams_run_the_same_fused_or_fail_the_same() {
    let mut rng = Lcg(2026);
    let (mut fused_total, mut failures, mut whole) = (0, 0, 0);
    for case in 0..40 {
        let y = random_diagram(&mut rng, 30, case % 2 == 1);
        let (mut f, mut i) = (Simulation::new(load(&y)), Simulation::interpreted(load(&y)));
        fused_total += f.fused_blocks();
        for k in 0..1000 {
            match (f.step(), i.step()) {
                (Ok(()), Ok(())) => {
                    assert_eq!(first_difference(&f, &i), None, "case {case}, tick {k}: signals differ\n{y}");
                }
                (Err(a), Err(b)) => {
                    assert_eq!(a, b, "case {case}\n{y}");
                    failures += 1;
                    break;
                }
                (a, b) => panic!("case {case}, tick {k}: fused {a:?}, interpreted {b:?}\n{y}"),
            }
        }
        // And in one `run`: the lean path when the diagram is fused whole.
        let (mut f, mut i) = (Simulation::new(load(&y)), Simulation::interpreted(load(&y)));
        whole += usize::from(f.fused_blocks() == 30);
        assert_eq!(f.run(), i.run(), "case {case}\n{y}");
        assert_eq!(first_difference(&f, &i), None, "case {case}: signals differ after run\n{y}");
    }
    println!(
        "40 random diagrams: {fused_total} blocks fused, {whole} fused whole, {failures} overflowed (identically)"
    );
    assert!(fused_total > 40 * 15 && whole >= 20, "most blocks are fused: {fused_total}, {whole}");
}
