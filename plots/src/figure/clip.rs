//! Clipping polylines to the chart's rectangle (Liang–Barsky).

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
}
