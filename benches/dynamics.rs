//! `dynamics`: the robot plant's kernels on the KUKA LWR 4+ (7 joints), side by side.
//! - `evaluation`: one evaluation of the equations of motion as an RK4 stage does it:
//!   forward kinematics, RNEA bias `C q̇ + g`, CRBA `M`, gravity `g` from CRBA's
//!   composite inertias, and the Cholesky factor and solve for `q̈`;
//! - `cholesky_unrolled` / `cholesky_nalgebra_dynamic`: that factor and solve alone,
//!   the project's in-place version (unrolled for 7 joints) against nalgebra's
//!   dynamic `Cholesky`;
//! - `plant_tick_in_contact`: one 1 ms tick of the `robot` block's core
//!   (`observe` + `step`) pressing 10 N on the wipe's table (adaptive sub-steps: one).
//!
//! Time is the thread's CPU time.

#[path = "common/cpu_time.rs"]
mod cpu_time;

use cpu_time::ThreadCpu;
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use nalgebra::{DMatrix, DVector, Vector3};
use pa_graph_blocks::plant::dynamics::crba::crba;
use pa_graph_blocks::plant::dynamics::rnea::{gravity_from_composite, rnea, RneaWork, GRAVITY};
use pa_graph_blocks::plant::dynamics::spatial::SpatialInertia;
use pa_graph_blocks::plant::dynamics::{cholesky, ArmSim, Chain, Kinematics, Observation, Surface};
use pa_graph_blocks::plant::robot::DEFAULT_Q0;
use std::hint::black_box;
use std::path::Path;

fn lwr() -> Chain {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/kuka_lwr4plus.urdf");
    Chain::from_urdf_file(&path, "base_link", "tool_tip").unwrap()
}

fn bench(c: &mut Criterion<ThreadCpu>) {
    let chain = lwr();
    let n = chain.dof();
    let q = DVector::from_vec(vec![0.1, -0.5, 0.2, 1.3, -0.3, -1.1, 0.4]);
    let qd = DVector::from_vec(vec![0.3, -0.2, 0.5, 0.1, -0.4, 0.6, -0.7]);
    let tau = DVector::from_element(n, 0.5);
    let mut kin = Kinematics::new(&chain);
    let mut work = RneaWork::new(n);
    let mut composite = vec![SpatialInertia::zero(); n];
    let (mut m, mut bias, mut grav, mut acc) =
        (DMatrix::zeros(n, n), DVector::zeros(n), DVector::zeros(n), DVector::zeros(n));

    let mut g = c.benchmark_group("dynamics");
    g.bench_function("evaluation", |b| {
        b.iter(|| {
            kin.update(&chain, black_box(&q));
            rnea(&kin, &qd, None, &GRAVITY, &mut work, &mut bias);
            crba(&kin, &mut composite, &mut m);
            gravity_from_composite(&kin, &composite, &GRAVITY, &mut grav);
            acc.copy_from(&tau);
            acc -= &bias;
            assert!(cholesky::factor_solve(m.as_mut_slice(), n, acc.as_mut_slice()));
            black_box(acc[0] + grav[0])
        })
    });

    kin.update(&chain, &q);
    crba(&kin, &mut composite, &mut m);
    let mass = m.clone();
    g.bench_function("cholesky_unrolled", |b| {
        b.iter_batched_ref(
            || (mass.clone(), tau.clone()),
            |(m, x)| {
                assert!(cholesky::factor_solve(m.as_mut_slice(), n, x.as_mut_slice()));
                black_box(x[0])
            },
            BatchSize::SmallInput,
        )
    });
    g.bench_function("cholesky_nalgebra_dynamic", |b| {
        b.iter_batched_ref(
            || (mass.clone(), tau.clone()),
            |(m, x)| {
                let chol = nalgebra::Cholesky::new_unchecked(std::mem::replace(m, DMatrix::zeros(0, 0)));
                chol.solve_mut(x);
                *m = chol.unpack_dirty();
                black_box(x[0])
            },
            BatchSize::SmallInput,
        )
    });

    // The tip 1 mm into the wipe's table, commanded J^T (0, 0, -10) N: a static 10 N press.
    let mut sim = ArmSim::new(lwr(), &DEFAULT_Q0).unwrap();
    sim.joint_damping = 0.5;
    let surface = Surface::from_signals(&[0.0, 0.0, -1.0], &[0.55, 0.0, 0.351], &[20000.0, 100.0, 0.2, 0.01]);
    let mut obs = Observation::new(n);
    sim.observe(&mut obs);
    let press = obs.jac.fixed_rows::<3>(0).transpose() * Vector3::new(0.0, 0.0, -10.0);
    let press: Vec<f64> = press.iter().copied().collect();
    for _ in 0..2000 {
        sim.observe(&mut obs);
        sim.step(1e-3, &press, &Vector3::zeros(), &Vector3::zeros(), &surface);
    }
    sim.observe(&mut obs);
    assert!((obs.f_contact.z - 10.0).abs() < 0.1, "settled press: {}", obs.f_contact);
    g.bench_function("plant_tick_in_contact", |b| {
        b.iter(|| {
            sim.observe(&mut obs);
            sim.step(1e-3, &press, &Vector3::zeros(), &Vector3::zeros(), &surface);
            black_box(obs.p.z)
        })
    });
    // A settled 10 N press: 1 RK4 sub-step with the error control (2 with the former
    // stiffness bound at 1.25 as an accuracy bound).
    assert_eq!(sim.last_substeps, 1);
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(ThreadCpu::new()).without_plots();
    targets = bench
}
criterion_main!(benches);
