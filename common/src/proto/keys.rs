//! Every key expression of a run, built in one place, under `uavca/<run>/` (docs/MODEL.md §7).

/// Why a run name cannot be used in a key expression.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("run name {0:?}: expected 1 to 64 characters of [A-Za-z0-9_.-]")]
pub struct BadRunName(pub String);

/// What a data key of a run carries (see [`Keys::topic`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Topic {
    Truth(u32),
    State(u32),
    Picture(u32),
    Cmd(u32),
    Admission(u32),
    Control,
    /// Not a data key of this run.
    Other,
}

/// The selector parameter naming the vehicle a manifest is asked for.
pub const MANIFEST_VEHICLE: &str = "vehicle";

/// The keys of one run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Keys {
    prefix: String,
}

impl Keys {
    pub fn new(run: &str) -> Result<Self, BadRunName> {
        let ok = !run.is_empty()
            && run.len() <= 64
            && run.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-'));
        if !ok {
            return Err(BadRunName(run.to_string()));
        }
        Ok(Keys { prefix: format!("uavca/{run}") })
    }

    /// A run name made from any text (a scenario name): unsupported characters become `_`.
    pub fn sanitize(name: &str) -> String {
        let s: String = name
            .chars()
            .take(64)
            .map(|c| if c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-') { c } else { '_' })
            .collect();
        if s.is_empty() {
            "run".into()
        } else {
            s
        }
    }

    /// The run name, the `<run>` of `uavca/<run>/...`.
    pub fn run(&self) -> &str {
        &self.prefix["uavca/".len()..]
    }

    /// The manifests of every run on a router: how an agent without `--run` finds the only one.
    pub fn manifest_any() -> String {
        "uavca/*/manifest".to_string()
    }

    pub fn manifest(&self) -> String {
        format!("{}/manifest", self.prefix)
    }
    /// The selector an agent asks with: a manifest `selector` for vehicle
    /// `id` alone (`?vehicle=<id>`), so a fleet of N agents is sent N small
    /// manifests, not N copies of the whole fleet.
    pub fn manifest_for(selector: &str, id: u32) -> String {
        format!("{selector}?{MANIFEST_VEHICLE}={id}")
    }
    /// An agent's liveliness token: `alive/<id>/<session>`; the session part tells two claims apart.
    pub fn alive(&self, id: u32, session: &str) -> String {
        format!("{}/alive/{id}/{session}", self.prefix)
    }
    /// Every liveliness claim of vehicle `id`, whatever its session.
    pub fn alive_of(&self, id: u32) -> String {
        format!("{}/alive/{id}/*", self.prefix)
    }
    pub fn alive_all(&self) -> String {
        format!("{}/alive/*/*", self.prefix)
    }
    /// The world's own liveliness token: agents leave when it goes.
    pub fn world(&self) -> String {
        format!("{}/world", self.prefix)
    }
    pub fn admission(&self, id: u32) -> String {
        format!("{}/admission/{id}", self.prefix)
    }
    pub fn truth(&self, id: u32) -> String {
        format!("{}/truth/{id}", self.prefix)
    }
    pub fn state(&self, id: u32) -> String {
        format!("{}/state/{id}", self.prefix)
    }
    pub fn state_all(&self) -> String {
        format!("{}/state/*", self.prefix)
    }
    pub fn picture(&self, id: u32) -> String {
        format!("{}/picture/{id}", self.prefix)
    }
    pub fn truth_all(&self) -> String {
        format!("{}/truth/*", self.prefix)
    }
    pub fn admission_all(&self) -> String {
        format!("{}/admission/*", self.prefix)
    }
    pub fn picture_all(&self) -> String {
        format!("{}/picture/*", self.prefix)
    }
    pub fn cmd(&self, id: u32) -> String {
        format!("{}/cmd/{id}", self.prefix)
    }
    pub fn cmd_all(&self) -> String {
        format!("{}/cmd/*", self.prefix)
    }
    pub fn control(&self) -> String {
        format!("{}/control", self.prefix)
    }

    /// What a key of this run carries, by its kind and vehicle id.
    pub fn topic(&self, key: &str) -> Topic {
        let Some(rest) = key.strip_prefix(&self.prefix).and_then(|r| r.strip_prefix('/')) else { return Topic::Other };
        let mut parts = rest.split('/');
        let (kind, id, more) = (parts.next(), parts.next().and_then(|i| i.parse::<u32>().ok()), parts.next());
        match (kind, id, more) {
            (Some("control"), None, None) if !rest.contains('/') => Topic::Control,
            (Some("truth"), Some(id), None) => Topic::Truth(id),
            (Some("state"), Some(id), None) => Topic::State(id),
            (Some("picture"), Some(id), None) => Topic::Picture(id),
            (Some("cmd"), Some(id), None) => Topic::Cmd(id),
            (Some("admission"), Some(id), None) => Topic::Admission(id),
            _ => Topic::Other,
        }
    }

    /// The vehicle id in a `state/<id>`, `cmd/<id>` or `alive/<id>/<session>` key.
    pub fn id_of(&self, key: &str) -> Option<(u32, Option<String>)> {
        let rest = key.strip_prefix(&self.prefix)?.strip_prefix('/')?;
        let mut parts = rest.split('/');
        let _kind = parts.next()?;
        let id = parts.next()?.parse().ok()?;
        Some((id, parts.next().map(str::to_string)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_and_ids() {
        let k = Keys::new("paper-5.2").unwrap();
        assert_eq!(k.state(3), "uavca/paper-5.2/state/3");
        assert_eq!(k.run(), "paper-5.2");
        assert_eq!(k.id_of(&k.state(3)), Some((3, None)));
        assert_eq!(k.id_of(&k.alive(7, "abc")), Some((7, Some("abc".into()))));
        assert_eq!(k.id_of("uavca/other/state/3"), None);
        assert_eq!(k.id_of(&format!("{}/x", k.cmd_all().trim_end_matches("/*"))), None);
        assert!(Keys::new("a/b").is_err() && Keys::new("").is_err() && Keys::new("a*").is_err());
        assert_eq!(Keys::sanitize("circle 8/x"), "circle_8_x");
        assert_eq!(k.topic(&k.truth(2)), Topic::Truth(2));
        assert_eq!(k.topic(&k.control()), Topic::Control);
        assert_eq!(k.topic(&k.cmd(4)), Topic::Cmd(4));
        assert_eq!(k.topic(&format!("{}/extra", k.state(1))), Topic::Other);
        assert_eq!(k.topic("uavca/other/truth/2"), Topic::Other);
        assert_eq!(Keys::manifest_for(&k.manifest(), 7), "uavca/paper-5.2/manifest?vehicle=7");
    }
}
