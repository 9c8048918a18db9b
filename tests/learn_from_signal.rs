//! End to end: `diagrams/examples/learn_from_signal.yaml`, a noisy figure-8 through
//! the oscillators (eqs. 5-8), the frequency extractor (eq. 9) and the periodic DMP
//! (eqs. 10-15), and a contact force learned by the force RBF (eqs. 16-17) on the
//! DMP's phase, checked from its recording.

mod common;

use pa_graph_engine::record::{self, Series};
use pa_graph_engine::Simulation;
use std::f64::consts::TAU;

#[path = "common/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::allocations_in;

/// The demonstration's fundamental frequency (x axis, 0.25 Hz).
const OMEGA: f64 = TAU * 0.25;

/// Values of `s` with `t0 <= t < t1`.
fn window(s: &Series, t0: f64, t1: f64) -> impl Iterator<Item = &Vec<f64>> {
    s.times.iter().zip(&s.values).filter(move |(t, _)| **t >= t0 - 1e-9 && **t < t1 - 1e-9).map(|(_, v)| v)
}

/// RMS of |a - b| over `t0 <= t < t1` (same sampling for both series).
fn rms_distance(a: &Series, b: &Series, t0: f64, t1: f64) -> f64 {
    let (mut sum, mut n) = (0.0, 0);
    for (va, vb) in window(a, t0, t1).zip(window(b, t0, t1)) {
        sum += va.iter().zip(vb).map(|(x, y)| (x - y) * (x - y)).sum::<f64>();
        n += 1;
    }
    assert!(n > 0);
    (sum / n as f64).sqrt()
}

#[test]
fn learns_the_frequency_and_the_path_of_a_noisy_figure_eight() {
    let dir = tempfile::tempdir().unwrap();
    let path = common::run_recorded("diagrams/examples/learn_from_signal.yaml", &[], dir.path(), None);
    let rec = record::read(&path).unwrap();
    let series = |topic: &str| rec.series(topic).unwrap_or_else(|| panic!("no channel {topic}"));
    let (omega, big_omega, p_bar) =
        (series("/oscillators/omega"), series("/frequency/Omega"), series("/frequency/p_bar"));
    let (shape, p_d, g) = (series("/shape/y"), series("/dmp/p_d"), series("/oscillators/alpha0"));
    assert_eq!(big_omega.len(), 50_000);

    // Eq. (9): from t = 25 s on, Omega is the x frequency, within 1 %, at every tick;
    // the idle z axis is discarded although its oscillator sits at 1.88 rad/s.
    let settled = big_omega
        .times
        .iter()
        .zip(&big_omega.values)
        .rev()
        .find(|(_, v)| (v[0] - OMEGA).abs() >= 0.01 * OMEGA)
        .map_or(0.0, |(t, _)| *t);
    println!("Omega within 1 % of the truth from t = {settled:.2} s on");
    let worst = window(big_omega, 25.0, 50.0).map(|v| (v[0] - OMEGA).abs() / OMEGA).fold(0.0, f64::max);
    println!("Omega: worst relative error over 25-50 s = {worst:.2e}");
    assert!(worst < 0.01, "Omega off by {:.2} %", worst * 100.0);
    let w = omega.values[39_999].clone();
    println!("omega at 40 s = {w:?} (truth {OMEGA}, {})", 2.0 * OMEGA);
    assert!((w[0] - OMEGA).abs() < 0.01 * OMEGA && (w[1] - 2.0 * OMEGA).abs() < 0.01 * 2.0 * OMEGA, "{w:?}");
    let pb = p_bar.values[39_999].clone();
    assert!(pb[2] < 1e-3 && pb[0] > 0.99 && pb[1] > 0.99, "p_bar {pb:?}");

    // The anchor g (DC terms) converges to the centre of the figure-8.
    let gc = g.values[39_999].clone();
    let centre = [0.55, 0.1, 0.3];
    let g_err = gc.iter().zip(centre).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
    println!("anchor g at 40 s = {gc:?}, |g - centre| = {g_err:.2e} m");
    assert!(g_err < 2e-3, "anchor off by {g_err} m");

    // The DMP tracks the noise-free demonstration while learning, and reproduces it
    // alone once kappa = 1 (weights, oscillators and Omega frozen). While learning, the
    // kernels just behind the phase are being re-fitted within their visit and, with
    // lambda = 0.999 per tick, the previous visit 4 s ago weighs only 2 %: the
    // tracking error while learning is larger than after the freeze at this slow
    // 0.25 Hz (5.4 mm; 1.1 mm at 0.4 Hz; 1.2 mm with lambda = 0.9999).
    let learning = rms_distance(p_d, shape, 32.0, 40.0);
    let reproducing = rms_distance(p_d, shape, 40.0, 44.0);
    let later = rms_distance(p_d, shape, 44.0, 50.0);
    println!("DMP RMS |p_d - p|: learning 32-40 s {learning:.2e} m, kappa = 1 40-44 s {reproducing:.2e} m, 44-50 s {later:.2e} m");
    assert!(learning < 8e-3, "learning RMS {learning}");
    assert!(reproducing < 2.5e-3, "reproduction RMS {reproducing}");
    assert!(later < 2.5e-3, "reproduction RMS {later}");

    // Eqs. (16)-(17): the force profile learned on the DMP's phase, F_d = -F_c.
    let (contact, f_d) = (series("/contact/y"), series("/force/F_d"));
    let (mut sum, mut n) = (0.0, 0);
    for (fd, fc) in window(f_d, 40.0, 50.0).zip(window(contact, 40.0, 50.0)) {
        sum += fd.iter().zip(fc).map(|(d, c)| (d + c) * (d + c)).sum::<f64>();
        n += 1;
    }
    let force_rms = (sum / n as f64).sqrt();
    println!("force RBF: RMS |F_d + F_c| over 40-50 s (kappa = 1) = {force_rms:.3} N");
    assert!(force_rms < 0.2, "force RMS {force_rms} N");
}

/// The learning blocks allocate nothing in the tick: 5000 ticks (past the DMP's
/// first full filter window and the extractor's first accumulator swap) after 10.
#[test]
fn the_learning_blocks_tick_without_allocating() {
    let mut sim = Simulation::new(common::load("diagrams/examples/learn_from_signal.yaml", &[]));
    sim.run_ticks(10).unwrap();
    let (result, count) = allocations_in(|| sim.run_ticks(5000));
    result.unwrap();
    assert_eq!(count, 0);
    // The counter does see allocations.
    let (v, count) = allocations_in(|| std::hint::black_box(Vec::<u64>::with_capacity(10)));
    drop(v);
    assert!(count >= 1);
}
