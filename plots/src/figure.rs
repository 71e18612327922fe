//! What every figure shares: writing one drawing to PNG and SVG, the legend
//! strip at the right of the chart, the palette, clipping, and a line figure
//! (curves, horizontal reference lines, error bars) on which the time plots
//! and [`crate::line_chart`] are drawn.

use crate::error::PlotError;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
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

/// Tableau 10: distinguishable, and none of them black (obstacles and reference lines are).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

pub(crate) fn color(index: usize) -> RGBColor {
    PALETTE[index % PALETTE.len()]
}

pub(crate) const GRID_LIGHT: RGBColor = RGBColor(238, 238, 238);
pub(crate) const GRID_BOLD: RGBColor = RGBColor(215, 215, 215);

/// How a line is stroked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Stroke {
    Solid,
    Dashed,
    Dotted,
    /// Short dashes, for small shapes.
    Fine,
}

impl Stroke {
    /// Dash and gap lengths [px], or `None` for a solid line.
    fn pattern(self) -> Option<(f64, f64)> {
        match self {
            Stroke::Solid => None,
            Stroke::Dashed => Some((12.0, 7.0)),
            Stroke::Dotted => Some((3.0, 5.0)),
            Stroke::Fine => Some((5.0, 4.0)),
        }
    }
}

/// Draws a polyline in `stroke` on an area of any coordinate system.
///
/// The work happens in pixels: points closer than a few pixels to the last
/// one kept are dropped, dashes are cut here, and in a PNG a wide line is
/// drawn segment by segment. plotters fills a wide polyline as one polygon
/// whose vertices it rounds to whole pixels, which makes runs of short,
/// nearly collinear segments (a simulated track) come out ragged and thin.
pub(crate) fn draw_polyline<DB: DrawingBackend, CT: CoordTranslate>(
    area: &DrawingArea<DB, CT>,
    points: Vec<CT::From>,
    stroke: Stroke,
    style: ShapeStyle,
    target: Target,
) -> Drawn {
    let base = area.get_base_pixel();
    let px: Vec<(i32, i32)> = points
        .iter()
        .map(|p| {
            let (x, y) = area.map_coordinate(p);
            (x - base.0, y - base.1)
        })
        .collect();
    let px = thin_out(&px, 3);
    if px.len() < 2 {
        return Ok(());
    }
    let pieces = match stroke.pattern() {
        None => vec![px],
        Some((on, off)) => dashes(&px, on, off),
    };
    let flat = area.strip_coord_spec();
    for piece in pieces {
        if target == Target::Png && style.stroke_width > 1 {
            for w in piece.windows(2) {
                flat.draw(&PathElement::new(vec![w[0], w[1]], style)).map_err(err)?;
            }
        } else if piece.len() >= 2 {
            flat.draw(&PathElement::new(piece, style)).map_err(err)?;
        }
    }
    Ok(())
}

/// Drops points less than `min_step` pixels (Manhattan) from the last point
/// kept; the first and the last point always stay.
fn thin_out(px: &[(i32, i32)], min_step: i32) -> Vec<(i32, i32)> {
    let mut out: Vec<(i32, i32)> = Vec::with_capacity(px.len());
    for (k, &p) in px.iter().enumerate() {
        let far = match out.last() {
            Some(l) => (p.0 - l.0).abs() + (p.1 - l.1).abs() >= min_step,
            None => true,
        };
        if far {
            out.push(p);
        } else if k + 1 == px.len() {
            if out.len() > 1 {
                out.pop();
            }
            out.push(p);
        }
    }
    out
}

/// The dashes of a polyline: pieces `on` pixels long, `off` apart, the pattern
/// running on across the vertices.
fn dashes(px: &[(i32, i32)], on: f64, off: f64) -> Vec<Vec<(i32, i32)>> {
    let round = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
    let mut out = Vec::new();
    let mut current: Vec<(i32, i32)> = vec![px[0]];
    let (mut solid, mut left) = (true, on);
    for w in px.windows(2) {
        let (a, b) = ((w[0].0 as f64, w[0].1 as f64), (w[1].0 as f64, w[1].1 as f64));
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let mut at = 0.0;
        while len - at > left {
            at += left;
            let p = round((a.0 + (b.0 - a.0) * at / len, a.1 + (b.1 - a.1) * at / len));
            if solid {
                current.push(p);
                out.push(std::mem::take(&mut current));
            } else {
                current = vec![p];
            }
            solid = !solid;
            left = if solid { on } else { off };
        }
        left -= len - at;
        if solid {
            current.push(w[1]);
        }
    }
    if solid && current.len() >= 2 {
        out.push(current);
    }
    out.retain(|d| d.len() >= 2);
    out
}

/// Axis tick labels: `2` rather than `2.0`, `0.25` rather than `0.25000000000000006`.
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

/// What a legend entry shows left of its label.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Swatch {
    Line {
        color: RGBColor,
        stroke: Stroke,
        width: u32,
    },
    /// A line with a filled dot on it (line charts).
    LineDot {
        color: RGBColor,
        width: u32,
    },
    HollowCircle(RGBColor),
    Cross(RGBColor),
    Dot(RGBColor),
    DashedCircle(RGBColor),
    /// No swatch: a note.
    None,
}

#[derive(Debug, Clone)]
pub(crate) struct LegendEntry {
    pub swatch: Swatch,
    /// One or more lines, separated by `\n`.
    pub label: String,
}

impl LegendEntry {
    pub fn new(swatch: Swatch, label: impl Into<String>) -> Self {
        LegendEntry { swatch, label: label.into() }
    }
}

/// Per-vehicle entries a legend lists before it folds the rest into one line.
pub(crate) const MAX_LEGEND_VEHICLES: usize = 12;

/// A legend that stays readable for a swarm: the first
/// [`MAX_LEGEND_VEHICLES`] line entries (one per vehicle), then one note for
/// the others, then every marker entry (start, goal, obstacle, ...).
pub(crate) fn fold_legend(entries: &[LegendEntry]) -> Vec<LegendEntry> {
    let is_line = |e: &&LegendEntry| matches!(e.swatch, Swatch::Line { .. } | Swatch::LineDot { .. });
    let lines: Vec<&LegendEntry> = entries.iter().filter(is_line).collect();
    if lines.len() <= MAX_LEGEND_VEHICLES + 1 {
        return entries.to_vec();
    }
    let mut out: Vec<LegendEntry> = lines[..MAX_LEGEND_VEHICLES].iter().map(|e| (*e).clone()).collect();
    out.push(LegendEntry::new(Swatch::None, format!("… and {} more", lines.len() - MAX_LEGEND_VEHICLES)));
    out.extend(entries.iter().filter(|e| !is_line(e)).cloned());
    out
}

/// Draws the legend entries from the top of `strip`, one under another
/// (folded by [`fold_legend`] when a swarm would overflow it).
pub(crate) fn draw_legend<DB: DrawingBackend>(
    strip: &DrawingArea<DB, Shift>,
    entries: &[LegendEntry],
    target: Target,
) -> Drawn {
    let folded = fold_legend(entries);
    let entries = folded.as_slice();
    if entries.is_empty() {
        return Ok(());
    }
    let line_h = (LEGEND_SIZE * 1.35) as i32;
    let gap = 8;
    let (x0, x1, tx) = (8, 48, 58);
    let rows: i32 = entries.iter().map(|e| e.label.lines().count().max(1) as i32).sum();
    let top = MARGIN as i32 + 5;
    let height = rows * line_h + (entries.len() as i32 - 1) * gap + 16;
    // A frame, so the strip reads as a legend.
    strip
        .draw(&Rectangle::new(
            [(2, top - 8), (LEGEND_W as i32 - 12, top - 8 + height)],
            ShapeStyle::from(&RGBColor(190, 190, 190)).stroke_width(1),
        ))
        .map_err(err)?;
    let text = TextStyle::from((FONT, LEGEND_SIZE).into_font()).color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
    let mut y = top + line_h / 2;
    for e in entries {
        let xm = (x0 + x1) / 2;
        match e.swatch {
            Swatch::Line { color, stroke, width } => {
                draw_polyline(strip, vec![(x0, y), (x1, y)], stroke, color.stroke_width(width), target)?;
            }
            Swatch::LineDot { color, width } => {
                draw_polyline(strip, vec![(x0, y), (x1, y)], Stroke::Solid, color.stroke_width(width), target)?;
                strip.draw(&Circle::new((xm, y), 4, color.filled())).map_err(err)?;
            }
            Swatch::HollowCircle(c) => strip.draw(&Circle::new((xm, y), 7, c.stroke_width(2))).map_err(err)?,
            Swatch::Cross(c) => strip.draw(&Cross::new((xm, y), 6, c.stroke_width(2))).map_err(err)?,
            Swatch::Dot(c) => strip.draw(&Circle::new((xm, y), 5, c.filled())).map_err(err)?,
            Swatch::DashedCircle(c) => {
                let r = 12.0;
                let pts: Vec<(i32, i32)> = (0..=48)
                    .map(|k| {
                        let a = k as f64 / 48.0 * std::f64::consts::TAU;
                        (xm + (r * a.cos()).round() as i32, y + (r * a.sin()).round() as i32)
                    })
                    .collect();
                draw_polyline(strip, pts, Stroke::Fine, c.stroke_width(2), target)?;
            }
            Swatch::None => {}
        }
        for (k, line) in e.label.lines().enumerate() {
            strip
                .draw(&Text::new(line.to_string(), (tx, y + k as i32 * line_h + target.text_dy()), text.clone()))
                .map_err(err)?;
        }
        y += e.label.lines().count().max(1) as i32 * line_h + gap;
    }
    Ok(())
}

/// The chart area and the legend strip right of it.
pub(crate) type ChartAndLegend<DB> = (DrawingArea<DB, Shift>, DrawingArea<DB, Shift>);

/// Splits the root into the title, the chart area and the legend strip.
pub(crate) fn layout<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<ChartAndLegend<DB>, String> {
    let below = root.margin(8, 0, 0, 0).titled(title, (FONT, TITLE_SIZE)).map_err(err)?;
    let (w, _) = below.dim_in_pixel();
    Ok(below.split_horizontally(w.saturating_sub(LEGEND_W)))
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

/// Clips a polyline to the rectangle `[x0, x1] x [y0, y1]`; the parts inside,
/// each a polyline of at least two points.
pub(crate) fn clip_polyline(points: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    for w in points.windows(2) {
        match clip_segment(w[0], w[1], x, y) {
            Some((a, b, a_clipped)) => {
                if a_clipped || current.is_empty() {
                    if current.len() >= 2 {
                        out.push(std::mem::take(&mut current));
                    }
                    current.clear();
                    current.push(a);
                }
                current.push(b);
                if b != w[1] {
                    out.push(std::mem::take(&mut current));
                }
            }
            None => {
                if current.len() >= 2 {
                    out.push(std::mem::take(&mut current));
                }
                current.clear();
            }
        }
    }
    if current.len() >= 2 {
        out.push(current);
    }
    out
}

type Point = (f64, f64);

/// Liang–Barsky: the part of segment `p q` inside the rectangle, and whether its start was moved.
fn clip_segment(p: Point, q: Point, x: (f64, f64), y: (f64, f64)) -> Option<(Point, Point, bool)> {
    let (dx, dy) = (q.0 - p.0, q.1 - p.1);
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (pk, qk) in [(-dx, p.0 - x.0), (dx, x.1 - p.0), (-dy, p.1 - y.0), (dy, y.1 - p.1)] {
        if pk == 0.0 {
            if qk < 0.0 {
                return None;
            }
        } else {
            let r = qk / pk;
            if pk < 0.0 {
                t0 = t0.max(r);
            } else {
                t1 = t1.min(r);
            }
        }
    }
    if t0 > t1 {
        return None;
    }
    let at = |t: f64| {
        if t == 0.0 {
            p
        } else if t == 1.0 {
            q
        } else {
            (p.0 + t * dx, p.1 + t * dy)
        }
    };
    Some((at(t0), at(t1), t0 > 0.0))
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_keeps_inside_parts_and_cuts_at_the_border() {
        let pts = [(0.0, 0.0), (1.0, 2.0), (2.0, 0.0), (3.0, 0.5)];
        let parts = clip_polyline(&pts, (0.0, 3.0), (0.0, 1.0));
        assert_eq!(parts.len(), 2);
        assert_eq!(parts[0], vec![(0.0, 0.0), (0.5, 1.0)]);
        assert_eq!(parts[1], vec![(1.5, 1.0), (2.0, 0.0), (3.0, 0.5)]);
        // Wholly inside: unchanged; wholly outside: nothing.
        assert_eq!(clip_polyline(&pts[2..], (0.0, 3.0), (0.0, 1.0)), vec![pts[2..].to_vec()]);
        assert!(clip_polyline(&[(0.0, 5.0), (1.0, 6.0)], (0.0, 3.0), (0.0, 1.0)).is_empty());
    }

    #[test]
    fn ranges_are_never_empty() {
        assert_eq!(padded(1.0, 1.0, 0.1, 2.0), (0.0, 2.0));
        assert_eq!(padded(0.0, 10.0, 0.1, 2.0), (-1.0, 11.0));
        assert_eq!(padded(f64::INFINITY, 1.0, 0.1, 2.0), (0.0, 2.0));
    }

    #[test]
    fn dashes_follow_the_pattern_across_vertices() {
        // 30 px along x then 30 px down, dashes of 10 with gaps of 5.
        let d = dashes(&[(0, 0), (30, 0), (30, 30)], 10.0, 5.0);
        assert_eq!(d[0], vec![(0, 0), (10, 0)]);
        assert_eq!(d[1], vec![(15, 0), (25, 0)]);
        assert_eq!(d[2], vec![(30, 0), (30, 10)]);
        assert_eq!(d[3], vec![(30, 15), (30, 25)]);
        assert_eq!(d.len(), 4);
        assert_eq!(thin_out(&[(0, 0), (1, 0), (2, 0), (3, 0), (4, 1), (5, 1)], 3), vec![(0, 0), (3, 0), (5, 1)]);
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

    #[test]
    fn extensions_are_appended() {
        assert_eq!(with_ext(Path::new("/a/sweep_r0.5"), "png"), PathBuf::from("/a/sweep_r0.5.png"));
    }

    #[test]
    fn a_swarm_legend_folds_into_a_dozen_lines_and_keeps_its_markers() {
        let line = |k: usize| {
            LegendEntry::new(Swatch::Line { color: BLACK, stroke: Stroke::Solid, width: 3 }, format!("UAV {k}"))
        };
        let mut entries: Vec<LegendEntry> = (0..100).map(line).collect();
        entries.push(LegendEntry::new(Swatch::Cross(BLACK), "goal"));
        let folded = fold_legend(&entries);
        assert_eq!(folded.len(), MAX_LEGEND_VEHICLES + 2);
        assert_eq!(folded[MAX_LEGEND_VEHICLES].label, "… and 88 more");
        assert_eq!(folded.last().unwrap().label, "goal");
        let few: Vec<LegendEntry> = (0..5).map(line).collect();
        assert_eq!(fold_legend(&few).len(), 5, "a small legend is left alone");
    }
}
