//! How lines are inked: the palette, the stroke patterns, and polylines
//! drawn in pixels (thinned, dashed, segment by segment in a PNG).

use crate::figure::canvas::{err, Drawn, Target};
use plotters::prelude::*;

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

#[cfg(test)]
mod tests {
    use super::*;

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
}
