//! What every figure stands on: its size, fonts and margins, the backend it
//! is drawn into, and writing one drawing to PNG and SVG.

use crate::error::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// Every figure's size in pixels (PNG) and user units (SVG).
pub(crate) const SIZE: (u32, u32) = (1200, 900);
/// Width of the legend strip right of the chart [px].
pub(crate) const LEGEND_W: u32 = 250;
pub(crate) const FONT: &str = "sans-serif";
pub(crate) const TITLE_SIZE: f64 = 28.0;
pub(crate) const AXIS_DESC_SIZE: f64 = 22.0;
pub(crate) const TICK_SIZE: f64 = 18.0;
pub(crate) const LEGEND_SIZE: f64 = 18.0;
pub(crate) const MARGIN: u32 = 15;
pub(crate) const X_LABEL_AREA: u32 = 65;
pub(crate) const Y_LABEL_AREA: u32 = 85;

/// Drawing errors, flattened to their message (the backends' error types differ).
pub(crate) type Drawn = Result<(), String>;

/// Which file a figure is being drawn into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Target {
    Png,
    Svg,
}

impl Target {
    /// Downward nudge of vertically centred text [px]: plotters' ab_glyph
    /// rasterizer sets it a few pixels high, the SVG viewer centres it itself.
    pub fn text_dy(self) -> i32 {
        match self {
            Target::Png => 3,
            Target::Svg => 0,
        }
    }
}

/// A figure that can be drawn on any backend.
pub(crate) trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, target: Target) -> Drawn;
}

pub(crate) fn err<E: std::error::Error + Send + Sync>(e: DrawingAreaErrorKind<E>) -> String {
    e.to_string()
}

/// `stem` with `.ext` appended (not replacing a dot already in the name).
pub(crate) fn with_ext(stem: &Path, ext: &str) -> PathBuf {
    let mut s: OsString = stem.as_os_str().to_owned();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// Draws `fig` into `<stem>.png` and `<stem>.svg`; returns both paths.
pub(crate) fn write_both(stem: &Path, fig: &impl Figure) -> Result<Vec<PathBuf>, PlotError> {
    let png = with_ext(stem, "png");
    let svg = with_ext(stem, "svg");
    if !crate::font::register_font() {
        return Err(PlotError::Font { path: png });
    }
    {
        let draw_err = |message| PlotError::Draw { path: png.clone(), message };
        let root = BitMapBackend::new(&png, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(err).map_err(draw_err)?;
        fig.draw(&root, Target::Png).map_err(draw_err)?;
        root.present().map_err(err).map_err(draw_err)?;
    }
    {
        let draw_err = |message| PlotError::Draw { path: svg.clone(), message };
        let root = SVGBackend::new(&svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(err).map_err(draw_err)?;
        fig.draw(&root, Target::Svg).map_err(draw_err)?;
        root.present().map_err(err).map_err(draw_err)?;
    }
    Ok(vec![png, svg])
}

/// Creates `dir` (and its parents) unless it is empty or exists.
pub(crate) fn create_dir(dir: &Path, for_file: &Path) -> Result<(), PlotError> {
    if dir.as_os_str().is_empty() {
        return Ok(());
    }
    std::fs::create_dir_all(dir).map_err(|source| PlotError::CreateDir { path: for_file.to_path_buf(), source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extensions_are_appended() {
        assert_eq!(with_ext(Path::new("/a/sweep_r0.5"), "png"), PathBuf::from("/a/sweep_r0.5.png"));
    }
}
