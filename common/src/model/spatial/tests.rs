//! The grid against a scan of every point: the same neighbours, the same nearest.

use super::*;
use proptest::prelude::*;

/// Every point within `r` of `p`, by a scan in index order.
fn scan_within(points: &[Vec2], p: Vec2, r: f64) -> Vec<u32> {
    (0..points.len() as u32).filter(|&j| (p - points[j as usize]).norm() < r).collect()
}

/// The nearest point other than `skip`, by a scan in index order (first on a tie).
fn scan_nearest(points: &[Vec2], p: Vec2, skip: usize) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    for (j, q) in points.iter().enumerate() {
        let d = (p - q).norm();
        if j != skip && d < best.map_or(f64::INFINITY, |b| b.1) {
            best = Some((j, d));
        }
    }
    best
}

fn within(g: &Grid, points: &[Vec2], p: Vec2, r: f64) -> Vec<u32> {
    let mut near = Vec::new();
    g.near(p, r, &mut near);
    assert!(near.windows(2).all(|w| w[0] < w[1]), "candidates ascending, once each");
    near.retain(|&j| (p - points[j as usize]).norm() < r);
    near
}

#[test]
fn points_exactly_at_the_radius_and_on_cell_corners() {
    // Cells of 3: (3, 0), (0, 3), (3, 3) sit on cell corners; (3, 0) and (0, 3) are exactly at r = 3 from the origin.
    let points = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(3.0, 0.0),
        Vec2::new(0.0, 3.0),
        Vec2::new(3.0, 3.0),
        Vec2::new(-3.0, -3.0),
        Vec2::new(2.999_999_999, 0.0),
        Vec2::new(-0.0, 6.0),
    ];
    let g = Grid::new(points.clone(), 3.0);
    for (i, p) in points.iter().enumerate() {
        for r in [3.0, 3.000_000_001, 4.25, 0.5] {
            assert_eq!(within(&g, &points, *p, r), scan_within(&points, *p, r), "point {i} r {r}");
        }
        assert_eq!(g.nearest(*p, i, |j| (p - points[j]).norm()), scan_nearest(&points, *p, i), "point {i}");
    }
    // Origin: (3,0) and (0,3) at exactly 3 are not within 3; (2.999999999, 0) is.
    assert_eq!(within(&g, &points, points[0], 3.0), vec![0, 5]);
}

#[test]
fn ties_go_to_the_smallest_index_and_far_points_are_found() {
    // Four points at distance 10 from the origin, the last one listed first in its cell order.
    let points = vec![
        Vec2::new(0.0, 0.0),
        Vec2::new(0.0, -10.0),
        Vec2::new(10.0, 0.0),
        Vec2::new(-10.0, 0.0),
        Vec2::new(0.0, 10.0),
    ];
    let g = Grid::new(points.clone(), 1.0);
    assert_eq!(g.nearest(points[0], 0, |j| (points[0] - points[j]).norm()), Some((1, 10.0)));
    // Alone: nothing is nearest.
    let alone = Grid::new(vec![Vec2::new(1.0, 1.0)], 3.0);
    assert_eq!(alone.nearest(Vec2::new(1.0, 1.0), 0, |_| unreachable!()), None);
    // One far outlier grows the cells instead of the memory, and is still found.
    let outlier = vec![Vec2::new(0.0, 0.0), Vec2::new(1e9, -1e9)];
    let g = Grid::new(outlier.clone(), 3.0);
    assert!(g.width * g.height <= CELLS_PER_POINT * 2 + 64);
    assert_eq!(g.nearest(outlier[0], 0, |j| (outlier[0] - outlier[j]).norm()), scan_nearest(&outlier, outlier[0], 0));
}

#[test]
fn non_finite_points_are_everyones_candidates() {
    let points = vec![Vec2::new(0.0, 0.0), Vec2::new(f64::NAN, 0.0), Vec2::new(1.0, 0.0)];
    let g = Grid::new(points.clone(), 3.0);
    let mut near = Vec::new();
    g.near(points[0], 3.0, &mut near);
    assert_eq!(near, vec![0, 1, 2]);
    g.near(points[1], 3.0, &mut near);
    assert_eq!(near, vec![0, 1, 2], "from a NaN point every point is a candidate");
    assert_eq!(g.nearest(points[0], 0, |j| (points[0] - points[j]).norm()), Some((2, 1.0)));
}

fn coordinate() -> impl Strategy<Value = f64> {
    // Whole and half metres put many points on cell edges and at exactly a radius apart.
    prop_oneof![(-40i32..40).prop_map(|k| k as f64 * 1.5), -60.0..60.0f64]
}

proptest! {
    #[test]
    fn neighbour_query_equals_a_scan(
        points in proptest::collection::vec((coordinate(), coordinate()).prop_map(|(x, y)| Vec2::new(x, y)), 1..80),
        cell in prop_oneof![Just(3.0), Just(1.5), 0.1..20.0f64],
        r in prop_oneof![Just(3.0), Just(1.5), 0.0..3.0f64],
    ) {
        let r = r.min(cell);
        let g = Grid::new(points.clone(), cell);
        for (i, p) in points.iter().enumerate() {
            prop_assert_eq!(within(&g, &points, *p, r), scan_within(&points, *p, r));
            prop_assert_eq!(g.nearest(*p, i, |j| (p - points[j]).norm()), scan_nearest(&points, *p, i));
        }
    }
}
