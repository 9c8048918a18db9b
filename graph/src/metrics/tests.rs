//! Metrics against analytic answers, on a source block with a sine, a
//! rotating unit vector and two steps; and their located errors.

use crate::diagram::{add_criteria, load_str, Criteria, Diagram, DiagramError, ErrorKind};
use crate::metrics::Bound;
use crate::{params, Block, BlockKind, BuildCtx, Inputs, OutputPort, Outputs, ParamError, PortType, Registry};
use crate::{InputPort, Simulation, Tick};
use std::f64::consts::{PI, TAU};
use std::path::Path;

params! {
    /// Params of the test source.
    pub struct SrcParams {
        /// Amplitude of the sine.
        amp: f64 = 1.0, "1";
        /// Frequency (Hz).
        freq: f64 = 1.0, "Hz";
    }
}

/// `y = amp sin(2 pi f t)`, `v = (cos, sin, 0)(2 pi f t)`, `s1 = [t >= 0.5]`, `s2 = [t >= 1.25]`.
struct Src(SrcParams);
impl BlockKind for Src {
    const KIND: &'static str = "tsrc";
    const SUMMARY: &'static str = "test source";
    type Params = SrcParams;
    fn build(p: SrcParams, _: &BuildCtx) -> Result<Self, ParamError> {
        Ok(Self(p))
    }
}
impl Block for Src {
    fn inputs(&self) -> Vec<InputPort> {
        Vec::new()
    }
    fn outputs(&self) -> Vec<OutputPort> {
        vec![
            OutputPort::new("y", PortType::F64, "1", ""),
            OutputPort::new("v", PortType::Vec3, "1", ""),
            OutputPort::new("s1", PortType::Bool, "1", ""),
            OutputPort::new("s2", PortType::Bool, "1", ""),
        ]
    }
    fn output(&mut self, tick: &Tick, _: &Inputs, y: &mut Outputs) {
        let w = TAU * self.0.freq * tick.t;
        y.set_f64(0, self.0.amp * w.sin());
        y.set_slice(1, &[w.cos(), w.sin(), 0.0]);
        y.set_bool(2, tick.t >= 0.5 - 1e-9);
        y.set_bool(3, tick.t >= 1.25 - 1e-9);
    }
}

fn reg() -> Registry {
    let mut r = Registry::new();
    r.add::<Src>();
    r
}

/// Two periods of a 1 Hz sine of amplitude 3, at 1 kHz, with `metrics` appended.
fn diagram(metrics: &str) -> Result<Diagram, DiagramError> {
    let text =
        format!("name: m\nrate: 1000\nduration: 2\nblocks:\n  src: {{kind: tsrc, params: {{amp: 3.0}}}}\n{metrics}");
    load_str(&text, "m.yaml", Path::new("."), &reg(), &[])
}

/// Runs and returns the values by name.
fn run(metrics: &str) -> Vec<(String, Option<f64>)> {
    let mut sim = Simulation::new(diagram(metrics).unwrap_or_else(|e| panic!("{e}")));
    sim.run().unwrap();
    sim.metrics().into_iter().map(|m| (m.name, m.value)).collect()
}

fn value(metrics: &str) -> Option<f64> {
    run(metrics)[0].1
}

const DT: f64 = 1e-3;

#[test]
fn value_reducers_of_a_sine() {
    let v = run("metrics:\n  rms: {rms: src.y}\n  mean: {mean: src.y}\n  max: {max: src.y}\n  min: {min: src.y}\n  last: {final: t}\n");
    // Two whole periods sampled at 1 kHz: the discrete RMS is exactly A / sqrt 2.
    assert!((v[0].1.unwrap() - 3.0 / 2f64.sqrt()).abs() < 1e-12, "{v:?}");
    assert!(v[1].1.unwrap().abs() < 1e-12, "{v:?}");
    assert!((v[2].1.unwrap() - 3.0).abs() < 1e-12 && (v[3].1.unwrap() + 3.0).abs() < 1e-12, "{v:?}");
    assert!((v[4].1.unwrap() - (2.0 - DT)).abs() < 1e-12, "{v:?}"); // the last tick's time
}

#[test]
fn windows_and_gates_select_samples() {
    // Over the first half period the sine's mean is 2A / pi.
    let m = value("metrics:\n  m: {mean: src.y, before: 0.5}\n").unwrap();
    assert!((m - 6.0 / PI).abs() < 1e-2, "{m}");
    let m = value("metrics:\n  m: {mean: src.y, after: 1.5}\n").unwrap();
    assert!((m + 6.0 / PI).abs() < 1e-2, "{m}");
    // Gated by the sine's sign, the mean of |y| over where it is positive: also 2A / pi.
    let m = value("metrics:\n  m: {mean: src.y, when: \"src.y > 0\"}\n").unwrap();
    assert!((m - 6.0 / PI).abs() < 1e-2, "{m}");
    assert_eq!(value("metrics:\n  m: {max: src.y, when: \"src.y > 5\"}\n"), None);
    // `after` includes its tick, `before` excludes its own.
    assert_eq!(value("metrics:\n  m: {min: t, after: 0.25}\n"), Some(250.0 * DT));
    assert_eq!(value("metrics:\n  m: {max: t, before: 0.25}\n"), Some(249.0 * DT));
}

#[test]
fn times_of_events() {
    let v = run(concat!(
        "metrics:\n",
        "  step: {first_time: src.s1}\n",
        "  gated: {first_time: \"src.s1\", when: \"src.y < 0\"}\n",
        "  crossing: {first_time: \"src.y >= 1.5\"}\n",
        "  second: {first_time: \"src.y >= 1.5\", occurrence: 2}\n",
        "  third: {first_time: \"src.y >= 1.5\", occurrence: 3}\n",
        "  between: {time_between: {from: src.s1, to: src.s2}}\n",
        "  peaks: {count: \"src.y > 2.9\"}\n",
        "  positive: {duration: \"src.y > 1e-9\"}\n",
    ));
    let get = |n: &str| v.iter().find(|x| x.0 == n).unwrap().1;
    assert_eq!(get("step"), Some(500.0 * DT));
    // s1 holds from 0.5 s, the sine is negative from just after 0.5 s
    assert_eq!(get("gated"), Some(501.0 * DT));
    // 3 sin(2 pi t) >= 1.5 first at t = 1/12 s, again one period later
    let t = |x: f64| (x / DT).ceil() * DT;
    assert!((get("crossing").unwrap() - t(1.0 / 12.0)).abs() < 1e-12, "{v:?}");
    assert!((get("second").unwrap() - t(13.0 / 12.0)).abs() < 1e-12, "{v:?}");
    assert_eq!(get("third"), None);
    assert!((get("between").unwrap() - 0.75).abs() < 1e-12, "{v:?}");
    assert_eq!(get("peaks"), Some(2.0));
    // positive on (0, 0.5) and (1, 1.5): 2 x 499 ticks of 1 ms
    assert!((get("positive").unwrap() - 998.0 * DT).abs() < 1e-9, "{v:?}");
}

#[test]
fn vector_functions() {
    let v = run(concat!(
        "metrics:\n",
        "  n: {max: \"abs(norm(src.v) - 1)\"}\n",
        "  d: {min: \"dot(src.v, src.v * 2)\"}\n",
        "  a: {max: \"angle_deg(src.v, src.v - src.v + 1 - src.v[2] * 5)\"}\n",
        "  e: {final: \"src.v[1] + (src.v * 3)[0] + min(src.y, 0) + max(-1, sqrt(4)) - 1 / 2\"}\n",
        "  logic: {count: \"!(src.y > 0) && src.y > -1 || t == 0\"}\n",
    ));
    assert!(v[0].1.unwrap() < 1e-15, "{v:?}");
    assert!((v[1].1.unwrap() - 2.0).abs() < 1e-12, "{v:?}");
    // the angle between (cos, sin, 0) and (1, 1, 1) is at most acos(-sqrt(2/3))
    let a = (-(2.0f64 / 3.0).sqrt()).acos().to_degrees();
    assert!((v[2].1.unwrap() - a).abs() < 1e-3, "{v:?}");
    let w = TAU * (2.0 - DT);
    let e = w.sin() + 3.0 * w.cos() + (3.0 * w.sin()).min(0.0) + 2.0 - 0.5;
    assert!((v[3].1.unwrap() - e).abs() < 1e-12, "{v:?}");
    // true at t = 0, then twice a period: into (-1, 0] going down and coming up
    assert_eq!(v[4].1, Some(5.0));
}

#[test]
fn checks_bound_metrics() {
    let mut sim = Simulation::new(
        diagram(concat!(
            "metrics:\n  peak: {max: src.y}\n  never: {first_time: \"src.y > 9\"}\n",
            "checks:\n  - {metric: peak, max: 3.5}\n  - {metric: peak, min: 3.1}\n  - {metric: never, max: 1}\n",
            "  - {metric: peak, min: 2, max: 4}\n",
        ))
        .unwrap(),
    );
    sim.run().unwrap();
    let c = sim.checks();
    assert_eq!(c.iter().map(|c| c.pass).collect::<Vec<_>>(), [true, false, false, true]);
    assert_eq!(c[0].bound, Bound { min: None, max: Some(3.5) });
    assert_eq!(c[2].value, None);
    assert_eq!(c[3].bound.to_string(), "in [2, 4]");
    let m = sim.metrics();
    assert_eq!(m[1].text(), "never");
    assert_eq!(m[0].text(), "3");
    assert_eq!(crate::metrics::format_number(0.0123456), "0.012346");
    assert_eq!(crate::metrics::format_number(-1.5e-7), "-1.5000e-7");
}

#[test]
fn metrics_do_not_change_the_run() {
    let plain = diagram("").unwrap();
    let with = diagram("metrics:\n  m: {rms: src.y}\n").unwrap();
    let (mut a, mut b) = (Simulation::new(plain), Simulation::new(with));
    a.run().unwrap();
    b.run().unwrap();
    assert_eq!(a.signals(), b.signals());
}

fn err(metrics: &str) -> DiagramError {
    match diagram(metrics) {
        Ok(_) => panic!("expected an error for {metrics}"),
        Err(e) => e,
    }
}

#[test]
fn errors_point_into_the_expression() {
    // line 7 is the first metric's; `  m: {rms: "` is 13 characters
    let e = err("metrics:\n  m: {rms: \"src.y + sr.y\"}\n");
    assert_eq!((e.kind, e.pos.map(|p| (p.line, p.col))), (ErrorKind::UnknownBlock, Some((7, 21))));
    assert!(e.help.as_deref().unwrap().contains("did you mean `src`"), "{e}");
    let e = err("metrics:\n  m: {rms: src.yy}\n");
    assert_eq!((e.kind, e.pos.map(|p| p.col)), (ErrorKind::UnknownPort, Some(16)));
    assert!(e.help.as_deref().unwrap().contains("did you mean `y`"), "{e}");
    let e = err("metrics:\n  m: {rms: \"src.y + src.v\"}\n");
    assert_eq!(e.kind, ErrorKind::TypeMismatch);
    let e = err("metrics:\n  m: {rms: \"src.v\"}\n");
    assert!(e.to_string().contains("vector of 3") && e.help.unwrap().contains("norm"));
    let e = err("metrics:\n  m: {first_time: \"src.v > 1\"}\n");
    assert_eq!((e.kind, e.pos.map(|p| p.col)), (ErrorKind::TypeMismatch, Some(20)));
    let e = err("metrics:\n  m: {rms: \"src.v[3]\"}\n");
    assert!(e.to_string().contains("[0] to [2]"), "{e}");
    let e = err("metrics:\n  m: {rms: \"src.y >\"}\n");
    assert_eq!((e.kind, e.pos.map(|p| p.col)), (ErrorKind::BadMetric, Some(20)));
    let e = err("metrics:\n  m: {rms: \"nrom(src.v)\"}\n");
    assert!(e.help.unwrap().contains("did you mean `norm`"));
    let e = err("metrics:\n  m: {rsm: src.y}\n");
    assert!(e.help.unwrap().contains("did you mean `rms`"));
    let e = err("metrics:\n  m: {rms: src.y, max: src.y}\n");
    assert!(e.message.contains("two reducers"), "{e}");
    let e = err("metrics:\n  m: {when: src.s1}\n");
    assert!(e.message.contains("no reducer"), "{e}");
    let e = err("metrics:\n  m: {rms: src.y, occurrence: 2}\n");
    assert!(e.message.contains("occurrence"), "{e}");
    let e = err("metrics:\n  m: {rms: src.y, after: 2, before: 1}\n");
    assert_eq!(e.pos.map(|p| p.line), Some(7));
    let e = err("metrics:\n  m: {time_between: {from: src.s1}}\n");
    assert!(e.message.contains("missing expression"), "{e}");
    let e = err("metrics:\n  m: {rms: src.y}\nchecks:\n  - {metric: mm, max: 1}\n");
    assert_eq!(
        (e.pos.map(|p| p.line), e.help.as_deref().map(|h| h.contains("did you mean `m`"))),
        (Some(9), Some(true))
    );
    let e = err("metrics:\n  m: {rms: src.y}\nchecks:\n  - {metric: m}\n");
    assert!(e.message.contains("no bound"), "{e}");
    let e = err("metrics: [a]\n");
    assert_eq!(e.kind, ErrorKind::BadMetric);
}

#[test]
fn criteria_from_outside_are_added_and_located() {
    let mut d = diagram("metrics:\n  m: {max: src.y}\n").unwrap();
    let sweep = "scenarios:\n  - name: a\n    metrics:\n      m: {min: src.y}\n      k: {final: t}\n    checks:\n      - {metric: m, max: 0}\n";
    let c = Criteria { origin: "sweep.yaml".into(), text: sweep.into(), at: "scenarios/0".into() };
    add_criteria(&mut d, &c).unwrap();
    let mut sim = Simulation::new(d);
    sim.run().unwrap();
    let names: Vec<String> = sim.metrics().into_iter().map(|m| m.name).collect();
    assert_eq!(names, ["m", "k"]); // `m` replaced in place
    assert!((sim.metrics()[0].value.unwrap() + 3.0).abs() < 1e-12);
    assert!(sim.checks()[0].pass);
    let mut d = diagram("").unwrap();
    let e = add_criteria(&mut d, &Criteria::new("--metric", "metrics:\n  x: {rms: \"src.q\"}\n")).unwrap_err();
    assert_eq!((e.file.as_str(), e.pos.map(|p| (p.line, p.col))), ("--metric", Some((2, 17))));
    let e = add_criteria(&mut d, &Criteria { at: "nope".into(), ..Criteria::new("s.yaml", "a: 1") }).unwrap_err();
    assert_eq!(e.file, "s.yaml");
}

#[test]
fn sections_from_the_command_line() {
    use crate::diagram::{add_section, Section};
    let mut d = diagram("").unwrap();
    add_section(&mut d, "--metric", "peak: {max: src.y}", Section::Metrics).unwrap();
    add_section(&mut d, "--check", "{metric: peak, max: 2}", Section::Checks).unwrap();
    add_section(&mut d, "--check", "[{metric: peak, min: 2}]", Section::Checks).unwrap();
    let mut sim = Simulation::new(d);
    sim.run().unwrap();
    assert_eq!(sim.checks().iter().map(|c| c.pass).collect::<Vec<_>>(), [false, true]);
    let mut d = diagram("").unwrap();
    let e = add_section(&mut d, "--metric", "peak: {max: \"src.y +\"}", Section::Metrics).unwrap_err();
    assert_eq!((e.file.as_str(), e.pos.map(|p| p.col)), ("--metric", Some(21)));
    let e = add_section(&mut d, "--check", "{metric: nope, max: 1}", Section::Checks).unwrap_err();
    assert!(e.message.contains("no metric `nope`"), "{e}");
}

/// The specialised ops (fixed widths, constants in registers, a scalar output compared with a
/// constant read in place) and a deferred `final` give bit for bit the generic ops' values, on
/// signal buffers full of awkward numbers (signed zeros, tiny, huge, equal to the constants).
#[test]
fn specialised_ops_are_the_generic_ones_bit_for_bit() {
    let exprs = [
        "src.y",
        "src.y >= 0.5",
        "src.y == 1 && src.s1 || !src.s2",
        "0.5 < src.y",
        "abs(src.y / 1.5 - 1)",
        "-sqrt(abs(src.y)) * 2 + t",
        "dot(src.v + src.v * src.y, src.v - 1)",
        "norm(src.v / src.y)",
        "angle_deg(src.v, min(src.v, src.y) + max(src.v, 0.25))",
        "norm(-abs(src.v)) + src.v[1] + (src.v * 2)[2]",
        "src.y != 0 && src.y <= 1 || src.y > 2",
    ];
    let metrics: String = exprs.iter().enumerate().map(|(i, e)| format!("  m{i}: {{final: \"{e}\"}}\n")).collect();
    let mut sim = Simulation::new(diagram(&format!("metrics:\n{metrics}")).unwrap_or_else(|e| panic!("{e}")));
    let n = sim.signals().len();
    let awkward = [0.0, -0.0, 1.0, 0.5, -1.5, 1e-310, -3e300, 2.0, 0.25, 1.5, -7.25];
    let mut checked = 0;
    for seed in 0..400usize {
        let signals: Vec<f64> = (0..n).map(|k| awkward[(seed * 7 + k * (seed / 11 + 3)) % awkward.len()]).collect();
        let t = awkward[seed % awkward.len()];
        for m in sim.diagram().metrics.list() {
            let fast = m.expr.clone().eval(&signals, t);
            let generic = m.expr.clone().eval_generic(&signals, t);
            assert_eq!(fast.to_bits(), generic.to_bits(), "`{}` at seed {seed}: {fast} against {generic}", m.text);
            let mut d = m.expr.deferred();
            d.capture(&signals, t);
            assert_eq!(d.value().to_bits(), generic.to_bits(), "deferred `{}` at seed {seed}", m.text);
            checked += 1;
        }
    }
    assert_eq!(checked, 400 * exprs.len());
    // And through a run: a `final` is the last tick's value.
    sim.run().unwrap();
    let v = sim.metrics();
    assert_eq!(v[0].value, Some(3.0 * (std::f64::consts::TAU * 1999.0 * DT).sin()));
}
