//! Experiment 1 of the paper end to end (diagrams/wipe.yaml), checked from the recording
//! only: learning the circle, taking over, the grab and the figure-8, the pause, and the
//! surface rotated by 40 degrees.

mod common;

use common::metrics::{angle_deg, mean, path_rms, rms, rotate_path, Run};
use pa_graph_engine::record;
use std::f64::consts::TAU;

/// The script's periods (s): circle, then figure-8.
const T_CIRCLE: f64 = 3.0;
const T_EIGHT: f64 = 4.0;

/// Runs wipe.yaml once and returns its recording.
pub fn run_wipe(set: &[&str]) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let path = common::run_recorded("diagrams/wipe.yaml", set, dir.path(), None);
    Run { rec: record::read(&path).unwrap() }
}

#[test]
fn experiment_1_learns_takes_over_and_adapts_to_the_rotated_surface() {
    let r = run_wipe(&[]);
    let end = *r.s("/kappa/kappa").times.last().unwrap();
    // The script's events, from the person's phase (0 approach, 1 demonstrate, 2 let go, 3 pause).
    let t_demo = r.first("/operator/phase", 0.0, |p| p == 1.0).expect("a demonstration");
    let t_alone = r.first("/operator/phase", t_demo, |p| p == 2.0).expect("let go");
    let t_grab = r.first("/operator/phase", t_alone, |p| p == 1.0).expect("grab");
    let t_alone8 = r.first("/operator/phase", t_grab, |p| p == 2.0).expect("let go after the figure-8");
    let t_pause = r.first("/operator/phase", t_alone8, |p| p == 3.0).expect("pause");
    let t_lost = r.first("/normal/contact", t_pause, |c| c == 0.0).expect("lift-off");
    let t_contact = r.first("/normal/contact", t_lost, |c| c == 1.0).expect("contact found again");
    eprintln!("events: demo {t_demo:.2} alone {t_alone:.2} grab {t_grab:.2} alone {t_alone8:.2} pause {t_pause:.2} contact {t_contact:.2} end {end:.2}");

    // Omega within 3 % of the circle's frequency from 5 periods on; never set by the idle z axis.
    let w_circle = TAU / T_CIRCLE;
    let mut worst: f64 = 0.0;
    for t in r.times("/frequency/Omega", t_demo + 5.0 * T_CIRCLE, t_grab) {
        worst = worst.max((r.f("/frequency/Omega", t) - w_circle).abs() / w_circle);
    }
    eprintln!("Omega: worst relative error {:.4} from 5 periods on", worst);
    assert!(worst < 0.03, "Omega off by {worst}");
    for t in r.times("/frequency/Omega", t_demo + 5.0 * T_CIRCLE, end) {
        // Eq. (9) with the extractor's floor of 0.1 rad/s on each omega_i, on the omega_i it
        // takes (each oscillator's mean over one of its periods, `frequency.omega_used`).
        let (o, w) = (r.f("/frequency/Omega", t), r.at("/frequency/omega_used", t));
        let moving = w[0].min(w[1]).max(0.1);
        assert!((o - moving).abs() <= 1e-3 * moving, "t = {t}: Omega {o} is not from the moving axes {w:?}");
    }
    for t in r.times("/frequency/Omega", t_demo + 5.0 * T_CIRCLE, t_grab) {
        // ... which, once the circle is learned, are the oscillators' own within 1 %.
        let (w, osc) = (r.at("/frequency/omega_used", t), r.at("/oscillators/omega", t));
        for i in 0..2 {
            assert!(
                (w[i] - osc[i]).abs() <= 0.01 * osc[i],
                "t = {t}: omega_used {w:?} far from the oscillators' {osc:?}"
            );
        }
    }

    // kappa reaches 0.99 within 8 periods of the demonstration's start.
    let t_99 = r.first("/kappa/kappa", t_demo, |k| k >= 0.99).expect("kappa reaches 0.99");
    eprintln!("kappa 0.99 after {:.2} s = {:.2} periods", t_99 - t_demo, (t_99 - t_demo) / T_CIRCLE);
    assert!(t_99 - t_demo <= 8.0 * T_CIRCLE);

    // On its own: the path within 5 mm RMS of the demonstrated one, the force within 1 N RMS of
    // the desired, and its mean within 1 N of the demonstrated mean.
    let demonstrated = r.points("/operator/target", t_alone - 2.0 * T_CIRCLE, t_alone);
    let alone = r.points("/robot/p", t_alone + 1.0, t_grab);
    let path_err = path_rms(&alone, &demonstrated);
    let normal_force = |t: f64| -r.v3("/ft/F_c", t).dot(&r.v3("/surface/normal", t));
    let desired_force = |t: f64| r.v3("/rotation/F_d", t).dot(&r.v3("/surface/normal", t));
    let ts_alone = r.times("/ft/F_c", t_alone + 1.0, t_grab);
    let force_err = rms(&ts_alone.iter().map(|&t| normal_force(t) - desired_force(t)).collect::<Vec<_>>());
    let mean_alone = mean(&ts_alone.iter().map(|&t| normal_force(t)).collect::<Vec<_>>());
    let ts_demo = r.times("/ft/F_c", t_demo + 2.0 * T_CIRCLE, t_alone);
    let mean_demo = mean(&ts_demo.iter().map(|&t| normal_force(t)).collect::<Vec<_>>());
    eprintln!("alone: path {:.2} mm RMS, force error {force_err:.3} N RMS, mean force {mean_alone:.2} N (demonstrated {mean_demo:.2} N)", path_err * 1e3);
    assert!(path_err < 5e-3);
    assert!(force_err < 1.0);
    assert!((mean_alone - mean_demo).abs() < 1.0);

    // The grab: kappa from >= 0.99 to <= 0.1 within 1 s; the figure-8 taken over within 4 of
    // its periods (issue #9; the paper: 2-3), with Omega at its fundamental.
    let k_before = r.f("/kappa/kappa", t_grab - 0.02);
    let t_drop = r.first("/kappa/kappa", t_grab, |k| k <= 0.1).expect("kappa drops");
    eprintln!("grab: kappa {k_before:.3} -> 0.1 in {:.3} s", t_drop - t_grab);
    assert!(k_before >= 0.99 && t_drop - t_grab <= 1.0);
    let t_8 = r.first("/kappa/kappa", t_drop, |k| k >= 0.99).expect("figure-8 taken over");
    let w_eight = TAU / T_EIGHT;
    let omega_8 = r.f("/frequency/Omega", t_8);
    eprintln!(
        "figure-8: kappa 0.99 after {:.2} periods, Omega {omega_8:.4} (fundamental {w_eight:.4})",
        (t_8 - t_grab) / T_EIGHT
    );
    // 6 periods until the DMP's anchor was held (4.45 then), 5 until eq. (9)'s Omega was
    // corrected after the grab (`reseeded_frequency`: 3.72)
    assert!(t_8 - t_grab <= 4.0 * T_EIGHT);
    assert!((omega_8 - w_eight).abs() / w_eight < 0.03);

    // The pause keeps kappa and everything learned: frozen bit for bit while the task is held.
    let (h0, h1) = (t_pause + 0.05, t_contact - 0.05);
    for topic in ["/kappa/kappa", "/frequency/Omega", "/oscillators/omega", "/dmp/p_d", "/dmp/Phi", "/force/F_d"] {
        let first = r.at(topic, h0).to_vec();
        for t in r.times(topic, h0, h1) {
            assert_eq!(r.at(topic, t), &first[..], "{topic} changed during the pause at t = {t}");
        }
    }

    // After the rotation: the normal within 2 degrees of the truth 1 s after contact, the path
    // in the rotated plane and along the rotated figure-8, kappa kept.
    let n_true = r.v3("/surface/normal", t_contact);
    let n_before = r.v3("/surface/normal", t_pause);
    let rotated = angle_deg(&n_true, &n_before);
    let err_1s = angle_deg(&r.v3("/normal/n_c", t_contact + 1.0), &n_true);
    eprintln!("rotated surface: {rotated:.1} deg; normal error 1 s after contact {err_1s:.3} deg");
    assert!((rotated - 40.0).abs() < 0.1);
    assert!(err_1s < 2.0);
    let p_t = r.v3("/surface/point", t_contact);
    let after = r.points("/robot/p", t_contact + 2.0, end);
    let plane = rms(&after.iter().map(|p| (p - p_t).dot(&n_true)).collect::<Vec<_>>());
    let eight = r.points("/robot/p", t_alone8 + 1.0, t_pause);
    let follow = path_rms(&after, &rotate_path(&eight, &n_before, &n_true, &p_t));
    eprintln!(
        "after the rotation: {:.2} mm RMS from the plane, {:.2} mm RMS from the rotated figure-8",
        plane * 1e3,
        follow * 1e3
    );
    assert!(plane < 2e-3);
    assert!(follow < 5e-3);
    let k_min = r.times("/kappa/kappa", t_pause, end).iter().map(|&t| r.f("/kappa/kappa", t)).fold(1.0, f64::min);
    assert!(k_min >= 0.99, "kappa fell to {k_min} after the pause");

    // The estimated operator force follows the true one.
    let ts = r.times("/observer/F_h", 0.0, end);
    let fh_err =
        rms(&ts.iter().map(|&t| (r.v3("/observer/F_h", t) - r.v3("/operator/F_h", t)).norm()).collect::<Vec<_>>());
    eprintln!("F_h estimate: {fh_err:.3} N RMS");
    assert!(fh_err < 1.0);
}
