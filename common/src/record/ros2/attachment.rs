//! The attachment rmw_zenoh reads on every sample (and drops a sample
//! without): the publisher's sequence number, the source timestamp and the
//! publisher's GID, in zenoh-ext's serialization.

/// Bytes of an attachment: two i64 and a 16-byte GID behind its length byte.
pub const ATTACHMENT_LEN: usize = 8 + 8 + 1 + 16;

/// The attachment of a sample: `seq` (from 1, +1 per sample of its
/// publisher), `stamp_ns` (source time, ns since the epoch), `gid` (the
/// publisher's), little-endian as zenoh-ext serializes `(i64, i64, [u8; 16])`:
/// a sequence's length as one byte (`0x10`), then its bytes.
pub fn attachment(seq: i64, stamp_ns: i64, gid: &[u8; 16]) -> [u8; ATTACHMENT_LEN] {
    let mut out = [0u8; ATTACHMENT_LEN];
    out[..8].copy_from_slice(&seq.to_le_bytes());
    out[8..16].copy_from_slice(&stamp_ns.to_le_bytes());
    out[16] = 16;
    out[17..].copy_from_slice(gid);
    out
}

/// The GID of a publisher, from its liveliness token (rmw_zenoh hashes the
/// token; any stable 16 bytes unique per publisher serve a subscriber).
pub fn gid_of(token: &str) -> [u8; 16] {
    // FNV-1a, twice with different offsets: stable across builds and platforms.
    let fnv = |basis: u64| token.bytes().fold(basis, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01B3));
    let mut gid = [0u8; 16];
    gid[..8].copy_from_slice(&fnv(0xcbf2_9ce4_8422_2325).to_le_bytes());
    gid[8..].copy_from_slice(&fnv(0x6c62_272e_07bb_0142).to_le_bytes());
    gid
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_attachment_is_seq_stamp_then_the_gid_behind_its_length() {
        let gid: [u8; 16] = std::array::from_fn(|i| i as u8 + 1);
        let a = attachment(7, -2, &gid);
        assert_eq!(a.len(), 33);
        assert_eq!(i64::from_le_bytes(a[..8].try_into().unwrap()), 7);
        assert_eq!(i64::from_le_bytes(a[8..16].try_into().unwrap()), -2);
        assert_eq!(a[16], 0x10);
        assert_eq!(&a[17..], &gid);
    }

    #[test]
    fn gids_differ_between_publishers_and_stay_put() {
        assert_ne!(gid_of("a/pose"), gid_of("a/odom"));
        assert_eq!(gid_of("a/pose"), gid_of("a/pose"));
    }
}
