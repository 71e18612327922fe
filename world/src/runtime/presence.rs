//! Who flies which vehicle: admission of liveliness claims (docs/MODEL.md §7).
//! Zenoh merges same-key tokens, so each claim carries its session id
//! (`alive/<id>/<session>`) and the world admits the first live one.

use std::collections::{BTreeMap, BTreeSet};

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum PresenceChange {
    Admitted {
        id: u32,
        session: String,
    },
    Refused {
        id: u32,
        session: String,
        reason: String,
    },
    Left {
        id: u32,
        session: String,
    },
    /// A refused claim went away, or noise: nothing changes.
    Nothing,
}

#[derive(Debug, Clone, Default)]
pub struct Presence {
    roster: BTreeSet<u32>,
    owners: BTreeMap<u32, String>,
}

impl Presence {
    pub fn new(roster: impl IntoIterator<Item = u32>) -> Self {
        Presence { roster: roster.into_iter().collect(), owners: BTreeMap::new() }
    }

    pub fn is_live(&self, id: u32) -> bool {
        self.owners.contains_key(&id)
    }

    /// Vehicles of the roster that no agent flies.
    pub fn missing(&self) -> Vec<u32> {
        self.roster.iter().copied().filter(|id| !self.owners.contains_key(id)).collect()
    }

    pub fn joined(&mut self, id: u32, session: &str) -> PresenceChange {
        let session = session.to_string();
        if !self.roster.contains(&id) {
            let known: Vec<u32> = self.roster.iter().copied().collect();
            return PresenceChange::Refused {
                id,
                session,
                reason: format!("vehicle {id} is not in this run (its vehicles: {known:?})"),
            };
        }
        match self.owners.get(&id) {
            Some(owner) if *owner == session => PresenceChange::Nothing,
            Some(owner) => PresenceChange::Refused {
                id,
                session,
                reason: format!("vehicle {id} is already flown by a live agent (session {owner})"),
            },
            None => {
                self.owners.insert(id, session.clone());
                PresenceChange::Admitted { id, session }
            }
        }
    }

    pub fn left(&mut self, id: u32, session: &str) -> PresenceChange {
        if self.owners.get(&id).is_some_and(|o| o == session) {
            self.owners.remove(&id);
            PresenceChange::Left { id, session: session.to_string() }
        } else {
            PresenceChange::Nothing
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_claim_wins_and_a_restart_takes_over() {
        let mut p = Presence::new([0, 1]);
        assert!(matches!(p.joined(0, "a"), PresenceChange::Admitted { .. }));
        assert!(matches!(p.joined(0, "b"), PresenceChange::Refused { .. }));
        assert_eq!(p.left(0, "b"), PresenceChange::Nothing, "a refused claim leaving changes nothing");
        assert!(p.is_live(0));
        assert!(matches!(p.left(0, "a"), PresenceChange::Left { .. }));
        assert_eq!(p.missing(), vec![0, 1]);
        assert!(matches!(p.joined(0, "c"), PresenceChange::Admitted { .. }));
        assert!(matches!(p.joined(7, "d"), PresenceChange::Refused { .. }));
    }
}
