//! What every figure shares, a file per part: the canvas (size, fonts,
//! writing one drawing to PNG and SVG), the ink (palette, strokes,
//! polylines), the axes, clipping, the legend strip, and the line figure
//! (curves, horizontal reference lines, error bars) on which the time plots
//! and [`crate::line_chart`] are drawn.

mod axes;
mod canvas;
mod clip;
mod legend;
mod line;
mod stroke;

pub(crate) use axes::{draw_mesh, padded, short};
pub(crate) use canvas::{create_dir, err, write_both, Drawn, Figure, Target, MARGIN, X_LABEL_AREA, Y_LABEL_AREA};
pub(crate) use legend::{draw_legend, layout, LegendEntry, Swatch};
pub(crate) use line::{Curve, HLine, LineFigure};
pub(crate) use stroke::{color, draw_polyline, Stroke};
