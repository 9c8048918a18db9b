//! Figures drawn from a small recording: files exist, the PNG decodes at the requested size,
//! the SVG has the titles, the `plots:` section is read from the recording's metadata.
//! Recordings are written with the engine's recorder.

use super::*;
use pa_graph_engine::record::{ChannelSpec, RecordMeta, Recorder};
use pa_graph_engine::PortType;
use std::f64::consts::PI;

/// The signals of a short wiping run, sampled at 200 Hz for 12 s (made-up but paper-like).
type Signal = Box<dyn Fn(f64) -> Vec<f64>>;

fn demo_signals() -> Vec<(&'static str, Signal)> {
    let ramp = |t: f64, a: f64, b: f64| ((t - a) / (b - a)).clamp(0.0, 1.0);
    vec![
        ("/robot/p", Box::new(|t: f64| vec![0.5 + 0.1 * (PI * t).cos(), 0.1 * (PI * t).sin(), 0.3])),
        (
            "/dmp/p_d",
            Box::new(move |t: f64| {
                let a = ramp(t, 1.0, 4.0);
                vec![0.5 + 0.1 * a * (PI * t - 0.2).cos(), 0.1 * a * (PI * t - 0.2).sin(), 0.3]
            }),
        ),
        (
            "/oscillators/omega",
            Box::new(move |t: f64| {
                let c = (-t / 1.5).exp();
                vec![PI + 2.0 * c, PI - 1.5 * c, 8.0 * c]
            }),
        ),
        ("/frequency/Omega", Box::new(move |t: f64| vec![PI + 2.0 * (-t / 1.5).exp()])),
        (
            "/kappa/kappa",
            Box::new(move |t: f64| vec![if t < 9.0 { ramp(t, 4.0, 7.0) } else { (1.0 - ramp(t, 9.0, 9.4)) * 1.0 }]),
        ),
        (
            "/normal/n_c",
            Box::new(move |t: f64| {
                let c = (-t / 0.8).exp();
                let v = [0.4 * c, -0.3 * c, 1.0];
                let n = (v[0] * v[0] + v[1] * v[1] + 1.0).sqrt();
                v.iter().map(|x| x / n).collect()
            }),
        ),
        ("/surface/normal", Box::new(|_| vec![0.0, 0.0, 1.0])),
        (
            "/observer/F_h",
            Box::new(move |t: f64| {
                let g = 1.0 - ramp(t, 4.0, 7.0) + if (9.0..9.5).contains(&t) { 3.0 } else { 0.0 };
                vec![6.0 * g * (PI * t).sin() + 0.3 * (37.0 * t).sin(), 6.0 * g * (PI * t).cos(), -2.0 * g]
            }),
        ),
        (
            "/operator/F_h",
            Box::new(move |t: f64| {
                let g = 1.0 - ramp(t, 4.0, 7.0) + if (9.0..9.5).contains(&t) { 3.0 } else { 0.0 };
                vec![6.0 * g * (PI * t).sin(), 6.0 * g * (PI * t).cos(), -2.0 * g]
            }),
        ),
    ]
}

/// Records the demo signals to `path` with the engine's recorder, with `plots` (YAML text) in
/// its metadata.
pub fn write_demo(path: &Path, plots: Option<&str>) {
    let signals = demo_signals();
    let mut offset = 0;
    let mut specs = Vec::new();
    for (topic, f) in &signals {
        let width = f(0.0).len();
        let ty = if width == 1 { PortType::F64 } else { PortType::Vec3 };
        specs.push(ChannelSpec { topic: topic.to_string(), ty, offset, every: 1 });
        offset += width;
    }
    let meta =
        RecordMeta { diagram: "demo".into(), rate_hz: 200.0, duration_s: 12.0, plots: plots.unwrap_or("").to_string() };
    let mut r = Recorder::create(path, &meta, specs).unwrap();
    let mut buffer = Vec::with_capacity(offset);
    for tick in 0..=2400u64 {
        let t = tick as f64 / 200.0;
        buffer.clear();
        for (_, f) in &signals {
            buffer.extend(f(t));
        }
        r.record(tick, &buffer);
    }
    r.finish().unwrap();
}

/// The demo figures: the paper's Fig. 4 layout and a top view.
pub const DEMO_PLOTS: &str = r#"
- file: fig4
  title: "Demo run (layout of the paper's Fig. 4)"
  panels:
    - {title: "a) x: learned p_d over p", y: "m", series: ["/robot/p[0]", {signal: "/dmp/p_d[0]", label: "p_d[0]", style: dashed}]}
    - {title: "b) omega per axis and Omega", y: "rad/s", series: ["/oscillators/omega", {signal: "/frequency/Omega", label: Omega, color: black, style: dashed}]}
    - {title: "c) automation level", y: "kappa", ylim: [-0.05, 1.05], series: ["/kappa/kappa"]}
    - {title: "d) normal: estimated and true", series: ["/normal/n_c", {signal: "/surface/normal", label: "true", style: dashed}]}
    - {title: "e) operator force norm", y: "N", series: [{signal: "norm(/observer/F_h)", label: "|F_h| estimated"}, {signal: "norm(/operator/F_h)", label: "|F_h| true", style: dashed}]}
- file: path_top
  kind: xy
  title: "Top view of the path"
  t: [0, 8]
  x_label: "x (m)"
  y_label: "y (m)"
  series: [{signal: /robot/p, label: "p"}, {signal: /dmp/p_d, label: "p_d", style: dashed}]
"#;

fn png_size(path: &Path) -> (u32, u32) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    // not blank: more than a few distinct colours
    let mut colours: Vec<&[u8]> = buf.chunks(3).collect();
    colours.sort_unstable();
    colours.dedup();
    assert!(colours.len() > 20, "{}: {} colours", path.display(), colours.len());
    (info.width, info.height)
}

#[test]
fn figures_render_to_png_and_svg_from_a_recording() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("demo.mcap");
    write_demo(&rec, None);
    let plots = dir.path().join("plots.yaml");
    let sized = DEMO_PLOTS.replace("  kind: xy\n", "  kind: xy\n  size: [900, 700]\n");
    std::fs::write(&plots, format!("name: demo\nplots:\n{}", indent(&sized))).unwrap();
    let out = dir.path().join("figs");
    let written = plot_recording(&rec, Some(&plots), &out).unwrap();
    let names: Vec<String> = written.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(names, ["fig4.png", "fig4.svg", "path_top.png", "path_top.svg"]);
    assert_eq!(png_size(&out.join("fig4.png")), (panels::WIDTH, 50 + 5 * panels::PANEL_H + 20));
    assert_eq!(png_size(&out.join("path_top.png")), (900, 700));
    let svg = std::fs::read_to_string(out.join("fig4.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    for title in ["a) x: learned p_d over p", "b) omega per axis and Omega", "e) operator force norm", "t (s)", "rad/s"]
    {
        assert!(svg.contains(&format!(">{title}<")) || svg.contains(title), "no `{title}` in the SVG");
    }
    assert!(svg.contains("|F_h| estimated") && svg.contains("Omega"), "legend text");
    let top = std::fs::read_to_string(out.join("path_top.svg")).unwrap();
    assert!(top.contains("Top view of the path") && top.contains("x (m)"));
}

#[test]
fn the_plots_section_is_read_from_the_recording() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("demo.mcap");
    write_demo(&rec, Some(DEMO_PLOTS));
    assert_eq!(recording::plots_text(&recording::header(&rec).unwrap()), Some(DEMO_PLOTS));
    let written = plot_recording(&rec, None, dir.path()).unwrap();
    assert_eq!(written.len(), 4);
    assert!(written.iter().all(|p| p.is_file()));
}

#[test]
fn missing_inputs_and_bad_series_fail_clearly_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("demo.mcap");
    write_demo(&rec, None);
    let out = dir.path().join("figs");
    let e = plot_recording(&rec, None, &out).unwrap_err().to_string();
    assert!(e.contains("has no `plots:` section") && e.contains("--plots"), "{e}");
    let e = plot_recording(&dir.path().join("nope.mcap"), None, &out).unwrap_err().to_string();
    assert!(e.contains("nope.mcap does not exist"), "{e}");
    let e = plot_recording(&rec, Some(&dir.path().join("nope.yaml")), &out).unwrap_err().to_string();
    assert!(e.contains("nope.yaml does not exist"), "{e}");
    let bad = dir.path().join("bad.yaml");
    std::fs::write(&bad, DEMO_PLOTS.replace("/frequency/Omega", "/frequency/Omegaa")).unwrap();
    let e = plot_recording(&rec, Some(&bad), &out).unwrap_err().to_string();
    assert!(e.contains("figure `fig4`, panel 2 (\"b) omega per axis and Omega\")"), "{e}");
    assert!(e.contains("no topic `/frequency/Omegaa`") && e.contains("`/frequency/Omega`"), "{e}");
    assert!(!out.exists(), "nothing is written when a figure is bad");
    let not_mcap = dir.path().join("x.mcap");
    std::fs::write(&not_mcap, "hello").unwrap();
    let e = plot_recording(&not_mcap, Some(&bad), &out).unwrap_err().to_string();
    assert!(e.contains("x.mcap"), "{e}");
}

fn indent(s: &str) -> String {
    s.lines().map(|l| format!("  {l}\n")).collect()
}

/// A long recording of a sine with one spike, and a circle retraced many times.
fn write_long(path: &Path, ticks: u64) {
    let specs = vec![
        ChannelSpec { topic: "/s/y".into(), ty: PortType::F64, offset: 0, every: 1 },
        ChannelSpec { topic: "/robot/p".into(), ty: PortType::Vec3, offset: 1, every: 1 },
    ];
    let meta =
        RecordMeta { diagram: "long".into(), rate_hz: 1000.0, duration_s: ticks as f64 / 1e3, plots: String::new() };
    let mut r = Recorder::create(path, &meta, specs).unwrap();
    for tick in 0..ticks {
        let t = tick as f64 / 1e3;
        let y = if tick == ticks / 3 + 7 { 40.0 } else { (2.0 * PI * t).sin() };
        r.record(tick, &[y, 0.5 + 0.1 * (PI * t).cos(), 0.1 * (PI * t).sin(), 0.3]);
    }
    r.finish().unwrap();
}

#[test]
fn streaming_keeps_spikes_and_drops_retraced_paths() {
    let dir = tempfile::tempdir().unwrap();
    let rec = dir.path().join("long.mcap");
    let ticks = 200_000;
    write_long(&rec, ticks);
    let plots = "- {file: f, panels: [{series: [/s/y]}]}\n- {file: top, kind: xy, series: [/robot/p]}\n";
    let figures = spec::parse(plots, "t").unwrap();
    let header = recording::header(&rec).unwrap();
    assert_eq!(header.span, (0.0, (ticks - 1) as f64 / 1e3));
    let src = recording::stream(&rec, &header, &figures).unwrap();
    // Time figure: a bounded number of messages per pixel column, the spike among them.
    let s = src.samples("/s/y").unwrap();
    let columns = recording::columns(&figures[0], 1);
    assert!(s.times.len() <= 4 * columns * 4 + 8, "{} messages kept for {columns} columns", s.times.len());
    let spike = (ticks / 3 + 7) as f64 / 1e3;
    assert!(s.times.iter().zip(s.values).any(|(&t, &v)| (t - spike).abs() < 1e-9 && v == 40.0));
    let lo = s.values.iter().copied().fold(f64::INFINITY, f64::min);
    assert!((lo + 1.0).abs() < 1e-3 && s.times.windows(2).all(|w| w[0] < w[1]), "{lo}");
    // XY: 100 laps of one circle (2 s each) keep about one lap.
    let p = src.path_samples("/robot/p", Default::default(), (0, 1)).unwrap();
    let finite = (0..p.times.len()).filter(|&k| p.row(k)[0].is_finite()).count();
    assert!(finite < 3 * 2000, "{finite} of {ticks} path messages kept");
    // and the figures draw
    let out = dir.path().join("figs");
    let written = draw_all(&src, &figures, &out).unwrap();
    assert_eq!(written.len(), 4);
}
