//! The sweep's criteria, computed online while a scenario runs (never from its recording).
//!
//! [`Probe`] is the seam between the sweep and whatever measures a run: it sees the
//! simulation after each tick and returns named metric values at the end. [`PaperProbe`] is
//! the paper's claims as `tests/wipe.rs` and `tests/rotating_surface.rs` measure them, from
//! the script's events (the person's `phase`, contact, kappa), sampled at the recording's
//! rate (every 10th tick), with buffers sized at start-up. The normal force is the true
//! contact force `robot.F_contact` (the sensor's `ft.F_c` without its noise: with a noisy
//! sensor the criteria judge what the tool does, not what the sensor reads).
//!
//! # The demonstration's start
//! `t_demo`, from which the first demonstration's periods are counted (`periods_to_kappa99`,
//! `omega_err_pct` from 5 periods on, the demonstrated force from 2 periods on), is when the
//! person starts to *move*: the first sample in the person's phase 1 whose intended point
//! `operator.target` is not held, that is differs from the next sample's (in phase 1) and from
//! the previous sample's if that one is in phase 1 too. A `grab` step (phase 1 as well) holds
//! the intended point still: a person holding the tool still
//! in contact for 6 s before demonstrating (`hold_still_6.0s`) has demonstrated nothing yet
//! (the paper counts "periods of demonstration", Section III). Without such a hold this is the
//! first sample of phase 1, as `tests/wipe.rs` and `tests/variants.rs` take it (the target
//! moves from the demonstration's first tick on).
//!
//! # The path the robot is judged against
//! `path_mm` is the robot's autonomous path against the path the tool followed during the last
//! two demonstrated periods (`robot.p`): the demonstrated trajectory `p` the DMP learns
//! (eq. (15)) and that `p'_d` approximates (Section II; Fig. 4a overlays them). The simulated
//! person's *intended* path (`operator.target`) is not what the robot was shown: the hand, a
//! spring-damper, lags it by an amount that grows with speed and load (4.7 mm from the
//! intended circle on the 2 s circle, 4.2 mm on the far table's ellipse and the 2.5 s
//! figure-8), which the robot can neither see nor correct. `path_target_mm` reports the
//! robot against the intended path too (the figure `tests/wipe.rs` checks), `demo_lag_mm`
//! the demonstrated path against the intended one.

use nalgebra::Vector3;
use pa_graph_engine::Simulation;
use std::ops::Range;

/// A named metric of one run: `None` if what it measures never happened (an event missing).
#[derive(Clone, Debug, PartialEq)]
pub struct MetricValue {
    /// Metric name (a column of the sweep's table).
    pub name: &'static str,
    /// Its value, or `None`.
    pub value: Option<f64>,
}

/// Measures a run online.
pub trait Probe {
    /// Called after every tick.
    fn observe(&mut self, sim: &Simulation);
    /// The metrics at the end of the run.
    fn metrics(&self) -> Vec<MetricValue>;
}

/// Every metric [`PaperProbe`] reports, in table order, with what it measures.
pub const METRICS: [(&str, &str); 27] = [
    ("t_demo", "s: start of the first demonstration: the person's first motion in phase 1 (module docs)"),
    ("periods_to_kappa99", "kappa rising through 0.99 after the demonstration's start, in periods"),
    ("omega_err_pct", "%: worst |Omega - 2 pi / period| from 5 periods on (or the takeover, if sooner) to the end of the first autonomous phase"),
    ("alone_s", "s: length of the judged autonomous window (let-go + 1 s to its end)"),
    ("path_mm", "mm RMS: autonomous tip path from the tool's path over the last two demonstrated periods"),
    ("force_rms", "N RMS: -F_c.n - F_d.n while alone"),
    ("force_mean_diff", "N: |mean -F_c.n alone - mean during the demonstration (from 2 periods on)|"),
    ("fh_err", "N RMS: estimated against true operator force, whole run"),
    ("grab_drop_s", "s: from the grab (phase 1 after the let-go) to kappa <= 0.1"),
    ("periods2_to_kappa99", "grab to kappa >= 0.99 again, in periods of the second pattern"),
    ("omega2_err_pct", "%: |Omega - 2 pi / period2| when kappa reaches 0.99 again"),
    ("normal_err_1s", "deg: n_c from the true normal 1 s after contact is found again after a pause"),
    ("plane_mm", "mm RMS: tip from the (rotated) plane from 2 s after that contact"),
    ("kappa_min_pause", "min kappa from the pause on"),
    ("impact_n", "N: largest -F_c.n within 2 s of contact found again after a pause"),
    ("t_takeover", "s: first kappa >= 0.99"),
    ("normal_err_auto", "deg: worst n_c from the true normal from the takeover on"),
    ("force_rms_auto", "N RMS: -F_c.n - F_d.n from the takeover on"),
    ("depth_mm", "mm RMS: tip from the moving plane from the takeover on"),
    ("kappa_min_auto", "min kappa from the takeover on"),
    ("press_min", "N: min -F_c.n after the first contact, outside pauses"),
    ("contact_losses", "times contact was lost after the first contact, outside pauses"),
    ("limit_hits", "samples with a joint at its limit"),
    ("omega_final_err_pct", "%: |Omega - 2 pi / period| of the last pattern at the end"),
    ("kappa_before_demo", "max kappa before the demonstration starts (a takeover with nothing learned)"),
    ("path_target_mm", "mm RMS: autonomous tip path from the person's intended path (target) over the same periods"),
    ("demo_lag_mm", "mm RMS: the demonstrated tool path from the person's intended path (the hand's own lag)"),
];

/// Samples per second the probe looks at (every 10th tick at 1 kHz, as the recording).
const EVERY: u64 = 10;

/// Slots of one signal in the simulation's buffer.
struct Slot(Range<usize>);

impl Slot {
    fn find(sim: &Simulation, signal: &str) -> Result<Self, String> {
        let (b, p) = signal.split_once('.').ok_or_else(|| format!("bad signal {signal}"))?;
        let d = sim.diagram();
        let bi = d.block_index(b).ok_or_else(|| format!("the sweep's criteria need block `{b}` ({signal})"))?;
        let pi = d.blocks[bi]
            .outputs
            .iter()
            .position(|o| o.name == p)
            .ok_or_else(|| format!("the sweep's criteria need output `{signal}`"))?;
        Ok(Self(sim.signal_range(bi, pi)))
    }
    fn f(&self, s: &[f64]) -> f64 {
        s[self.0.start]
    }
    fn v3(&self, s: &[f64]) -> Vector3<f64> {
        Vector3::from_column_slice(&s[self.0.clone()])
    }
}

/// The signals the paper's criteria read.
struct Slots {
    phase: Slot,
    kappa: Slot,
    omega: Slot,
    target: Slot,
    p: Slot,
    f_c: Slot,
    n: Slot,
    point: Slot,
    f_d: Slot,
    n_c: Slot,
    contact: Slot,
    fh_est: Slot,
    fh_true: Slot,
    limit: Slot,
}

/// Running sum of squares, sum and count.
#[derive(Default, Clone, Copy)]
struct Acc {
    sq: f64,
    sum: f64,
    n: usize,
}

impl Acc {
    fn add(&mut self, x: f64) {
        self.sq += x * x;
        self.sum += x;
        self.n += 1;
    }
    fn rms(&self) -> Option<f64> {
        (self.n > 0).then(|| (self.sq / self.n as f64).sqrt())
    }
    fn mean(&self) -> Option<f64> {
        (self.n > 0).then(|| self.sum / self.n as f64)
    }
}

fn max_opt(m: &mut Option<f64>, x: f64) {
    *m = Some(m.map_or(x, |v| v.max(x)));
}

fn min_opt(m: &mut Option<f64>, x: f64) {
    *m = Some(m.map_or(x, |v| v.min(x)));
}

fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    (a.dot(b) / (a.norm() * b.norm())).clamp(-1.0, 1.0).acos().to_degrees()
}

/// Distance from `p` to the closed polyline through `path` (as tests/common/metrics.rs).
fn distance_to_path(p: &Vector3<f64>, path: &[Vector3<f64>]) -> f64 {
    let mut best = f64::INFINITY;
    for (i, a) in path.iter().enumerate() {
        let b = &path[(i + 1) % path.len()];
        let ab = b - a;
        let s = if ab.norm_squared() > 0.0 { ((p - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
        best = best.min((p - (a + ab * s)).norm());
    }
    best
}

/// What the demonstration's start is decided on, one sample late (module docs).
#[derive(Clone, Copy)]
struct Sample {
    t: f64,
    target: Vector3<f64>,
    phase: f64,
    kappa: f64,
    p: Vector3<f64>,
}

/// The paper's claims, measured online (see [`METRICS`]).
pub struct PaperProbe {
    s: Slots,
    dt: f64,
    /// Period of the first demonstrated pattern, and of the second (after a grab).
    period: f64,
    period2: Option<f64>,
    // events (s)
    t_demo: Option<f64>,
    t_alone: Option<f64>,
    seg_end: Option<f64>,
    t_grab: Option<f64>,
    t_drop: Option<f64>,
    t_8: Option<f64>,
    t_99: Option<f64>,
    /// kappa was seen below 0.99 after the demonstration's start (t_99 is a rise through 0.99).
    below_99: bool,
    /// Largest kappa before the demonstration starts.
    kappa_before_demo: f64,
    /// While the demonstration's start is looked for: the previous sample, the target and
    /// phase of the one before it, and the largest kappa before the previous sample.
    prev: Option<Sample>,
    prev2: Option<(Vector3<f64>, f64)>,
    kappa_before_prev: f64,
    t_pause: Option<f64>,
    t_lost: Option<f64>,
    t_contact: Option<f64>,
    first_contact: bool,
    was_contact: bool,
    // the last two demonstrated periods of the tool's path and of the target, rings
    ring: Vec<Vector3<f64>>,
    ring_target: Vec<Vector3<f64>>,
    ring_next: usize,
    ring_full: bool,
    demo_path: Vec<Vector3<f64>>,
    demo_target: Vec<Vector3<f64>>,
    // accumulators
    omega_err: Option<f64>,
    path: Acc,
    path_target: Acc,
    demo_lag: Option<f64>,
    force: Acc,
    press_alone: Acc,
    press_demo: Acc,
    fh: Acc,
    omega2_err: Option<f64>,
    normal_err_1s: Option<f64>,
    plane: Acc,
    kappa_min_pause: Option<f64>,
    impact: Option<f64>,
    normal_err_auto: Option<f64>,
    force_auto: Acc,
    depth: Acc,
    kappa_min_auto: Option<f64>,
    press_min: Option<f64>,
    contact_losses: usize,
    limit_hits: usize,
    last_omega: f64,
}

impl PaperProbe {
    /// A probe for `sim`, whose first pattern has `period` (s) and the one demonstrated after
    /// a grab `period2`; errors if a signal the criteria read is not in the diagram.
    pub fn new(sim: &Simulation, period: f64, period2: Option<f64>) -> Result<Self, String> {
        let f = |s: &str| Slot::find(sim, s);
        let s = Slots {
            phase: f("operator.phase")?,
            kappa: f("kappa.kappa")?,
            omega: f("frequency.Omega")?,
            target: f("operator.target")?,
            p: f("robot.p")?,
            f_c: f("robot.F_contact")?,
            n: f("surface.normal")?,
            point: f("surface.point")?,
            f_d: f("rotation.F_d")?,
            n_c: f("normal.n_c")?,
            contact: f("normal.contact")?,
            fh_est: f("observer.F_h")?,
            fh_true: f("operator.F_h")?,
            limit: f("robot.limit")?,
        };
        if !(period.is_finite() && period > 0.0) {
            return Err(format!("period must be > 0 s, got {period}"));
        }
        let dt = 1.0 / sim.diagram().rate_hz;
        let ring_len = (2.0 * period / (dt * EVERY as f64)).round() as usize + 1;
        Ok(Self {
            s,
            dt,
            period,
            period2,
            t_demo: None,
            t_alone: None,
            seg_end: None,
            t_grab: None,
            t_drop: None,
            t_8: None,
            t_99: None,
            below_99: false,
            kappa_before_demo: 0.0,
            prev: None,
            prev2: None,
            kappa_before_prev: 0.0,
            t_pause: None,
            t_lost: None,
            t_contact: None,
            first_contact: false,
            was_contact: false,
            ring: vec![Vector3::zeros(); ring_len],
            ring_target: vec![Vector3::zeros(); ring_len],
            ring_next: 0,
            ring_full: false,
            demo_path: Vec::with_capacity(ring_len),
            demo_target: Vec::with_capacity(ring_len),
            omega_err: None,
            path: Acc::default(),
            path_target: Acc::default(),
            demo_lag: None,
            force: Acc::default(),
            press_alone: Acc::default(),
            press_demo: Acc::default(),
            fh: Acc::default(),
            omega2_err: None,
            normal_err_1s: None,
            plane: Acc::default(),
            kappa_min_pause: None,
            impact: None,
            normal_err_auto: None,
            force_auto: Acc::default(),
            depth: Acc::default(),
            kappa_min_auto: None,
            press_min: None,
            contact_losses: 0,
            limit_hits: 0,
            last_omega: 0.0,
        })
    }

    /// One sample at time `t` of the signal buffer `x`.
    fn sample(&mut self, t: f64, x: &[f64]) {
        let s = &self.s;
        let (phase, kappa, omega) = (s.phase.f(x), s.kappa.f(x), s.omega.f(x));
        let (n, f_c) = (s.n.v3(x), s.f_c.v3(x));
        let press = -f_c.dot(&n);
        let desired = s.f_d.v3(x).dot(&n);
        let contact = s.contact.f(x) > 0.5;
        let (target, p, point, n_c) = (s.target.v3(x), s.p.v3(x), s.point.v3(x), s.n_c.v3(x));
        let fh_err = (s.fh_est.v3(x) - s.fh_true.v3(x)).norm();
        let limit = s.limit.f(x) > 0.5;
        let w = std::f64::consts::TAU / self.period;
        self.last_omega = omega;
        self.fh.add(fh_err);
        if limit {
            self.limit_hits += 1;
        }

        // The script's events. The demonstration starts at the sample before the intended
        // point first moves in phase 1 (module docs): that sample's target and tip start the
        // rings, and kappa before it is the largest before the demonstration.
        if self.t_demo.is_none() {
            if let Some(s) = self.prev {
                // `s`, the previous sample, moves: in phase 1, its target differs from this
                // sample's (in phase 1) and from the one before it (if that was in phase 1).
                let held_before = self.prev2.is_some_and(|(tg, ph)| ph == 1.0 && tg == s.target);
                if s.phase == 1.0 && phase == 1.0 && target != s.target && !held_before {
                    self.t_demo = Some(s.t);
                    self.kappa_before_demo = self.kappa_before_prev;
                    self.below_99 |= s.kappa < 0.99;
                    self.push_ring(s.p, s.target);
                }
            }
            if self.t_demo.is_none() {
                if let Some(s) = self.prev {
                    self.kappa_before_prev = self.kappa_before_prev.max(s.kappa);
                    self.prev2 = Some((s.target, s.phase));
                }
                self.kappa_before_demo = self.kappa_before_prev.max(kappa);
                self.prev = Some(Sample { t, target, phase, kappa, p });
            }
        }
        // The demonstrated tool path and target up to and including the let-go's sample.
        if self.t_demo.is_some() && self.t_alone.is_none() {
            self.push_ring(p, target);
        }
        if self.t_demo.is_some() && self.t_alone.is_none() && phase == 2.0 {
            self.t_alone = Some(t);
            self.freeze_demo_path();
        }
        if self.t_alone.is_some() && self.seg_end.is_none() && phase != 2.0 {
            self.seg_end = Some(t);
            if phase == 1.0 {
                self.t_grab = Some(t);
            }
        }
        if self.t_pause.is_none() && phase == 3.0 {
            self.t_pause = Some(t);
        }

        // The first demonstration and the autonomous phase after it.
        if let Some(t_demo) = self.t_demo {
            // A rise through 0.99: a kappa already at 1 when the demonstration starts (risen
            // during the approach, nothing learned) is not a takeover.
            self.below_99 |= kappa < 0.99;
            if self.t_99.is_none() && self.below_99 && kappa >= 0.99 {
                self.t_99 = Some(t);
            }
            // From 5 periods on, or from the takeover if it came first (Omega is frozen there,
            // and a first demonstration of a slow pattern followed by a short let-go may end
            // before 5 of its periods: the window would be empty).
            let from = self.t_99.map_or(t_demo + 5.0 * self.period, |t99| t99.min(t_demo + 5.0 * self.period));
            if t >= from && self.seg_end.is_none() {
                max_opt(&mut self.omega_err, 100.0 * (omega - w).abs() / w);
            }
            if self.t_alone.is_none() && t >= t_demo + 2.0 * self.period {
                self.press_demo.add(press);
            }
        }
        if let (Some(t_alone), None) = (self.t_alone, self.seg_end) {
            if t >= t_alone + 1.0 {
                if !self.demo_path.is_empty() {
                    self.path.add(distance_to_path(&p, &self.demo_path));
                    self.path_target.add(distance_to_path(&p, &self.demo_target));
                }
                self.force.add(press - desired);
                self.press_alone.add(press);
            }
        }

        // The grab and the second pattern.
        if self.t_grab.is_some() {
            if self.t_drop.is_none() && kappa <= 0.1 {
                self.t_drop = Some(t);
            }
            if self.t_drop.is_some() && self.t_8.is_none() && kappa >= 0.99 {
                self.t_8 = Some(t);
                if let Some(p2) = self.period2 {
                    let w2 = std::f64::consts::TAU / p2;
                    self.omega2_err = Some(100.0 * (omega - w2).abs() / w2);
                }
            }
        }

        // The pause: lift-off, contact found again, the rotated plane.
        let paused = phase == 3.0;
        if self.t_pause.is_some() {
            min_opt(&mut self.kappa_min_pause, kappa);
            if self.t_lost.is_none() && !contact {
                self.t_lost = Some(t);
            }
            if self.t_lost.is_some() && self.t_contact.is_none() && contact {
                self.t_contact = Some(t);
            }
            if let Some(tc) = self.t_contact {
                if self.normal_err_1s.is_none() && t >= tc + 1.0 {
                    self.normal_err_1s = Some(angle_deg(&n_c, &n));
                }
                if t >= tc + 2.0 {
                    self.plane.add((p - point).dot(&n));
                }
                if t <= tc + 2.0 {
                    max_opt(&mut self.impact, press);
                }
            }
        }

        // From the takeover on (Experiment 2's criteria).
        if self.first_contact && !paused && self.t_pause.is_none() {
            min_opt(&mut self.press_min, press);
            if self.was_contact && !contact {
                self.contact_losses += 1;
            }
        }
        if self.t_99.is_some() {
            max_opt(&mut self.normal_err_auto, angle_deg(&n_c, &n));
            self.force_auto.add(press - desired);
            self.depth.add((p - point).dot(&n));
            min_opt(&mut self.kappa_min_auto, kappa);
        }
        self.first_contact |= contact;
        self.was_contact = contact;
    }

    /// One demonstrated sample of the tool's path and the intended point into the rings.
    fn push_ring(&mut self, p: Vector3<f64>, target: Vector3<f64>) {
        self.ring[self.ring_next] = p;
        self.ring_target[self.ring_next] = target;
        self.ring_next = (self.ring_next + 1) % self.ring.len();
        self.ring_full |= self.ring_next == 0;
    }

    /// The rings' last two periods, oldest first, and the demonstration's own lag.
    fn freeze_demo_path(&mut self) {
        let n = self.ring.len();
        let (start, len) = if self.ring_full { (self.ring_next, n) } else { (0, self.ring_next) };
        for i in 0..len {
            let k = (start + i) % n;
            self.demo_path.push(self.ring[k]);
            self.demo_target.push(self.ring_target[k]);
        }
        let mut lag = Acc::default();
        for q in &self.demo_path {
            lag.add(distance_to_path(q, &self.demo_target));
        }
        self.demo_lag = lag.rms().map(|m| m * 1e3);
    }
}

impl Probe for PaperProbe {
    fn observe(&mut self, sim: &Simulation) {
        let tick = sim.tick_index() - 1;
        if tick.is_multiple_of(EVERY) {
            self.sample(tick as f64 * self.dt, sim.signals());
        }
    }

    fn metrics(&self) -> Vec<MetricValue> {
        let periods = |t: Option<f64>, from: Option<f64>, p: Option<f64>| match (t, from, p) {
            (Some(t), Some(f), Some(p)) => Some((t - f) / p),
            _ => None,
        };
        let last_period = self.t_grab.and(self.period2).unwrap_or(self.period);
        let w_last = std::f64::consts::TAU / last_period;
        let alone_s = match (self.t_alone, self.seg_end) {
            // Rounded to the microsecond: both are tick times, and their difference in floating
            // point put a 6 s let-go's 5 s window at 4.999999999 or 5.000000001 by the start time.
            (Some(a), Some(e)) => Some(((e - a - 1.0) * 1e6).round() / 1e6),
            (Some(_), None) => Some(self.force.n as f64 * self.dt * EVERY as f64),
            _ => None,
        };
        let mean_diff = match (self.press_alone.mean(), self.press_demo.mean()) {
            (Some(a), Some(d)) => Some((a - d).abs()),
            _ => None,
        };
        let values = [
            self.t_demo,
            periods(self.t_99, self.t_demo, Some(self.period)),
            self.omega_err,
            alone_s,
            self.path.rms().map(|m| m * 1e3),
            self.force.rms(),
            mean_diff,
            self.fh.rms(),
            match (self.t_grab, self.t_drop) {
                (Some(g), Some(d)) => Some(d - g),
                _ => None,
            },
            periods(self.t_8, self.t_grab, self.period2),
            self.omega2_err,
            self.normal_err_1s,
            self.plane.rms().map(|m| m * 1e3),
            self.kappa_min_pause,
            self.impact,
            self.t_99,
            self.normal_err_auto,
            self.force_auto.rms(),
            self.depth.rms().map(|m| m * 1e3),
            self.kappa_min_auto,
            self.press_min,
            Some(self.contact_losses as f64),
            Some(self.limit_hits as f64),
            Some(100.0 * (self.last_omega - w_last).abs() / w_last),
            Some(self.kappa_before_demo),
            self.path_target.rms().map(|m| m * 1e3),
            self.demo_lag,
        ];
        METRICS.iter().zip(values).map(|(&(name, _), value)| MetricValue { name, value }).collect()
    }
}
