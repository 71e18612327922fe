//! A generic line chart with optional error bars, for sweeps.

use crate::error::PlotError;
use crate::figure::{color, create_dir, padded, write_both, Curve, LineFigure, Stroke};
use std::path::{Path, PathBuf};

/// One line of a [`line_chart`].
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub label: String,
    /// `(x, y, error bar half-width)`; points with a non-finite x or y are left out.
    pub points: Vec<(f64, f64, Option<f64>)>,
}

/// Draws `series` as lines with dots (and error bars where given) into
/// `<path_stem>.png` and `<path_stem>.svg`; returns the paths written.
/// The extension is appended, so a stem may contain dots (`sweep_r0.5`).
pub fn line_chart(
    path_stem: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<Vec<PathBuf>, PlotError> {
    if let Some(dir) = path_stem.parent() {
        create_dir(dir, path_stem)?;
    }
    write_both(path_stem, &figure(title, x_label, y_label, series))
}

fn figure(title: &str, x_label: &str, y_label: &str, series: &[Series]) -> LineFigure {
    let (mut x_lo, mut x_hi, mut y_lo, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    let mut curves = Vec::new();
    for (k, s) in series.iter().enumerate() {
        let mut pts: Vec<(f64, f64)> = Vec::new();
        let mut errors = Vec::new();
        for &(x, y, e) in &s.points {
            if !(x.is_finite() && y.is_finite()) {
                continue;
            }
            let e = e.filter(|e| e.is_finite() && *e > 0.0);
            let half = e.unwrap_or(0.0);
            x_lo = x_lo.min(x);
            x_hi = x_hi.max(x);
            y_lo = y_lo.min(y - half);
            y_hi = y_hi.max(y + half);
            pts.push((x, y));
            if let Some(e) = e {
                errors.push((x, y, e));
            }
        }
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        curves.push(Curve {
            label: s.label.clone(),
            color: color(k),
            stroke: Stroke::Solid,
            width: 2,
            segments: vec![pts],
            markers: true,
            errors,
        });
    }
    if !(x_lo.is_finite() && y_lo.is_finite()) {
        // Nothing to draw (every cell failed, or the key is not a number): an
        // empty frame, not infinite ranges (which would never finish drawing).
        (x_lo, x_hi, y_lo, y_hi) = (0.0, 1.0, 0.0, 1.0);
    }
    let x_range = if x_hi > x_lo { padded(x_lo, x_hi, 0.04, 0.0) } else { padded(x_lo, x_hi, 0.0, 2.0) };
    let y_range =
        if y_hi > y_lo { padded(y_lo, y_hi, 0.06, 0.0) } else { padded(y_lo, y_hi, 0.0, y_hi.abs().max(1.0)) };
    LineFigure {
        title: title.to_string(),
        x_label: x_label.to_string(),
        y_label: y_label.to_string(),
        x_range,
        y_range,
        curves,
        hlines: Vec::new(),
        notes: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_cover_error_bars_and_skip_non_finite_points() {
        let s =
            Series { label: "a".into(), points: vec![(0.0, 1.0, Some(0.5)), (2.0, 3.0, None), (f64::NAN, 9.0, None)] };
        let f = figure("t", "x", "y", &[s]);
        assert!(f.x_range.0 < 0.0 && f.x_range.1 > 2.0);
        assert!(f.y_range.0 < 0.5 && f.y_range.1 > 3.0 && f.y_range.1 < 9.0);
        assert_eq!(f.curves[0].errors, vec![(0.0, 1.0, 0.5)]);
        // A single point still gets a range of positive width in both axes.
        let one = Series { label: "b".into(), points: vec![(1.0, 1.0, None)] };
        let f = figure("t", "x", "y", &[one]);
        assert!(f.x_range.1 > f.x_range.0 && f.y_range.1 > f.y_range.0);
        // No finite point at all: finite ranges (a sweep whose every cell failed).
        let none = Series { label: "c".into(), points: vec![(f64::NAN, f64::INFINITY, None)] };
        let f = figure("t", "x", "y", &[none]);
        assert!(
            f.x_range.0.is_finite() && f.x_range.1.is_finite() && f.y_range.0.is_finite() && f.y_range.1.is_finite()
        );
    }
}
