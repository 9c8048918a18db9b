//! An XY figure: paths in a plane (a top view of the end effector), equal scales on both axes,
//! a dot at each path's start. Solid paths are drawn over dashed and dotted ones.

use super::error::PlotError;
use super::expr::Expr;
use super::look::{self, Stroke, AUTO_COLORS, LEGEND_W};
use super::series::{self, Source};
use super::spec::{place, Figure, LineStyle, XyView};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Default size (px).
pub const SIZE: (u32, u32) = (1000, 800);
/// Width of the y axis' labels (px).
pub const Y_AXIS_W: u32 = 84;
/// Height of the x axis' labels (px).
pub const X_AXIS_H: u32 = 56;

/// An XY figure with its paths extracted.
#[derive(Clone, Debug)]
pub struct XyFigure {
    /// Figure title.
    pub title: Option<String>,
    /// Pixels (width, height).
    pub size: (u32, u32),
    /// Axis names.
    pub labels: (String, String),
    /// X range.
    pub x: (f64, f64),
    /// Y range.
    pub y: (f64, f64),
    /// The paths (points are `(x, y)`).
    pub strokes: Vec<Stroke>,
}

/// Extracts the paths (x and y paired by sample time) and sets equal scales.
pub fn prepare(fig: &Figure, view: &XyView, src: &dyn Source) -> Result<XyFigure, PlotError> {
    let at = || place(&fig.file, None);
    let size = fig.size.unwrap_or(SIZE);
    let mut strokes = Vec::with_capacity(view.paths.len());
    for (k, p) in view.paths.iter().enumerate() {
        let one = |e: &Expr, other: &Expr| {
            let mut lines = series::extract_path(src, e, Some(other), fig.t)
                .map_err(|msg| PlotError::Series { place: at(), msg })?;
            if lines.len() != 1 {
                let msg = format!(
                    "`{e}` has {} elements; x and y are one number each: `{}[i]` or `norm({})`",
                    lines.len(),
                    e.topic,
                    e.topic
                );
                return Err(PlotError::Series { place: at(), msg });
            }
            Ok(lines.remove(0))
        };
        let (x, y) = (one(&p.x, &p.y)?, one(&p.y, &p.x)?);
        let points = series::join(&x, &y);
        if points.is_empty() {
            let msg = format!("`{}` and `{}` have no sample at the same time", p.x, p.y);
            return Err(PlotError::Series { place: at(), msg });
        }
        strokes.push(Stroke {
            label: p.label.clone(),
            color: p.color.unwrap_or(k % AUTO_COLORS),
            style: p.style,
            points,
        });
    }
    let title_h = if fig.title.is_some() { 50 } else { 10 };
    let plot_w = f64::from(size.0.saturating_sub(LEGEND_W + Y_AXIS_W + 30).max(50));
    let plot_h = f64::from(size.1.saturating_sub(title_h + X_AXIS_H + 20).max(50));
    let (x, y) = equal_scales(
        look::pad(look::bounds(&strokes, |p| p.0).0, look::bounds(&strokes, |p| p.0).1),
        look::pad(look::bounds(&strokes, |p| p.1).0, look::bounds(&strokes, |p| p.1).1),
        (plot_w, plot_h),
    );
    let px = (x.1 - x.0) / plot_w;
    for s in &mut strokes {
        s.points = thin_path(&s.points, 0.5 * px);
    }
    let first = &view.paths[0];
    let labels = (
        view.x_label.clone().unwrap_or_else(|| first.x.to_string()),
        view.y_label.clone().unwrap_or_else(|| first.y.to_string()),
    );
    Ok(XyFigure { title: fig.title.clone(), size, labels, x, y, strokes })
}

/// Widens the range of the axis with the coarser scale so one unit is as long on both.
fn equal_scales(x: (f64, f64), y: (f64, f64), (w, h): (f64, f64)) -> ((f64, f64), (f64, f64)) {
    let (sx, sy) = ((x.1 - x.0) / w, (y.1 - y.0) / h);
    let grow = |r: (f64, f64), len: f64| {
        let mid = 0.5 * (r.0 + r.1);
        (mid - 0.5 * len, mid + 0.5 * len)
    };
    if sx > sy {
        (x, grow(y, sx * h))
    } else {
        (grow(x, sy * w), y)
    }
}

/// Drops points closer than `min` to the last kept one (the last point is kept, and so is
/// every NaN point: a break in the path, which the drawing skips).
fn thin_path(points: &[(f64, f64)], min: f64) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(points.len().min(1 << 16));
    for (k, &p) in points.iter().enumerate() {
        let far = out.last().is_none_or(|q| q.0.is_nan() || p.0.is_nan() || (p.0 - q.0).hypot(p.1 - q.1) >= min);
        if far || k + 1 == points.len() {
            out.push(p);
        }
    }
    out
}

/// Draws the figure on `root`.
pub fn draw<DB: DrawingBackend>(f: &XyFigure, root: &DrawingArea<DB, Shift>) -> Result<(), String> {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let body = look::body(root, f.title.as_deref())?;
    let (w, _) = body.dim_in_pixel();
    let (plot, legend) = body.split_horizontally(w.saturating_sub(LEGEND_W));
    let mut chart = ChartBuilder::on(&plot)
        .margin(10)
        .x_label_area_size(X_AXIS_H)
        .y_label_area_size(Y_AXIS_W)
        .build_cartesian_2d(f.x.0..f.x.1, f.y.0..f.y.1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_labels(10)
        .y_labels(10)
        .x_label_formatter(&|v| look::tick(*v, f.x.1 - f.x.0))
        .y_label_formatter(&|v| look::tick(*v, f.y.1 - f.y.0))
        .label_style(("sans-serif", look::TICK_PX))
        .axis_desc_style(("sans-serif", look::AXIS_PX))
        .light_line_style(RGBColor(242, 242, 242))
        .bold_line_style(RGBColor(210, 210, 210))
        .x_desc(&f.labels.0)
        .y_desc(&f.labels.1)
        .draw()
        .map_err(err)?;
    // dashed and dotted paths first: a path retraced many times would cover a solid one
    let (solid, other): (Vec<&Stroke>, Vec<&Stroke>) = f.strokes.iter().partition(|s| s.style == LineStyle::Solid);
    for s in other.into_iter().chain(solid) {
        look::draw_stroke(&mut chart, s, [f.x, f.y])?;
        if let Some(&start) = s.points.first() {
            chart.draw_series([Circle::new(start, 5, look::color(s.color).filled())]).map_err(err)?;
        }
    }
    look::draw_legend(&legend, &f.strokes, 16)?;
    root.present().map_err(err)
}

#[cfg(test)]
mod tests {
    use super::super::series::table::Table;
    use super::super::spec::{self, Body};
    use super::*;

    #[test]
    fn a_circle_keeps_equal_scales_and_pairs_by_time() {
        let t: Vec<f64> = (0..=20_000).map(|k| k as f64 * 5e-4).collect();
        let src = Table::default().with("/robot/p", &t, |t| vec![0.5 + 0.1 * t.cos(), 0.1 * t.sin(), 0.3]).with(
            "/dmp/p_d",
            &t[..10_000],
            |t| vec![0.5 + 0.1 * t.cos(), 0.1 * t.sin(), 0.3],
        );
        let f = spec::parse("- {file: top, kind: xy, series: [/robot/p, {x: '/dmp/p_d[0]', y: '/dmp/p_d[1]'}]}", "t")
            .unwrap()
            .remove(0);
        let Body::Xy(view) = &f.body else { panic!("not xy") };
        let x = prepare(&f, view, &src).unwrap();
        let title_h = 10;
        let w = f64::from(SIZE.0 - LEGEND_W - Y_AXIS_W - 30);
        let h = f64::from(SIZE.1 - title_h - X_AXIS_H - 20);
        let (sx, sy) = ((x.x.1 - x.x.0) / w, (x.y.1 - x.y.0) / h);
        assert!((sx / sy - 1.0).abs() < 1e-9, "scales {sx} {sy}");
        assert!(x.x.0 < 0.4 && x.x.1 > 0.6 && x.y.0 < -0.1 && x.y.1 > 0.1);
        assert_eq!(x.labels, ("/robot/p[0]".to_string(), "/robot/p[1]".to_string()));
        assert_eq!(x.strokes[1].label, "/dmp/p_d[0], /dmp/p_d[1]");
        // 5e-5 between samples, half a pixel is about 1.7e-4: one sample in three or four is kept
        let n = x.strokes[0].points.len();
        assert!(n > 4000 && n < 8000, "{n}");
        assert_eq!(x.strokes[0].points.last(), Some(&(0.5 + 0.1 * 10f64.cos(), 0.1 * 10f64.sin())));
    }

    #[test]
    fn paths_without_common_times_are_an_error() {
        let src = Table::default().with("/a/x", &[0.0, 1.0], |t| vec![t]).with("/a/y", &[0.5, 1.5], |t| vec![t]);
        let f = spec::parse("- {file: top, kind: xy, series: [{x: '/a/x[0]', y: '/a/y[0]'}]}", "t").unwrap().remove(0);
        let Body::Xy(view) = &f.body else { panic!("not xy") };
        let e = prepare(&f, view, &src).unwrap_err().to_string();
        assert!(e.contains("figure `top`") && e.contains("no sample at the same time"), "{e}");
        let src = src.with("/a/v", &[0.0, 1.0], |t| vec![t, t]);
        let f = spec::parse("- {file: top, kind: xy, series: [{x: /a/x, y: /a/v}]}", "t").unwrap().remove(0);
        let Body::Xy(view) = &f.body else { panic!("not xy") };
        let e = prepare(&f, view, &src).unwrap_err().to_string();
        assert!(e.contains("`/a/v` has 2 elements; x and y are one number each"), "{e}");
    }
}
