//! A time figure: stacked panels sharing the time axis, a legend column on the right of each.

use super::error::PlotError;
use super::look::{self, Stroke, AUTO_COLORS, LEGEND_W};
use super::series::{self, Source};
use super::spec::{place, Figure, LineStyle, Panel, SeriesSpec};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Default width (px).
pub const WIDTH: u32 = 1200;
/// Default height of one panel (px).
pub const PANEL_H: u32 = 250;

/// A time figure with its data extracted: everything [`draw`] needs.
#[derive(Clone, Debug)]
pub struct TimeFigure {
    /// Figure title.
    pub title: Option<String>,
    /// Pixels (width, height).
    pub size: (u32, u32),
    /// The panels, top to bottom.
    pub panels: Vec<PanelData>,
}

/// One panel, ready to draw.
#[derive(Clone, Debug)]
pub struct PanelData {
    /// Caption.
    pub title: Option<String>,
    /// Y-axis label.
    pub y: Option<String>,
    /// Time range (s).
    pub x: (f64, f64),
    /// Value range.
    pub yr: (f64, f64),
    /// The lines.
    pub strokes: Vec<Stroke>,
}

/// Extracts every panel's lines from `src`; the time axis spans the figure's window (or the
/// data), a panel's own window narrows it.
pub fn prepare(fig: &Figure, panels: &[Panel], src: &dyn Source) -> Result<TimeFigure, PlotError> {
    let title_h = if fig.title.is_some() { 50 } else { 10 };
    let size = fig.size.unwrap_or((WIDTH, title_h + PANEL_H * panels.len() as u32 + 20));
    let columns = (size.0.saturating_sub(LEGEND_W + 100)).max(100) as usize;
    let mut all = Vec::with_capacity(panels.len());
    for (j, p) in panels.iter().enumerate() {
        let w = p.t.within(fig.t);
        let mut strokes = Vec::new();
        for (s, colors) in p.series.iter().zip(assign_colors(&p.series, src)) {
            let lines = series::extract(src, &s.expr, s.label.as_deref(), w)
                .map_err(|msg| PlotError::Series { place: place(&fig.file, Some((j, p))), msg })?;
            for (line, color) in lines.into_iter().zip(colors) {
                strokes.push(Stroke { label: line.label, color, style: s.style, points: line.points });
            }
        }
        all.push(strokes);
    }
    let span = look::bounds(all.iter().flatten(), |p| p.0);
    let mut out = Vec::with_capacity(panels.len());
    for (p, mut strokes) in panels.iter().zip(all) {
        let w = p.t.within(fig.t);
        let mut x = (w.from.unwrap_or(span.0), w.to.unwrap_or(span.1));
        if x.1 <= x.0 {
            x.1 = x.0 + 1.0;
        }
        let yr = p.ylim.unwrap_or_else(|| {
            let (lo, hi) = look::bounds(&strokes, |p| p.1);
            look::pad(lo, hi)
        });
        for s in &mut strokes {
            s.points = series::thin(&s.points, columns);
        }
        out.push(PanelData { title: p.title.clone(), y: p.y.clone(), x, yr, strokes });
    }
    Ok(TimeFigure { title: fig.title.clone(), size, panels: out })
}

/// Colours of each series' lines: given ones, else the previous series' when this one is
/// dashed or dotted with as many lines (more than one), else the next automatic ones.
fn assign_colors(specs: &[SeriesSpec], src: &dyn Source) -> Vec<Vec<usize>> {
    let width = |s: &SeriesSpec| match s.expr.pick {
        super::expr::Pick::All => src.samples(&s.expr.topic).map(|x| x.width).filter(|w| *w > 0).unwrap_or(1),
        _ => 1,
    };
    let mut next = 0;
    let mut out: Vec<Vec<usize>> = Vec::with_capacity(specs.len());
    for s in specs {
        let n = width(s).max(1);
        let colors = if !s.colors.is_empty() {
            (0..n).map(|k| s.colors[k % s.colors.len()]).collect()
        } else if s.style != LineStyle::Solid && n > 1 && out.last().is_some_and(|c| c.len() == n) {
            out.last().cloned().unwrap_or_default()
        } else {
            let c = (next..next + n).map(|k| k % AUTO_COLORS).collect();
            next += n;
            c
        };
        out.push(colors);
    }
    out
}

/// Draws the figure on `root` (a PNG or SVG backend of `f.size`).
pub fn draw<DB: DrawingBackend>(f: &TimeFigure, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let body = look::body(root, f.title.as_deref())?;
    let rows = body.split_evenly((f.panels.len().max(1), 1));
    let last = f.panels.len().saturating_sub(1);
    for (k, (p, area)) in f.panels.iter().zip(&rows).enumerate() {
        let (w, _) = area.dim_in_pixel();
        let (plot, legend) = area.split_horizontally(w.saturating_sub(LEGEND_W));
        let mut b = ChartBuilder::on(&plot);
        b.margin_left(8).margin_right(12).margin_top(4).margin_bottom(4);
        b.x_label_area_size(if k == last { 48 } else { 28 }).y_label_area_size(84);
        if let Some(t) = &p.title {
            b.caption(t, ("sans-serif", look::CAPTION_PX));
        }
        let mut chart = b.build_cartesian_2d(p.x.0..p.x.1, p.yr.0..p.yr.1).map_err(err)?;
        let x_tick = |v: &f64| look::tick(*v, p.x.1 - p.x.0);
        let y_tick = |v: &f64| look::tick(*v, p.yr.1 - p.yr.0);
        let mut mesh = chart.configure_mesh();
        mesh.x_labels(12)
            .y_labels(6)
            .x_label_formatter(&x_tick)
            .y_label_formatter(&y_tick)
            .label_style(("sans-serif", look::TICK_PX))
            .axis_desc_style(("sans-serif", look::AXIS_PX))
            .light_line_style(RGBColor(242, 242, 242))
            .bold_line_style(RGBColor(210, 210, 210));
        if k == last {
            mesh.x_desc("t (s)");
        }
        if let Some(y) = &p.y {
            mesh.y_desc(y);
        }
        mesh.draw().map_err(err)?;
        for s in &p.strokes {
            look::draw_stroke(&mut chart, s, [p.x, p.yr])?;
        }
        let top = if p.title.is_some() { 34 } else { 6 };
        look::draw_legend(&legend, &p.strokes, top)?;
    }
    root.present().map_err(err)
}

#[cfg(test)]
mod tests {
    use super::super::series::table::Table;
    use super::super::spec::{self, Body};
    use super::*;

    fn figure(yaml: &str) -> (Figure, Vec<Panel>) {
        let f = spec::parse(yaml, "test").unwrap().remove(0);
        let Body::Time(p) = f.body.clone() else { panic!("not a time figure") };
        (f, p)
    }

    fn data() -> Table {
        let t: Vec<f64> = (0..=200).map(|k| k as f64 * 0.05).collect();
        Table::default()
            .with("/normal/n_c", &t, |t| vec![t.sin(), t.cos(), 1.0])
            .with("/surface/normal", &t, |_| vec![0.0, 0.0, 1.0])
            .with("/robot/p", &t, |t| vec![t, 0.0, 0.0])
            .with("/dmp/p_d", &t, |t| vec![t + 0.1, 0.0, 0.0])
    }

    #[test]
    fn dashed_true_values_take_their_estimates_colours() {
        let (f, p) = figure("- {file: a, panels: [{series: [/normal/n_c, {signal: /surface/normal, style: dashed}, '/robot/p[0]', {signal: '/dmp/p_d[0]', style: dashed}]}]}");
        let t = prepare(&f, &p, &data()).unwrap();
        let colors: Vec<usize> = t.panels[0].strokes.iter().map(|s| s.color).collect();
        // n_c: 0 1 2; true normal reuses them; p[0] and p_d[0] (one line each) run on.
        assert_eq!(colors, [0, 1, 2, 0, 1, 2, 3, 4]);
    }

    #[test]
    fn panels_share_the_time_axis_unless_windowed() {
        let (f, p) = figure(
            "- {file: a, t: [1, null], panels: [{series: ['/robot/p[0]']}, {t: [2, 3], series: ['/dmp/p_d[0]']}]}",
        );
        let t = prepare(&f, &p, &data()).unwrap();
        assert_eq!(t.panels[0].x, (1.0, 10.0));
        assert_eq!(t.panels[1].x, (2.0, 3.0));
        let (lo, hi) = t.panels[1].yr;
        // p_d[0] = t + 0.1 on [2, 3], padded by 5 %
        assert!((lo - 2.05).abs() < 1e-9 && (hi - 3.15).abs() < 1e-9, "{lo} {hi}");
        assert_eq!(t.size, (WIDTH, 10 + 2 * PANEL_H + 20));
    }

    #[test]
    fn an_unknown_topic_names_figure_and_panel() {
        let (f, p) =
            figure("- {file: fig4, panels: [{series: [/robot/p]}, {title: 'b) normal', series: [/normal/nc]}]}");
        let e = prepare(&f, &p, &data()).unwrap_err().to_string();
        assert!(e.contains("figure `fig4`, panel 2 (\"b) normal\")") && e.contains("`/normal/n_c`"), "{e}");
    }
}
