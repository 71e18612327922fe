//! The axes every figure shares: the mesh and its grid, short tick labels
//! and numbers, and ranges that are never empty.

use crate::figure::canvas::{err, AXIS_DESC_SIZE, FONT, TICK_SIZE};
use plotters::prelude::*;

pub(crate) const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);
pub(crate) const GRID_BOLD: RGBColor = RGBColor(215, 215, 215);

/// The mesh every figure shares: axis titles, short tick labels, the grid.
pub(crate) fn draw_mesh<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    x_desc: &str,
    y_desc: &str,
) -> Result<(), String> {
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .axis_desc_style((FONT, AXIS_DESC_SIZE))
        .label_style((FONT, TICK_SIZE))
        .light_line_style(GRID_LIGHT)
        .bold_line_style(GRID_BOLD)
        .draw()
        .map_err(err)
}

/// Axis tick labels: `2` rather than `2.0`, `0.25` rather than `0.25000000000000006`.
pub(crate) fn tick(v: &f64) -> String {
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// A number to about three significant digits, for notes.
pub(crate) fn short(v: f64) -> String {
    let a = v.abs();
    if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 10.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

/// A closed range that is never empty: `[lo, hi]` padded by `pad` of its
/// span, or widened to `min_span` around its middle.
pub(crate) fn padded(lo: f64, hi: f64, pad: f64, min_span: f64) -> (f64, f64) {
    if !lo.is_finite() || !hi.is_finite() || hi < lo {
        return (0.0, min_span);
    }
    let span = hi - lo;
    if span < min_span {
        let mid = 0.5 * (lo + hi);
        return (mid - 0.5 * min_span, mid + 0.5 * min_span);
    }
    (lo - pad * span, hi + pad * span)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_never_empty() {
        assert_eq!(padded(1.0, 1.0, 0.1, 2.0), (0.0, 2.0));
        assert_eq!(padded(0.0, 10.0, 0.1, 2.0), (-1.0, 11.0));
        assert_eq!(padded(f64::INFINITY, 1.0, 0.1, 2.0), (0.0, 2.0));
    }
    #[test]
    fn numbers_read_short() {
        assert_eq!(tick(&2.0), "2");
        assert_eq!(tick(&0.25000000000000006), "0.25");
        assert_eq!(tick(&-0.0), "0");
        assert_eq!(tick(&-1.5), "-1.5");
        assert_eq!(short(212.467), "212");
        assert_eq!(short(31.927), "31.9");
        assert_eq!(short(1.23456), "1.23");
    }
}
