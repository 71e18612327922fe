//! The bench's floor messages: what a bare round trip carries, nothing else.
//!
//! The floor (`uavca-world bench`) measures what Zenoh alone costs: a world
//! that publishes one probe per client per round and waits for one echo each.
//! A probe carries its round's tag and the size the echo must have, padded to
//! the size of the message it stands for, so the floor moves the same bytes
//! as the run it is the floor of.

/// Bytes of a probe's header: the tag (u64) and the echo's length (u32), little-endian.
pub const PROBE_HEADER: usize = 12;
/// Bytes of an echo's header: the tag.
pub const ECHO_HEADER: usize = 8;

/// A probe of `size` bytes (at least the header) asking for an echo of `echo_len` bytes.
pub fn probe(tag: u64, echo_len: u32, size: usize) -> Vec<u8> {
    let mut p = Vec::with_capacity(size.max(PROBE_HEADER));
    p.extend_from_slice(&tag.to_le_bytes());
    p.extend_from_slice(&echo_len.to_le_bytes());
    p.resize(size.max(PROBE_HEADER), 0);
    p
}

/// A probe's tag and the length its echo must have; `None` if it is too short.
pub fn read_probe(payload: &[u8]) -> Option<(u64, u32)> {
    let tag = u64::from_le_bytes(payload.get(..8)?.try_into().ok()?);
    let echo_len = u32::from_le_bytes(payload.get(8..PROBE_HEADER)?.try_into().ok()?);
    Some((tag, echo_len))
}

/// The echo of a probe: its tag, padded to `len` bytes (at least the header).
/// `len` is capped at `max` so a probe cannot make a client allocate at will.
pub fn echo(tag: u64, len: u32, max: usize) -> Vec<u8> {
    let mut e = Vec::with_capacity((len as usize).clamp(ECHO_HEADER, max.max(ECHO_HEADER)));
    e.extend_from_slice(&tag.to_le_bytes());
    e.resize((len as usize).clamp(ECHO_HEADER, max.max(ECHO_HEADER)), 0);
    e
}

/// An echo's tag; `None` if it is too short.
pub fn read_echo(payload: &[u8]) -> Option<u64> {
    Some(u64::from_le_bytes(payload.get(..ECHO_HEADER)?.try_into().ok()?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn a_probe_and_its_echo_carry_the_tag_and_the_sizes(tag: u64, echo_len in 0u32..10_000, size in 0usize..5000) {
            let p = probe(tag, echo_len, size);
            prop_assert_eq!(p.len(), size.max(PROBE_HEADER));
            prop_assert_eq!(read_probe(&p), Some((tag, echo_len)));
            let e = echo(tag, echo_len, 4096);
            prop_assert_eq!(e.len(), (echo_len as usize).clamp(ECHO_HEADER, 4096));
            prop_assert_eq!(read_echo(&e), Some(tag));
        }

        #[test]
        fn short_payloads_are_refused(bytes in proptest::collection::vec(any::<u8>(), 0..8)) {
            prop_assert_eq!(read_echo(&bytes), None);
            prop_assert_eq!(read_probe(&bytes), None);
        }
    }
}
