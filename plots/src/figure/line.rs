//! The line figure: curves, horizontal reference lines and error bars over a
//! linear x and y range, with a legend; the time plots and
//! [`crate::line_chart`] are drawn on it.

use crate::figure::axes::draw_mesh;
use crate::figure::canvas::{err, Drawn, Figure, Target, MARGIN, X_LABEL_AREA, Y_LABEL_AREA};
use crate::figure::clip::clip_polyline;
use crate::figure::legend::{draw_legend, layout, LegendEntry, Swatch};
use crate::figure::stroke::{draw_polyline, Stroke};
use plotters::coord::Shift;
use plotters::prelude::*;

/// One curve of a [`LineFigure`].
#[derive(Debug, Clone)]
pub(crate) struct Curve {
    pub label: String,
    pub color: RGBColor,
    pub stroke: Stroke,
    pub width: u32,
    /// Polylines: a curve breaks where its data has a gap.
    pub segments: Vec<Vec<(f64, f64)>>,
    /// Filled dots at the data points.
    pub markers: bool,
    /// `(x, y, half-width)` error bars.
    pub errors: Vec<(f64, f64, f64)>,
}

/// A horizontal reference line across the chart.
#[derive(Debug, Clone)]
pub(crate) struct HLine {
    pub label: String,
    pub y: f64,
    pub color: RGBColor,
    pub stroke: Stroke,
}

/// Curves over a linear x and y range, with reference lines and a legend.
#[derive(Debug, Clone)]
pub(crate) struct LineFigure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub x_range: (f64, f64),
    pub y_range: (f64, f64),
    pub curves: Vec<Curve>,
    pub hlines: Vec<HLine>,
    /// Legend lines without a swatch, after the entries.
    pub notes: Vec<String>,
}

impl Figure for LineFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, target: Target) -> Drawn {
        let (main, strip) = layout(root, &self.title)?;
        let (x0, x1) = self.x_range;
        let (y0, y1) = self.y_range;
        let mut chart = ChartBuilder::on(&main)
            .margin(MARGIN)
            .x_label_area_size(X_LABEL_AREA)
            .y_label_area_size(Y_LABEL_AREA)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        draw_mesh(&mut chart, &self.x_label, &self.y_label)?;
        let area = chart.plotting_area();
        let mut legend = Vec::new();
        for h in &self.hlines {
            if h.y >= y0 && h.y <= y1 {
                draw_polyline(area, vec![(x0, h.y), (x1, h.y)], h.stroke, h.color.stroke_width(2), target)?;
            }
            legend.push(LegendEntry::new(Swatch::Line { color: h.color, stroke: h.stroke, width: 2 }, h.label.clone()));
        }
        for c in &self.curves {
            let style = c.color.stroke_width(c.width);
            for seg in &c.segments {
                for part in clip_polyline(seg, (x0, x1), (y0, y1)) {
                    draw_polyline(area, part, c.stroke, style, target)?;
                }
            }
            for &(x, y, e) in &c.errors {
                let (lo, hi) = ((y - e).max(y0), (y + e).min(y1));
                if x >= x0 && x <= x1 && lo <= hi && e > 0.0 {
                    area.draw(&ErrorBar::new_vertical(x, lo, y.clamp(lo, hi), hi, c.color.stroke_width(2), 12))
                        .map_err(err)?;
                }
            }
            if c.markers {
                for &(x, y) in c.segments.iter().flatten() {
                    if x >= x0 && x <= x1 && y >= y0 && y <= y1 {
                        area.draw(&Circle::new((x, y), 5, c.color.filled())).map_err(err)?;
                    }
                }
            }
            let swatch = if c.markers {
                Swatch::LineDot { color: c.color, width: c.width }
            } else {
                Swatch::Line { color: c.color, stroke: c.stroke, width: c.width }
            };
            legend.push(LegendEntry::new(swatch, c.label.clone()));
        }
        for n in &self.notes {
            legend.push(LegendEntry::new(Swatch::None, n.clone()));
        }
        draw_legend(&strip, &legend, target)
    }
}
