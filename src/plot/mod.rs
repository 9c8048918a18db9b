//! `pa-graph plot`: PNG and SVG figures of a recording, as its diagram's `plots:` section
//! declares them ([`spec`] has the schema).
//!
//! A figure is either stacked panels of signals over time ([`panels`]) or paths in a plane
//! ([`xy`]). A series is `/block/port` (every element), `/block/port[i]` or
//! `norm(/block/port)` ([`expr`]), taken from a [`Source`] (a recording, streamed and
//! decimated to the figure's pixel columns by [`recording`]) inside a time window ([`series`]). Text uses the embedded DejaVu Sans ([`font`]): no system font is needed.
//!
//! Every figure is checked against the recording before any file is written; errors name the
//! figure and the panel, and list the near topics.

pub mod error;
pub mod expr;
pub mod font;
pub mod look;
pub mod panels;
pub mod raster;
pub mod recording;
pub mod series;
pub mod spec;
#[cfg(test)]
mod tests;
pub mod xy;

pub use error::PlotError;
pub use series::{Samples, Source};
pub use spec::{Body, Figure};

use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// Draws the figures of `recording`: the `plots:` section of `plots_file` (a diagram) if given,
/// else the one stored in the recording; writes `out/<file>.png` and `.svg` and returns them.
pub fn plot_recording(recording: &Path, plots_file: Option<&Path>, out: &Path) -> Result<Vec<PathBuf>, PlotError> {
    if !recording.is_file() {
        return Err(PlotError::Read(format!("recording {} does not exist", recording.display())));
    }
    let header = recording::header(recording)?;
    let figures = match plots_file {
        Some(p) => {
            if !p.is_file() {
                return Err(PlotError::Read(format!("plots file {} does not exist", p.display())));
            }
            let text = std::fs::read_to_string(p)
                .map_err(|e| PlotError::Read(format!("cannot read plots file {}: {e}", p.display())))?;
            spec::parse(&text, &p.display().to_string())?
        }
        None => match recording::plots_text(&header) {
            Some(text) => spec::parse(text, &format!("recording {}", recording.display()))?,
            None => return Err(PlotError::NoPlots { recording: recording.to_path_buf() }),
        },
    };
    let src = recording::stream(recording, &header, &figures)?;
    draw_all(&src, &figures, out)
}

/// A figure with its data, ready to draw.
enum Ready {
    Time(panels::TimeFigure),
    Xy(xy::XyFigure),
}

/// Extracts every figure's data from `src` (all errors come before any file is written), then
/// writes `out/<file>.png` and `out/<file>.svg` for each; returns the files written.
pub fn draw_all(src: &dyn Source, figures: &[Figure], out: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let ready = figures
        .iter()
        .map(|f| match &f.body {
            Body::Time(p) => panels::prepare(f, p, src).map(Ready::Time),
            Body::Xy(v) => xy::prepare(f, v, src).map(Ready::Xy),
        })
        .collect::<Result<Vec<_>, _>>()?;
    std::fs::create_dir_all(out).map_err(|e| PlotError::Write { path: out.to_path_buf(), msg: e.to_string() })?;
    font::register().map_err(|msg| PlotError::Write { path: out.to_path_buf(), msg })?;
    let mut written = Vec::with_capacity(2 * figures.len());
    for (f, r) in figures.iter().zip(&ready) {
        let png = out.join(format!("{}.png", f.file));
        let svg = out.join(format!("{}.svg", f.file));
        fn fail(path: &Path) -> impl Fn(String) -> PlotError + '_ {
            move |msg| PlotError::Write { path: path.to_path_buf(), msg }
        }
        match r {
            Ready::Time(t) => {
                let bitmap = raster::GoodText::new(BitMapBackend::new(&png, t.size)).map_err(fail(&png))?;
                panels::draw(t, &bitmap.into_drawing_area()).map_err(fail(&png))?;
                panels::draw(t, &SVGBackend::new(&svg, t.size).into_drawing_area()).map_err(fail(&svg))?;
            }
            Ready::Xy(x) => {
                let bitmap = raster::GoodText::new(BitMapBackend::new(&png, x.size)).map_err(fail(&png))?;
                xy::draw(x, &bitmap.into_drawing_area()).map_err(fail(&png))?;
                xy::draw(x, &SVGBackend::new(&svg, x.size).into_drawing_area()).map_err(fail(&svg))?;
            }
        }
        written.push(png);
        written.push(svg);
    }
    Ok(written)
}
