//! The type hashes of `names` computed, not trusted: RIHS01 is the SHA-256 of
//! a type's description (REP 2011) as `rosidl` serializes it — the type and
//! every type it references (sorted by name), each as its fields' names and
//! types, `default_value` left out, JSON with `", "` and `": "` separators —
//! here from the field tables of `types`, which also write the MCAP schemas.

use super::names::{RosType, ODOMETRY, POSE_STAMPED, STRING};
use super::types::{definition, referenced};
use sha2::{Digest, Sha256};

/// One type's description as rosidl's JSON writes it.
fn description(name: &str) -> String {
    let fields: Vec<String> = definition(name)
        .iter()
        .map(|(field, id, capacity, nested)| {
            format!(
                "{{\"name\": \"{field}\", \"type\": {{\"type_id\": {id}, \"capacity\": {capacity}, \"string_capacity\": 0, \"nested_type_name\": \"{nested}\"}}}}"
            )
        })
        .collect();
    format!("{{\"type_name\": \"{name}\", \"fields\": [{}]}}", fields.join(", "))
}

/// `RIHS01_` and the hex SHA-256 of the type's hashable description.
fn type_hash(name: &str) -> String {
    let refs: Vec<String> = referenced(name).iter().map(|r| description(r)).collect();
    let json = format!(
        "{{\"type_description\": {}, \"referenced_type_descriptions\": [{}]}}",
        description(name),
        refs.join(", ")
    );
    let digest = Sha256::digest(json.as_bytes());
    format!("RIHS01_{}", digest.iter().map(|b| format!("{b:02x}")).collect::<String>())
}

#[test]
fn the_published_types_carry_the_hashes_of_their_definitions() {
    for ty in [POSE_STAMPED, ODOMETRY, STRING] {
        let RosType { name, hash, .. } = ty;
        assert_eq!(type_hash(name), hash, "{name}");
    }
}
