//! The README's figures are made by the current code: both experiments are run and plotted
//! from their recordings, as `scripts/figures.sh` does for docs/figures/.

mod common;

use std::process::Command;

fn plot(mcap: &std::path::Path, out: &std::path::Path) -> String {
    let o = Command::new(env!("CARGO_BIN_EXE_pa-graph")).arg("plot").arg(mcap).arg("--out").arg(out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).to_string()
}

fn png_size(path: &std::path::Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[1..4], b"PNG", "{} is a PNG", path.display());
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    (w, h)
}

#[test]
fn both_experiments_regenerate_their_figures() {
    let dir = tempfile::tempdir().unwrap();
    for (diagram, figures, title) in [
        ("diagrams/wipe.yaml", vec!["fig4", "fig4_path"], "automation level"),
        ("diagrams/rotating_surface.yaml", vec!["fig5"], "normal"),
    ] {
        let mcap = common::run_recorded(diagram, &[], dir.path(), None);
        let listed = plot(&mcap, dir.path());
        for f in figures {
            let (png, svg) = (dir.path().join(format!("{f}.png")), dir.path().join(format!("{f}.svg")));
            assert!(listed.contains(&format!("{f}.png")), "{listed}");
            let (w, h) = png_size(&png);
            assert!(w >= 800 && h >= 600, "{f}.png is {w}x{h}");
            let committed = common::repo(&format!("docs/figures/{f}.png"));
            assert_eq!(png_size(&committed), (w, h), "docs/figures/{f}.png has the size the code makes");
            let text = std::fs::read_to_string(&svg).unwrap();
            assert!(text.contains("<svg"), "{f}.svg");
            if f != "fig4_path" {
                assert!(text.contains(title), "{f}.svg has the panel `{title}`");
            }
        }
    }
}

#[test]
fn fig4_path_skips_the_t0_sample_that_would_draw_a_line_from_the_origin() {
    // /rotation/p_d is 0 at t = 0 (before the DMP's first update): the figure's `t:` window
    // starts after it, and every p_d sample inside the window is near the workspace (x > 0.3 m)
    let text = std::fs::read_to_string(common::repo("diagrams/wipe.yaml")).unwrap();
    let figs = pa_graph::plot::spec::parse(&text, "wipe.yaml").unwrap();
    let path = figs.iter().find(|f| f.file == "fig4_path").expect("fig4_path");
    let from = path.t.from.expect("fig4_path has a start");
    let dir = tempfile::tempdir().unwrap();
    let mcap = common::run_recorded("diagrams/wipe.yaml", &[], dir.path(), Some(5.0));
    let r = common::metrics::Run { rec: pa_graph_engine::record::read(&mcap).unwrap() };
    assert_eq!(r.v3("/rotation/p_d", 0.0).norm(), 0.0, "the cause: p_d is 0 at t = 0");
    let inside = r.points("/rotation/p_d", from, 5.0);
    assert!(!inside.is_empty() && inside.iter().all(|p| p.x > 0.3), "{:?}", inside.first());
}

#[test]
fn fig5_panel_c_draws_the_measured_force_dashed_in_a_colour_of_its_own() {
    // F_d and -F_c nearly coincide once the force is learned: -F_c is dashed, and in a colour
    // that none of F_d's three automatic ones (palette 0, 1, 2) is, so both stay visible
    use pa_graph::plot::spec::{Body, LineStyle};
    let text = std::fs::read_to_string(common::repo("diagrams/rotating_surface.yaml")).unwrap();
    let figs = pa_graph::plot::spec::parse(&text, "rotating_surface.yaml").unwrap();
    let fig5 = figs.iter().find(|f| f.file == "fig5").expect("fig5");
    let Body::Time(panels) = &fig5.body else { panic!("fig5 is a time figure") };
    let c = panels.iter().find(|p| p.title.as_deref().is_some_and(|t| t.starts_with("c)"))).expect("panel c");
    let [f_d, f_c] = &c.series[..] else { panic!("panel c has F_d and -F_c: {:?}", c.series) };
    assert_eq!(f_d.style, LineStyle::Solid);
    assert!(f_d.colors.is_empty(), "F_d in the automatic colours");
    assert_eq!(f_c.style, LineStyle::Dashed);
    assert!(!f_c.colors.is_empty() && f_c.colors.iter().all(|&k| k > 2), "-F_c's colours: {:?}", f_c.colors);
}
