//! The legend strip right of the chart: its entries and swatches, folding a
//! swarm's entries, drawing them, and the layout of title, chart and strip.

use crate::figure::canvas::{err, Drawn, Target, FONT, LEGEND_SIZE, LEGEND_W, MARGIN, TITLE_SIZE};
use crate::figure::stroke::{draw_polyline, Stroke};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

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

#[cfg(test)]
mod tests {
    use super::*;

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
