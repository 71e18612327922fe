//! A time series as polylines, broken where it has no value.

/// `(tick, t, value)` points, in tick order, as polylines broken where the
/// value is not finite or ticks are missing (more than `stride` apart).
pub(crate) fn time_segments(points: impl IntoIterator<Item = (u64, f64, f64)>, stride: u64) -> Vec<Vec<(f64, f64)>> {
    // A lone finite sample becomes a zero-length segment, so it still shows where it is.
    fn flush(out: &mut Vec<Vec<(f64, f64)>>, current: &mut Vec<(f64, f64)>) {
        match current.len() {
            0 => {}
            1 => out.push(vec![current[0], current[0]]),
            _ => out.push(std::mem::take(current)),
        }
        current.clear();
    }
    let mut out = Vec::new();
    let mut current: Vec<(f64, f64)> = Vec::new();
    let mut last_tick = None;
    for (tick, t, v) in points {
        let contiguous = last_tick.is_some_and(|last: u64| tick > last && tick <= last + stride);
        if !v.is_finite() || !contiguous {
            flush(&mut out, &mut current);
        }
        if v.is_finite() {
            current.push((t, v));
        }
        last_tick = Some(tick);
    }
    flush(&mut out, &mut current);
    out
}
