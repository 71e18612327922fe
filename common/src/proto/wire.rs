//! The wire format: every payload between world and agents, postcard-encoded
//! behind one `encode`/`decode` pair with a protocol version byte (docs/MODEL.md §7).
//! Nothing else in the project calls postcard.

use crate::proto::drops::DropReason;
use crate::proto::keys::Topic;
use crate::proto::to_agent::Truth;
use crate::proto::to_world::{CommandReply, FromAgent, StateReport};
use serde::{Deserialize, Serialize};

/// Bumped on any change to [`Message`]; a payload of another version is dropped.
pub const PROTOCOL_VERSION: u8 = 1;

/// `manifest`: what an agent needs to fly, given only its id and an endpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub run: String,
    /// The scenario as run (`scenario.toml`), with only the asking vehicle
    /// among the cooperative ones when the query names it
    /// (`?vehicle=<id>`); the agent validates it like a file.
    pub scenario_toml: String,
}

/// The world's answer to an agent's liveliness claim.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Admission {
    pub id: u32,
    /// The Zenoh session id of the claiming agent, so only it reads the answer.
    pub session: String,
    /// `None` admitted; `Some(reason)` refused.
    pub refused: Option<String>,
}

/// Run-wide control (`control`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Control {
    /// The run is over: agents exit cleanly.
    End,
}

/// Every payload on the wire.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Message {
    Manifest(Manifest),
    Admission(Admission),
    Control(Control),
    /// Realtime ticks: world -> agent.
    Truth(Truth),
    /// Agent -> world (relay) or -> agents (direct).
    State(StateReport),
    /// Realtime relay deliveries: world -> agent.
    Picture {
        tick: u64,
        states: Vec<StateReport>,
    },
    /// Agent -> world.
    Command(CommandReply),
    /// A lockstep tick: the truth and the picture of the tick, world -> agent.
    Step {
        truth: Truth,
        picture: Vec<StateReport>,
    },
    /// The agent's answer to `Step`.
    StepReply {
        state: StateReport,
        command: CommandReply,
    },
}

/// Why a payload was dropped. Each kind is counted separately.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WireError {
    #[error("empty payload")]
    Empty,
    #[error("protocol version {got}, expected {PROTOCOL_VERSION}")]
    Version { got: u8 },
    #[error("malformed payload: {0}")]
    Malformed(String),
    #[error("non-finite number in {0}")]
    NonFinite(&'static str),
}

impl WireError {
    /// The drop counter this error counts under.
    pub fn counter(&self) -> DropReason {
        match self {
            WireError::Empty | WireError::Malformed(_) => DropReason::Malformed,
            WireError::Version { .. } => DropReason::WrongVersion,
            WireError::NonFinite(_) => DropReason::NonFinite,
        }
    }
}

/// May `m` travel on a key of kind `topic`? The one place that says which
/// message belongs on which key: a truth or lockstep step only on its own
/// vehicle's `truth/<id>`, a state only on `state/<its id>`, a command or
/// lockstep reply only on `cmd/<its id>`, a picture on `picture/<id>`, an
/// admission on `admission/<its id>`, control only on `control`. A valid
/// message on another key (a neighbour's `state/j` carrying an `End`, say) is
/// a forgery, whoever is allowed to publish there.
pub fn fits(topic: Topic, m: &Message) -> bool {
    match (topic, m) {
        (Topic::Truth(id), Message::Truth(t)) => t.id == id,
        (Topic::Truth(id), Message::Step { truth, .. }) => truth.id == id,
        (Topic::State(id), Message::State(s)) => s.id == id,
        (Topic::Picture(_), Message::Picture { .. }) => true,
        (Topic::Cmd(id), Message::Command(c)) => c.id == id,
        (Topic::Cmd(id), Message::StepReply { state, command }) => {
            state.id == id && command.id == id && state.tick == command.tick
        }
        (Topic::Admission(id), Message::Admission(a)) => a.id == id,
        (Topic::Control, Message::Control(_)) => true,
        _ => false,
    }
}

/// A payload refused on the key it came on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Refused {
    #[error(transparent)]
    Wire(#[from] WireError),
    /// A message of the key's kind whose id is not the key's (or, on an
    /// answer key, an answer for another vehicle or of the other answer kind).
    #[error("a message for another id than its key's")]
    IdMismatch,
    /// A message of a kind that has no business on its key.
    #[error("a message of a kind that does not belong on its key")]
    Unexpected,
}

impl Refused {
    /// The drop counter this refusal counts under.
    pub fn counter(&self) -> DropReason {
        match self {
            Refused::Wire(e) => e.counter(),
            Refused::IdMismatch => DropReason::IdMismatch,
            Refused::Unexpected => DropReason::UnexpectedMessage,
        }
    }
}

/// The one check of a payload from the network, in world and agent alike:
/// decoded in its canonical form, and a message that belongs on the key it
/// came on ([`fits`]).
pub fn decode_on(topic: Topic, payload: &[u8]) -> Result<Message, Refused> {
    let message = decode(payload)?;
    if fits(topic, &message) {
        Ok(message)
    } else if of_the_key_kind(topic, &message) {
        Err(Refused::IdMismatch)
    } else {
        Err(Refused::Unexpected)
    }
}

/// Is `m` of a kind that travels on keys like `topic` (whatever its id)? An
/// agent's two keys take each other's answers as the same kind: both are answers.
fn of_the_key_kind(topic: Topic, m: &Message) -> bool {
    let answer = matches!(m, Message::State(_) | Message::Command(_) | Message::StepReply { .. });
    match topic {
        Topic::Truth(_) => matches!(m, Message::Truth(_) | Message::Step { .. }),
        Topic::State(_) | Topic::Cmd(_) => answer,
        Topic::Picture(_) => matches!(m, Message::Picture { .. }),
        Topic::Admission(_) => matches!(m, Message::Admission(_)),
        Topic::Control => matches!(m, Message::Control(_)),
        Topic::Other => false,
    }
}

/// An agent's answer as the world's loop takes it (`None` for what agents do not send).
pub fn from_agent(m: Message) -> Option<FromAgent> {
    match m {
        Message::State(s) => Some(FromAgent::State(s)),
        Message::Command(c) => Some(FromAgent::Command(c)),
        Message::StepReply { state, command } => Some(FromAgent::StepReply(state, command)),
        _ => None,
    }
}

pub fn encode(m: &Message) -> Vec<u8> {
    // Room for a tick's message at once: a picture of a few neighbours is
    // about 200 bytes; larger ones grow the vector a few times.
    let mut out = Vec::with_capacity(256);
    out.push(PROTOCOL_VERSION);
    postcard::to_extend(m, out).expect("messages always serialize")
}

/// A postcard output that writes nothing: it checks that what would be
/// written is exactly `rest`, and stops at the first byte that differs.
struct SameAs<'a> {
    rest: &'a [u8],
}

impl postcard::ser_flavors::Flavor for SameAs<'_> {
    type Output = bool;

    fn try_extend(&mut self, data: &[u8]) -> postcard::Result<()> {
        match self.rest.strip_prefix(data) {
            Some(rest) => {
                self.rest = rest;
                Ok(())
            }
            None => Err(postcard::Error::SerializeBufferFull),
        }
    }

    fn try_push(&mut self, byte: u8) -> postcard::Result<()> {
        self.try_extend(&[byte])
    }

    fn finalize(self) -> postcard::Result<bool> {
        Ok(self.rest.is_empty())
    }
}

/// Is `bytes` exactly `encode(m)`? Compared as it is serialized, with no copy.
fn is_encoding_of(m: &Message, bytes: &[u8]) -> bool {
    match bytes.split_first() {
        Some((&PROTOCOL_VERSION, body)) => postcard::serialize_with_flavor(m, SameAs { rest: body }).unwrap_or(false),
        _ => false,
    }
}

pub fn decode(bytes: &[u8]) -> Result<Message, WireError> {
    let (&version, body) = bytes.split_first().ok_or(WireError::Empty)?;
    if version != PROTOCOL_VERSION {
        return Err(WireError::Version { got: version });
    }
    let (m, rest): (Message, &[u8]) =
        postcard::take_from_bytes(body).map_err(|e| WireError::Malformed(e.to_string()))?;
    // One message per payload: bytes after it are not ours to ignore.
    if !rest.is_empty() {
        return Err(WireError::Malformed(format!("{} trailing bytes", rest.len())));
    }
    check_finite(&m)?;
    // One encoding per message: an overlong varint (a valid value written
    // with extra bytes) is refused, so no message has two spellings on the wire.
    if !is_encoding_of(&m, bytes) {
        return Err(WireError::Malformed("not the canonical encoding of its message".into()));
    }
    Ok(m)
}

fn finite_state(s: &StateReport) -> bool {
    s.t.is_finite() && s.kin.is_finite() && s.omega.is_finite()
}

fn check_finite(m: &Message) -> Result<(), WireError> {
    let ok = match m {
        Message::Truth(t) => t.t.is_finite() && t.kin.is_finite(),
        Message::State(s) => finite_state(s),
        Message::Picture { states, .. } => states.iter().all(finite_state),
        Message::Step { truth, picture } => {
            truth.t.is_finite() && truth.kin.is_finite() && picture.iter().all(finite_state)
        }
        // A non-finite command is the world's to reject and count (docs/MODEL.md §2), not a wire fault.
        Message::Command(_) => true,
        Message::StepReply { state, .. } => finite_state(state),
        Message::Manifest(_) | Message::Admission(_) | Message::Control(_) => true,
    };
    if ok {
        Ok(())
    } else {
        Err(WireError::NonFinite(match m {
            Message::Truth(_) => "truth",
            Message::State(_) | Message::StepReply { .. } => "state",
            _ => "picture",
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::dynamics::{Command, Kinematics};
    use crate::model::modes::Mode;
    use crate::model::policy::decision::Decision;
    use proptest::prelude::*;

    fn state(x: f64) -> StateReport {
        StateReport {
            tick: 4,
            t: 0.04,
            id: 2,
            kin: Kinematics { x, y: 1.0, psi: 0.5, v: 5.0 },
            omega: 1.0,
            mode: Mode::Danger,
        }
    }

    #[test]
    fn round_trip() {
        let msgs = vec![
            Message::State(state(1.5)),
            Message::Picture { tick: 9, states: vec![state(1.0), state(2.0)] },
            Message::Command(CommandReply {
                tick: 3,
                id: 1,
                decision: Decision { command: Command { omega: -2.0, v: 5.0 }, mode: Mode::Safe, events: vec![] },
            }),
            Message::Control(Control::End),
            Message::Manifest(Manifest { run: "r".into(), scenario_toml: "name = 'x'".into() }),
        ];
        for m in msgs {
            assert_eq!(decode(&encode(&m)).unwrap(), m);
        }
    }

    #[test]
    fn bad_payloads_are_errors_not_panics() {
        assert_eq!(decode(&[]), Err(WireError::Empty));
        let mut b = encode(&Message::State(state(1.0)));
        b[0] = 99;
        assert_eq!(decode(&b).unwrap_err().counter(), DropReason::WrongVersion);
        let b = encode(&Message::State(state(f64::NAN)));
        assert_eq!(decode(&b).unwrap_err().counter(), DropReason::NonFinite);
        assert_eq!(decode(&[PROTOCOL_VERSION, 200, 1, 2]).unwrap_err().counter(), DropReason::Malformed);
        let full = encode(&Message::Picture { tick: 9, states: vec![state(1.0)] });
        assert!(decode(&full[..full.len() - 3]).is_err());
        let mut trailing = encode(&Message::Control(Control::End));
        trailing.push(0);
        assert_eq!(decode(&trailing), Err(WireError::Malformed("1 trailing bytes".into())));
    }

    #[test]
    fn a_message_fits_only_the_key_it_belongs_on() {
        let end = Message::Control(Control::End);
        assert!(fits(Topic::Control, &end));
        assert!(!fits(Topic::State(3), &end), "an End on a neighbour's state key is a forgery");
        let s = state(1.0);
        assert!(fits(Topic::State(s.id), &Message::State(s)));
        assert!(!fits(Topic::State(s.id + 1), &Message::State(s)), "a state under another vehicle's key");
        let truth = Truth { tick: 1, t: 0.01, id: 4, kin: s.kin, waypoint: 0, omega: 0.0 };
        assert!(fits(Topic::Truth(4), &Message::Truth(truth)));
        assert!(!fits(Topic::State(4), &Message::Truth(truth)), "a truth on a state key");
        assert!(!fits(Topic::Truth(5), &Message::Step { truth, picture: vec![] }));
        assert!(!fits(Topic::Other, &Message::State(s)));
    }

    #[test]
    fn the_encoding_is_the_version_then_postcard_and_only_it_passes_the_canonical_check() {
        let big = Message::Picture { tick: 9, states: (0..40).map(|i| state(f64::from(i))).collect() };
        for m in [Message::State(state(1.5)), Message::Control(Control::End), big] {
            let bytes = encode(&m);
            let mut spelled = vec![PROTOCOL_VERSION];
            spelled.extend(postcard::to_allocvec(&m).unwrap());
            assert_eq!(bytes, spelled, "the wire format is unchanged");
            assert!(is_encoding_of(&m, &bytes));
            assert!(!is_encoding_of(&m, &bytes[..bytes.len() - 1]), "a prefix");
            let mut longer = bytes.clone();
            longer.push(0);
            assert!(!is_encoding_of(&m, &longer), "a longer payload");
            for k in [0, 1, bytes.len() - 1] {
                let mut other = bytes.clone();
                other[k] ^= 1;
                assert!(!is_encoding_of(&m, &other), "byte {k} changed");
            }
        }
    }

    proptest! {
        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
            let _ = decode(&bytes);
            let mut v = vec![PROTOCOL_VERSION];
            v.extend(bytes);
            let _ = decode(&v);
        }
    }

    #[test]
    fn an_overlong_varint_is_refused() {
        // Found by the wire_decode fuzz target: 0xff 0x00 is 127 written in two bytes.
        let canonical = [PROTOCOL_VERSION, 5, 241, 225, 225, 224, 241, 127, 0];
        let overlong = [PROTOCOL_VERSION, 5, 241, 225, 225, 224, 241, 255, 0, 0];
        let m = decode(&canonical).expect("the canonical spelling decodes");
        assert_eq!(encode(&m), canonical);
        assert_eq!(decode(&overlong).unwrap_err().counter(), DropReason::Malformed);
    }
}
