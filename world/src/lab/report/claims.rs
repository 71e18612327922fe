//! The claims RESULTS.md makes, each checked against the data it sits beside:
//! a sentence with a number or a comparison is written only when its check
//! holds, and `report` stops (writing nothing) when one does not.

use uavca_common::model::feasibility::Row;

/// The claims that did not hold, by their text.
#[derive(Debug, thiserror::Error)]
#[error("RESULTS.md would claim what its tables do not show:\n- {}", .0.join("\n- "))]
pub struct Unsupported(pub Vec<String>);

/// Collects the claims of one report.
#[derive(Debug, Default)]
pub struct Claims {
    failed: Vec<String>,
}

impl Claims {
    /// Writes `text` into `md` when `holds`; otherwise keeps it as a failure.
    pub fn say(&mut self, md: &mut String, text: impl Into<String>, holds: bool) {
        let text = text.into();
        if holds {
            md.push_str(&text);
        } else {
            self.failed.push(text);
        }
    }

    /// Ok when every claim held.
    pub fn finish(self) -> Result<(), Unsupported> {
        if self.failed.is_empty() {
            Ok(())
        } else {
            Err(Unsupported(self.failed))
        }
    }
}

/// The crossover of the feasibility table: the smallest encounter angle whose
/// cooperative limit exceeds `r_act` (where a law first acting at `r_act`
/// starts inside the limit), with the sentence saying so. The check: the
/// table splits there, every wider row above `r_act` and every narrower one
/// at or below it; a table that does not split (not monotone across
/// `r_act`) fails, whatever the sentence says.
pub fn crossover(rows: &[Row], r_act: f64, name: &str) -> (String, bool) {
    let first = rows.iter().position(|r| r.cooperative > r_act);
    let splits = |k: usize| rows.iter().enumerate().all(|(i, r)| (r.cooperative > r_act) == (i >= k));
    match first {
        None => (format!("{name} = {r_act} m is outside the cooperative limit for every encounter of the table"), splits(rows.len())),
        Some(0) => (format!("{name} = {r_act} m is inside the cooperative limit for every encounter of the table"), splits(0)),
        Some(k) => (
            format!(
                "{name} = {r_act} m is inside the cooperative limit for every encounter of {:.0} degrees or wider ({:.0} degrees: {:.3} m) and outside it for every narrower one ({:.0} degrees: {:.3} m)",
                rows[k].angle_deg, rows[k].angle_deg, rows[k].cooperative, rows[k - 1].angle_deg, rows[k - 1].cooperative
            ),
            splits(k),
        ),
    }
}

/// The places where a series measured against increasing delay gets better:
/// `(delay before, value before, delay after, value after)` for every step up
/// by more than `tolerance` (min separation growing with the delay).
pub fn improvements(points: &[(f64, f64)], tolerance: f64) -> Vec<(f64, f64, f64, f64)> {
    points.windows(2).filter(|w| w[1].1 > w[0].1 + tolerance).map(|w| (w[0].0, w[0].1, w[1].0, w[1].1)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use uavca_common::model::feasibility::{table, Turn};

    #[test]
    fn the_crossover_is_read_from_the_table() {
        let rows = table(5.0, 5.0, 1.0);
        let (text, holds) = crossover(&rows, 1.5, "R_c^i");
        assert!(holds, "{text}");
        // The limit at 75 degrees is below 1.5 m and at 90 above (measured 1.413 and 1.586).
        assert!(text.contains("90 degrees or wider"), "{text}");
    }

    #[test]
    fn a_doctored_table_fails_the_claim() {
        let mut rows = table(5.0, 5.0, 1.0);
        // Doctored: a narrow encounter whose limit is above R_c^i, so the table no longer splits.
        rows[1] = Row { cooperative: 1.9, cooperative_turns: (Turn::Left, Turn::Right), ..rows[1] };
        let (text, holds) = crossover(&rows, 1.5, "R_c^i");
        assert!(!holds, "{text}");
        let mut claims = Claims::default();
        let mut md = String::new();
        claims.say(&mut md, text, holds);
        assert!(md.is_empty());
        let e = claims.finish().unwrap_err();
        assert!(e.to_string().contains("do not show"), "{e}");
    }

    #[test]
    fn improvements_with_the_delay_are_found() {
        let pts = [(0.0, 1.2), (0.1, 1.0), (0.14, 0.177), (0.16, 0.285), (0.18, 0.2)];
        assert_eq!(improvements(&pts, 1e-3), vec![(0.14, 0.177, 0.16, 0.285)]);
        assert!(improvements(&[(0.0, 1.0), (0.1, 0.9)], 1e-3).is_empty());
    }
}
