//! Tests of the controller core against hand computations of eqs. (19)-(22).

use super::core::{apply_u, plane_projector, ControlInput, HybridCore, HybridGains};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, UnitQuaternion, Vector3, Vector6};

const I6: [f64; 36] = [
    1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0,
    0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
];

/// Rows `x`, `n × x`, `n`: a right-handed base -> task rotation whose third row is `n`
/// (for `n` perpendicular to x).
fn task_rotation(n: &Vector3<f64>) -> Matrix3<f64> {
    let r1 = Vector3::x();
    let r2 = n.cross(&r1);
    Matrix3::from_rows(&[r1.transpose(), r2.transpose(), n.transpose()])
}

/// Inward normal of a plane tilted by `deg` about x, and the tool orientation along it.
fn tilted(deg: f64) -> (Vector3<f64>, UnitQuaternion<f64>) {
    let a = deg.to_radians();
    let n = Vector3::new(0.0, a.sin(), -a.cos());
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI + a);
    (n, down)
}

fn base_input<'a>(j: &'a [f64], m: &'a [f64], q: &'a [f64], qdot: &'a [f64]) -> ControlInput<'a> {
    let (n_c, quat) = tilted(0.0);
    ControlInput {
        kappa: 1.0,
        p_ref: Vector3::zeros(),
        v_ref: Vector3::zeros(),
        f_ref: Vector3::zeros(),
        n_c,
        r: task_rotation(&n_c),
        f_c: Vector3::zeros(),
        p: Vector3::zeros(),
        quat,
        v: Vector3::zeros(),
        w: Vector3::zeros(),
        j,
        m,
        q,
        qdot,
        tank: 1.0,
        f_ext: Vector6::zeros(),
    }
}

fn no_posture() -> HybridGains {
    HybridGains { k_null: 0.0, d_null: 0.0, ..HybridGains::default() }
}

#[test]
fn tilted_tool_frame_is_along_its_normal() {
    let (n, q) = tilted(20.0);
    assert!((q * Vector3::z() - n).norm() < 1e-12);
    let r = task_rotation(&n);
    assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-12 && (r.determinant() - 1.0).abs() < 1e-12);
    assert!((plane_projector(&r) - (Matrix3::identity() - n * n.transpose())).norm() < 1e-12);
}

#[test]
fn eq19_to_21_by_hand_on_a_table() {
    // J = I, M = diag(2, 2, 2, 0.1, 0.1, 0.1) => Λ = M. κ = 0.64:
    // K = 1600 N/m, 64 N m/rad; D = 2 sqrt(K m) = 113.137..., 5.0596...
    let m = Matrix6::from_diagonal(&Vector6::new(2.0, 2.0, 2.0, 0.1, 0.1, 0.1));
    let mut core = HybridCore::new(6, no_posture(), None);
    let mut u = base_input(&I6, m.as_slice(), &[0.0; 6], &[0.0; 6]);
    u.kappa = 0.64;
    u.p_ref = Vector3::new(0.01, -0.02, 0.03);
    u.v = Vector3::new(0.1, 0.0, 0.2);
    u.w = Vector3::new(0.5, 0.0, 0.0);
    u.f_ref = Vector3::new(1.0, 2.0, -10.0);
    u.f_c = Vector3::new(0.0, 0.0, 8.0);
    let mut tau = [0.0; 6];
    let out = core.output(&u, 0.001, &mut tau);
    let d_t = 2.0 * (1600.0f64 * 2.0).sqrt();
    let d_r = 2.0 * (64.0f64 * 0.1).sqrt();
    let expected = [
        1600.0 * 0.01 - d_t * 0.1,   // spring + damper along x
        1600.0 * -0.02,              // spring along y
        0.64 * (-10.0 + 0.1 * -2.0), // z: κ (F_d + K_P F_e), the normal; no spring, no damper
        -d_r * 0.5,                  // rotational damper
        0.0,
        0.0,
    ];
    for i in 0..6 {
        assert!((tau[i] - expected[i]).abs() < 1e-9, "tau[{i}] = {}, expected {}", tau[i], expected[i]);
    }
    assert_eq!(out.f_e, Vector3::new(1.0, 2.0, -2.0));
    assert_eq!(out.x_err, Vector6::new(0.01, -0.02, 0.03, 0.0, 0.0, 0.0));
    // P_var = -ṽ·f_spring = -(-0.1 * 16) ; P_diss = d_t 0.1^2 + d_r 0.5^2 (z velocity projected out).
    assert!((out.p_var_now - 1.6).abs() < 1e-12);
    assert!((out.p_diss_now - (d_t * 0.01 + d_r * 0.25)).abs() < 1e-9);
}

#[test]
fn u_projects_out_the_normal() {
    let (n, quat) = tilted(20.0);
    let t = Vector3::x();
    // In contact (any |F_c| counts here), so that U projects out the normal.
    let mut gains = no_posture();
    gains.contact_force = 0.0;
    let mut core = HybridCore::new(6, gains, None);
    let mut u = base_input(&I6, &I6, &[0.0; 6], &[0.0; 6]);
    u.n_c = n;
    u.r = task_rotation(&n);
    u.quat = quat;
    // Errors along the normal only: no position force, no damping force.
    u.p_ref = n * 0.05;
    u.v = n * -0.3;
    let mut tau = [0.0; 6];
    let out = core.output(&u, 0.001, &mut tau);
    assert!(Vector6::from_column_slice(&tau).norm() < 1e-12, "{tau:?}");
    assert!(out.p_diss_now.abs() < 1e-20);
    // Adding a tangential error gives exactly k_T times it (Λ = I, D = 2 sqrt(k_T)).
    u.p_ref += t * 0.01;
    u.v += t * 0.02;
    core.output(&u, 0.001, &mut tau);
    let f = Vector3::new(tau[0], tau[1], tau[2]);
    let expected = t * (2500.0 * 0.01 - 2.0 * 2500f64.sqrt() * 0.02);
    assert!((f - expected).norm() < 1e-9, "{f} vs {expected}");
    // U itself: R^T S R n = 0 and it keeps tangential vectors.
    let p = plane_projector(&u.r);
    assert!((p * n).norm() < 1e-12 && (p * t - t).norm() < 1e-12);
    let x = Vector6::new(n[0], n[1], n[2], 1.0, 2.0, 3.0);
    assert!((apply_u(&p, &x) - Vector6::new(0.0, 0.0, 0.0, 1.0, 2.0, 3.0)).norm() < 1e-12);
}

#[test]
fn force_part_acts_only_along_n_c() {
    let (n, quat) = tilted(20.0);
    let mut core = HybridCore::new(6, no_posture(), None);
    let mut u = base_input(&I6, &I6, &[0.0; 6], &[0.0; 6]);
    u.kappa = 0.7;
    u.n_c = n;
    u.r = task_rotation(&n);
    u.quat = quat;
    u.f_ref = n * 10.0 + Vector3::new(3.0, -1.0, 2.0); // a tangential part too
    u.f_c = -n * 7.0 + Vector3::new(0.5, 0.5, 0.0);
    let mut tau = [0.0; 6];
    core.output(&u, 0.001, &mut tau);
    let f = Vector3::new(tau[0], tau[1], tau[2]);
    // κ n n^T (F_d + K_P F_e), by hand: n·F_d, n·F_e.
    let fd_n = u.f_ref.dot(&n);
    let fe_n = (u.f_ref + u.f_c).dot(&n);
    let expected = n * (0.7 * (fd_n + 0.1 * fe_n));
    assert!((f - expected).norm() < 1e-12, "{f} vs {expected}");
    assert!(f.cross(&n).norm() < 1e-12);
    assert!(tau[3..].iter().all(|x| x.abs() < 1e-12));
}

#[test]
fn kappa_zero_leaves_only_the_null_space_term() {
    let n = 7;
    let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 5) as f64 * 0.1 + if i == j { 0.6 } else { 0.0 });
    let m = &a * a.transpose();
    let j = DMatrix::from_fn(6, n, |r, c| ((r * 5 + c * 11) % 7) as f64 * 0.1 - 0.3 + if r == c { 1.0 } else { 0.0 });
    let q = [0.3, -0.2, 0.1, 0.5, 0.0, -0.4, 0.2];
    let qdot = [0.1, 0.0, -0.2, 0.0, 0.3, 0.0, 0.1];
    let (n_c, _) = tilted(20.0);
    let mut u = base_input(j.as_slice(), m.as_slice(), &q, &qdot);
    u.kappa = 0.0;
    u.n_c = n_c;
    u.r = task_rotation(&n_c);
    u.p_ref = Vector3::new(0.3, -0.2, 0.1);
    u.v_ref = Vector3::new(1.0, 0.0, 0.0);
    u.w = Vector3::new(1.0, 2.0, 3.0);
    u.f_ref = Vector3::new(0.0, 0.0, -20.0);
    u.f_c = Vector3::new(1.0, 0.0, 5.0);
    // Without the posture term: τ = 0 exactly, whatever the errors.
    let mut core = HybridCore::new(n, no_posture(), None);
    let mut tau = [1.0; 7];
    let out = core.output(&u, 0.001, &mut tau);
    assert!(tau.iter().all(|t| *t == 0.0), "{tau:?}");
    assert_eq!((out.p_var_now, out.p_diss_now), (0.0, 0.0));
    // With it: τ = N^T τ0, τ0 = -k_n (q - q_rest) - d_n q̇, N^T = I - J^T Λ J M^{-1}.
    let gains = HybridGains { k_null: 3.0, d_null: 0.7, ..HybridGains::default() };
    let mut core = HybridCore::new(n, gains, Some(vec![0.0; 7]));
    core.output(&u, 0.001, &mut tau);
    let tau0 = DVector::from_fn(n, |i, _| -3.0 * q[i] - 0.7 * qdot[i]);
    let minv = m.clone().try_inverse().unwrap();
    let lambda = (&j * &minv * j.transpose()).try_inverse().unwrap();
    let expected = &tau0 - j.transpose() * lambda * &j * &minv * &tau0;
    assert!((DVector::from_column_slice(&tau) - &expected).norm() < 1e-9 * expected.norm());
}

#[test]
fn orientation_error_is_zero_when_the_tool_is_along_n_c() {
    let (n, quat) = tilted(20.0);
    let mut core = HybridCore::new(6, no_posture(), None);
    // Latch a reference with another yaw and tilt than the current orientation.
    let mut u = base_input(&I6, &I6, &[0.0; 6], &[0.0; 6]);
    u.quat = UnitQuaternion::from_euler_angles(3.0, 0.1, 0.4);
    core.update(&u, 0.001);
    u.n_c = n;
    u.r = task_rotation(&n);
    u.quat = quat;
    let mut tau = [0.0; 6];
    let out = core.output(&u, 0.001, &mut tau);
    // The tool z is along n_c; the yaw differs from the reference's, so ε_e is about n_c only.
    let eps = out.x_err.fixed_rows::<3>(3).into_owned();
    assert!(eps.cross(&n).norm() < 1e-12, "{eps}");
    // With the yaw of Q_d itself the error vanishes.
    let q_d = super::orientation::desired_orientation(&n, &core.q_ref().unwrap());
    u.quat = q_d;
    let out = core.output(&u, 0.001, &mut tau);
    assert!(out.x_err.norm() < 1e-12);
    assert!(Vector6::from_column_slice(&tau).norm() < 1e-12);
}

#[test]
fn anti_windup_bounds_and_freezes_the_integral() {
    let (n, quat) = tilted(20.0);
    // The contact test on the raw F_c (its low-pass is tested on its own).
    let gains = HybridGains { force_tau: 0.0, ..no_posture() };
    let mut core = HybridCore::new(6, gains.clone(), None);
    let mut u = base_input(&I6, &I6, &[0.0; 6], &[0.0; 6]);
    u.n_c = n;
    u.r = task_rotation(&n);
    u.quat = quat;
    u.f_ref = n * 10.0;
    u.f_c = -n * 2.0; // pressing 2 N instead of 10: F_e = 8 n
                      // Linear growth first: 1 s at dt = 1 ms gives ∫F_e = 8 n N s.
    for _ in 0..1000 {
        core.update(&u, 0.001);
    }
    assert!((core.integral() - n * 8.0).norm() < 1e-9);
    // While the person guides (κ = 0) the error is not integrated and the integral forgets
    // with τ_I = 1 s: e^{-1} of it is left after 1 s; at κ = 0.5 half as fast, weight 0.5.
    u.kappa = 0.0;
    for _ in 0..1000 {
        core.update(&u, 0.001);
    }
    assert!((core.integral() - n * 8.0 * (-1.0f64).exp()).norm() < 1e-9, "{}", core.integral());
    let mut half = HybridCore::new(6, gains.clone(), None);
    u.kappa = 0.5;
    half.update(&u, 0.001);
    assert!((half.integral() - n * 8.0 * 0.5 * 0.001).norm() < 1e-12);
    let mut core = HybridCore::new(6, gains.clone(), None);
    u.kappa = 1.0;
    for _ in 0..1000 {
        core.update(&u, 0.001);
    }
    // Frozen out of contact.
    u.f_c = Vector3::new(0.0, 0.0, 0.1);
    for _ in 0..1000 {
        core.update(&u, 0.001);
    }
    assert!((core.integral() - n * 8.0).norm() < 1e-9);
    // Clamped: 1000 s of error later |K_I ∫F_e| = integral_max, along n.
    u.f_c = -n * 2.0;
    for _ in 0..100_000 {
        core.update(&u, 0.01);
    }
    let i = core.integral();
    assert!((i.norm() * gains.k_i - gains.integral_max).abs() < 1e-9, "{i}");
    assert!(i.cross(&n).norm() < 1e-12);
    // The force command is then F_d + K_P F_e + integral_max along n.
    let mut tau = [0.0; 6];
    core.output(&u, 0.001, &mut tau);
    let f = Vector3::new(tau[0], tau[1], tau[2]);
    assert!((f - n * (10.0 + 0.1 * 8.0 + gains.integral_max)).norm() < 1e-9, "{f}");
    // Tangential force errors (friction) are not integrated.
    let before = core.integral();
    u.f_c = -n * 10.0 + Vector3::x() * 4.0;
    core.update(&u, 1.0);
    assert!((core.integral() - before).norm() < 1e-12);
}

#[test]
fn tank_scales_only_the_spring() {
    let m = Matrix6::from_diagonal(&Vector6::new(2.0, 2.0, 2.0, 0.1, 0.1, 0.1));
    let mut core = HybridCore::new(6, no_posture(), None);
    let mut u = base_input(&I6, m.as_slice(), &[0.0; 6], &[0.0; 6]);
    u.p_ref = Vector3::new(0.02, 0.0, 0.0);
    u.v = Vector3::new(0.1, 0.0, 0.0);
    let mut tau1 = [0.0; 6];
    let full = core.output(&u, 0.001, &mut tau1);
    u.tank = 0.5;
    let mut tau2 = [0.0; 6];
    let half = core.output(&u, 0.001, &mut tau2);
    let damper = -2.0 * (2500.0f64 * 2.0).sqrt() * 0.1;
    assert!((tau1[0] - (50.0 + damper)).abs() < 1e-9);
    assert!((tau2[0] - (25.0 + damper)).abs() < 1e-9);
    assert!((half.p_var_now - full.p_var_now / 2.0).abs() < 1e-12);
    assert_eq!(half.p_diss_now, full.p_diss_now);
    // For a fixed reference P_var is the power the spring delivers to the robot, v·F.
    assert!((full.p_var_now - 0.1 * 50.0).abs() < 1e-12);
}

#[test]
fn reported_powers_are_the_work_of_the_held_forces() {
    // Fixed reference, J = I, Λ = M: after one tick of motion (Δp, Δθ), P_var is the
    // work the spring held over that tick did on the body, over dt; P_diss that of the damper.
    let m = Matrix6::from_diagonal(&Vector6::new(2.0, 2.0, 2.0, 0.1, 0.1, 0.1));
    let mut core = HybridCore::new(6, no_posture(), None);
    let mut u = base_input(&I6, m.as_slice(), &[0.0; 6], &[0.0; 6]);
    let (_, down) = tilted(0.0);
    let q0 = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.2) * down;
    u.quat = q0;
    core.update(&u, 0.001); // latch the yaw reference and commit nothing yet
    u.p_ref = Vector3::new(0.02, -0.01, 0.0);
    u.v = Vector3::new(0.1, 0.05, 0.0);
    u.w = Vector3::new(0.0, 0.3, 0.0);
    let mut tau = [0.0; 6];
    let first = core.output(&u, 0.001, &mut tau);
    assert_eq!((first.p_var, first.p_diss), (0.0, 0.0), "no held force before the first output");
    core.update(&u, 0.001);
    let held = first.wrench;
    let spring = {
        let x = first.x_err;
        Vector6::new(2500.0 * x[0], 2500.0 * x[1], 0.0, 100.0 * x[3], 100.0 * x[4], 100.0 * x[5])
    };
    let damper = held - spring;
    // Move by Δp and rotate by Δθ about y.
    let dt = 0.001;
    let dp = Vector3::new(0.0001, 0.00005, 0.0);
    let dth = Vector3::new(0.0, 0.0003, 0.0);
    u.p += dp;
    u.quat = UnitQuaternion::from_scaled_axis(dth) * u.quat;
    let out = core.output(&u, dt, &mut tau);
    let dx = Vector6::new(dp[0], dp[1], dp[2], dth[0], dth[1], dth[2]);
    assert!((out.p_var - dx.dot(&spring) / dt).abs() < 1e-9, "{} vs {}", out.p_var, dx.dot(&spring) / dt);
    assert!((out.p_diss + dx.dot(&damper) / dt).abs() < 1e-9, "{} vs {}", out.p_diss, -dx.dot(&damper) / dt);
    assert!(out.p_var > 0.0 && out.p_diss > 0.0);
}

#[test]
fn out_of_contact_every_axis_is_position_controlled_and_the_force_pushes_against_it() {
    let (n, quat) = tilted(20.0);
    let mut core = HybridCore::new(6, no_posture(), None);
    let mut u = base_input(&I6, &I6, &[0.0; 6], &[0.0; 6]);
    u.n_c = n;
    u.r = task_rotation(&n);
    u.quat = quat;
    // No contact force: an error along the normal is corrected (U = I, Λ = I: k_T times it).
    u.p_ref = n * 0.01;
    let mut tau = [0.0; 6];
    core.output(&u, 0.001, &mut tau);
    let f = Vector3::new(tau[0], tau[1], tau[2]);
    assert!((f - n * (2500.0 * 0.01)).norm() < 1e-9, "{f}");
    // A demanded force adds its normal part as a feed-forward against that spring, no PI.
    u.p_ref = Vector3::zeros();
    u.f_ref = n * 10.0 + Vector3::x() * 3.0;
    let mut core = HybridCore::new(6, no_posture(), None);
    core.output(&u, 0.001, &mut tau);
    let f = Vector3::new(tau[0], tau[1], tau[2]);
    assert!((f - n * n.dot(&u.f_ref)).norm() < 1e-9, "{f}");
}

#[test]
fn sensor_noise_does_not_switch_the_contact_mode() {
    // Out of contact, F_c is noise of 0.5 N per axis (|F_c| >= 0.5 N on most ticks): the
    // low-passed force stays under contact_force, so U = I and the integral does not move.
    let (n, quat) = tilted(0.0);
    let mut core = HybridCore::new(6, no_posture(), None);
    let mut u = base_input(&I6, &I6, &[0.0; 6], &[0.0; 6]);
    u.n_c = n;
    u.r = task_rotation(&n);
    u.quat = quat;
    u.f_ref = n * 10.0;
    u.p_ref = n * 0.01;
    let mut seed = 12345u64;
    let mut uniform = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut raw_on = 0;
    let mut tau = [0.0; 6];
    core.output(&u, 0.001, &mut tau); // the low-pass starts at the first sample: no contact
    core.update(&u, 0.001);
    for _ in 0..2000 {
        // Sum of 12 uniforms: approximately normal, std 1.
        let mut g = || (0..12).map(|_| uniform()).sum::<f64>() - 6.0;
        u.f_c = Vector3::new(g(), g(), g()) * 0.5;
        raw_on += usize::from(u.f_c.norm() >= 0.5);
        core.output(&u, 0.001, &mut tau);
        // Position control along the normal: k_T 0.01 m plus the force feed-forward.
        let f = Vector3::new(tau[0], tau[1], tau[2]);
        assert!((f - n * (25.0 + 10.0)).norm() < 1e-9, "{f}");
        core.update(&u, 0.001);
    }
    assert!(raw_on > 1000, "{raw_on}");
    assert_eq!(core.integral(), Vector3::zeros());
}

#[test]
fn decoupled_normal_force_ignores_the_motion_and_the_friction() {
    // A point mass with coupled inertia (Λ not diagonal): the normal contact force that keeps
    // the normal acceleration zero, -ñ·A W / ñ·A ñ, is eq. (20)'s F_d whatever the in-plane
    // spring, damper and tangential friction.
    let (n, quat) = tilted(0.0);
    let a = Matrix6::from_fn(|r, c| {
        if r == c {
            1.0
        } else if r < 3 && c < 3 {
            0.3
        } else {
            0.05
        }
    });
    let m = a * a.transpose() + Matrix6::identity(); // J = I: M = Λ
    let gains = HybridGains { k_p: 0.0, k_i: 0.0, joint_friction: 0.4, ..no_posture() };
    let mut core = HybridCore::new(6, gains, None);
    let mut u = base_input(&I6, m.as_slice(), &[0.0; 6], &[0.0; 6]);
    u.n_c = n;
    u.r = task_rotation(&n);
    u.quat = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), 0.1) * quat; // an orientation error
    u.p_ref = Vector3::new(0.01, -0.004, 0.0);
    u.v = Vector3::new(0.05, 0.02, 0.0);
    u.f_ref = n * 10.0;
    u.f_c = -n * 10.0 + Vector3::new(-1.5, 0.7, 0.0); // pressing 10 N, with friction
                                                      // The observer's estimate: friction, a moment (of the person's hand), and the normal
                                                      // contact force, which the decoupling leaves alone.
    u.f_ext = Vector6::new(-1.5, 0.7, 10.0, 0.2, -0.1, 0.05);
    let qdot = [0.05, 0.02, 0.0, 0.1, -0.2, 0.3];
    u.qdot = &qdot;
    let mut tau = [0.0; 6];
    core.output(&u, 0.001, &mut tau);
    let w = Vector6::from_column_slice(&tau);
    // External wrench but the normal contact force, and the joint friction (J = I).
    let ext = Vector6::new(-1.5, 0.7, 0.0, 0.2, -0.1, 0.05) - Vector6::from_column_slice(&qdot) * 0.4;
    let a_inv = m.try_inverse().unwrap();
    let nn = Vector6::new(n[0], n[1], n[2], 0.0, 0.0, 0.0);
    let press = (nn.transpose() * a_inv * (w + ext))[0] / (nn.transpose() * a_inv * nn)[0];
    assert!((press - 10.0).abs() < 1e-9, "press {press}");
    // Without the decoupling (the Cartesian U of eq. (21)) it would press otherwise.
    let mut w_plain = w;
    w_plain.fixed_rows_mut::<3>(0).copy_from(&(plane_projector(&u.r) * w.fixed_rows::<3>(0) + n * 10.0));
    let press_plain = (nn.transpose() * a_inv * (w_plain + ext))[0] / (nn.transpose() * a_inv * nn)[0];
    assert!((press_plain - 10.0).abs() > 0.1, "{press_plain}");
}
