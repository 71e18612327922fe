//! Was a pair alone when it lost separation? A third party within `R_d` of
//! either vehicle during the pair's approach (docs/MODEL.md §14): the premise
//! of the law's pairwise guarantee does not hold for that loss.
//!
//! Why: the guarantee (docs/MODEL.md §9) and the labels (`attribution.rs`) are
//! pairwise. In a fleet a third vehicle or an obstacle can block the turn that
//! would have saved a pair, so the attributable count mixes losses the
//! pairwise guarantee speaks for with losses it does not. This splits them,
//! without excusing either: both stay attributable.

use crate::model::geometry::Vec2;
use crate::model::modes::Other;
use crate::model::scenario::Obstacle;
use crate::record::metrics::Pair;
use crate::record::rows::TrajectoryRow;

/// The flown run's positions per tick, and its obstacles, for [`Crowding::crowded`].
#[derive(Debug, Clone)]
pub struct Crowding {
    /// Per tick from 0: each vehicle present, by id.
    ticks: Vec<Vec<(u32, Vec2)>>,
    /// Each obstacle's centre and radius, by index.
    obstacles: Vec<(Vec2, f64)>,
    r_detect: f64,
}

impl Crowding {
    /// From a run's rows (any order), its obstacles and `R_d`.
    pub fn new(rows: &[TrajectoryRow], obstacles: &[Obstacle], r_detect: f64) -> Self {
        let last = rows.iter().map(|r| r.tick).max().map_or(0, |t| t as usize + 1);
        let mut ticks: Vec<Vec<(u32, Vec2)>> = vec![Vec::new(); last];
        for r in rows {
            ticks[r.tick as usize].push((r.id, r.kin.position()));
        }
        let obstacles = obstacles.iter().map(|o| (Vec2::new(o.center[0], o.center[1]), o.radius)).collect();
        Crowding { ticks, obstacles, r_detect }
    }

    /// Did a third party (another vehicle, or another obstacle) come within
    /// `R_d` of either party of `pair` on some tick of the pair's approach:
    /// from the last tick the pair came within `R_d` up to `tick` (the loss)?
    /// Distances as the metrics take them: centre to centre, an obstacle's surface.
    pub fn crowded(&self, pair: Pair, tick: u64) -> bool {
        let mut t = tick as usize;
        while let Some(at) = self.ticks.get(t) {
            let Some(a) = find(at, pair.0) else { return false };
            let b = match pair.1 {
                Other::Vehicle(id) => match find(at, id) {
                    Some(b) => Party::Vehicle(id, b),
                    None => return false,
                },
                Other::Obstacle(k) => Party::Obstacle(k),
            };
            if self.distance(a, b) >= self.r_detect {
                return false;
            }
            if self.third_near(at, pair.0, a, b) {
                return true;
            }
            let Some(before) = t.checked_sub(1) else { return false };
            t = before;
        }
        false
    }

    /// Is a party other than `a_id` (at `a`) and `b` within `R_d` of either, on tick `at`?
    fn third_near(&self, at: &[(u32, Vec2)], a_id: u32, a: Vec2, b: Party) -> bool {
        let near = |x: Vec2, party: Party| self.distance(x, party) < self.r_detect;
        let vehicles = at.iter().filter(|&&(id, _)| id != a_id && !matches!(b, Party::Vehicle(b_id, _) if b_id == id));
        let obstacles = (0..self.obstacles.len() as u32).filter(|&k| !matches!(b, Party::Obstacle(b_k) if b_k == k));
        let b_position = match b {
            Party::Vehicle(_, p) => Some(p),
            Party::Obstacle(_) => None,
        };
        let mut parties = vehicles.map(|&(id, p)| Party::Vehicle(id, p)).chain(obstacles.map(Party::Obstacle));
        parties.any(|third| near(a, third) || b_position.is_some_and(|pb| near(pb, third)))
    }

    /// Distance from a vehicle at `x` to `party`: centre to centre, or to an obstacle's surface.
    fn distance(&self, x: Vec2, party: Party) -> f64 {
        match party {
            Party::Vehicle(_, p) => (x - p).norm(),
            Party::Obstacle(k) => {
                let (c, r) = self.obstacles[k as usize];
                (x - c).norm() - r
            }
        }
    }
}

/// The other party of a pair, or a third party, on one tick.
#[derive(Debug, Clone, Copy)]
enum Party {
    Vehicle(u32, Vec2),
    Obstacle(u32),
}

fn find(at: &[(u32, Vec2)], id: u32) -> Option<Vec2> {
    at.iter().find(|(i, _)| *i == id).map(|&(_, p)| p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dynamics::Kinematics;
    use crate::model::modes::Mode;
    use crate::proto::to_world::StateReport;

    /// Rows of vehicles flying along given tracks: `track(id, tick)` -> position.
    fn rows(ids: &[u32], ticks: u64, track: impl Fn(u32, u64) -> (f64, f64)) -> Vec<StateReport> {
        let mut out = Vec::new();
        for tick in 0..ticks {
            for &id in ids {
                let (x, y) = track(id, tick);
                let kin = Kinematics { x, y, psi: 0.0, v: 5.0 };
                out.push(StateReport { tick, t: tick as f64 * 0.01, id, kin, omega: 0.0, mode: Mode::Safe });
            }
        }
        out
    }

    /// A head-on pair on the x axis, closing 0.1 m a tick from 6 m apart:
    /// within R_d = 3 from tick 31, within 1 m from tick 51.
    fn head_on(id: u32, tick: u64) -> (f64, f64) {
        let x = 3.0 - 0.05 * tick as f64;
        if id == 0 {
            (-x, 0.0)
        } else {
            (x, 0.0)
        }
    }

    #[test]
    fn a_pair_alone_is_not_crowded() {
        let c = Crowding::new(&rows(&[0, 1], 60, head_on), &[], 3.0);
        assert!(!c.crowded(Pair(0, Other::Vehicle(1)), 52));
    }

    #[test]
    fn a_third_vehicle_near_either_party_during_the_approach_crowds_it() {
        // Vehicle 2 flies beside vehicle 1, 2.5 m off, for the whole run.
        let beside = |id: u32, tick: u64| if id == 2 { (head_on(1, tick).0, 2.5) } else { head_on(id, tick) };
        let c = Crowding::new(&rows(&[0, 1, 2], 60, beside), &[], 3.0);
        assert!(c.crowded(Pair(0, Other::Vehicle(1)), 52));
        // 3.5 m off it is never within R_d of either.
        let far = |id: u32, tick: u64| if id == 2 { (head_on(1, tick).0, 3.5) } else { head_on(id, tick) };
        let c = Crowding::new(&rows(&[0, 1, 2], 60, far), &[], 3.0);
        assert!(!c.crowded(Pair(0, Other::Vehicle(1)), 52));
    }

    #[test]
    fn a_third_party_gone_before_the_pair_met_does_not_crowd_it() {
        // Vehicle 2 is beside vehicle 0 until tick 20, then 50 m away; the
        // pair comes within R_d at tick 31.
        let early = |id: u32, tick: u64| match id {
            2 if tick < 20 => (head_on(0, tick).0, 1.0),
            2 => (0.0, 50.0),
            _ => head_on(id, tick),
        };
        let c = Crowding::new(&rows(&[0, 1, 2], 60, early), &[], 3.0);
        assert!(!c.crowded(Pair(0, Other::Vehicle(1)), 52));
        // Gone only at tick 40, inside the approach: crowded.
        let late = |id: u32, tick: u64| match id {
            2 if tick < 40 => (head_on(0, tick).0, 1.0),
            2 => (0.0, 50.0),
            _ => head_on(id, tick),
        };
        let c = Crowding::new(&rows(&[0, 1, 2], 60, late), &[], 3.0);
        assert!(c.crowded(Pair(0, Other::Vehicle(1)), 52));
    }

    #[test]
    fn obstacles_crowd_by_their_surface_and_a_pairs_own_obstacle_does_not() {
        // An obstacle of radius 1 centred 3.5 m off the axis: its surface 2.5 m from the track.
        let near = [Obstacle { center: [0.0, 3.5], radius: 1.0 }];
        let c = Crowding::new(&rows(&[0, 1], 60, head_on), &near, 3.0);
        assert!(c.crowded(Pair(0, Other::Vehicle(1)), 52));
        // A vehicle's loss against that obstacle with nothing else near: alone.
        let c = Crowding::new(&rows(&[0], 60, |_, t| (0.0, 0.5 + 0.01 * t as f64)), &near, 3.0);
        assert!(!c.crowded(Pair(0, Other::Obstacle(0)), 59));
        // The second vehicle near that obstacle's approach crowds it.
        let both = |id: u32, t: u64| if id == 0 { (0.0, 0.5 + 0.01 * t as f64) } else { (2.0, 0.5) };
        let c = Crowding::new(&rows(&[0, 1], 60, both), &near, 3.0);
        assert!(c.crowded(Pair(0, Other::Obstacle(0)), 59));
    }
}
