//! Fuzz target: any bytes either decode to a message that encodes back to the
//! very same bytes, or are refused with a drop reason; never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use uavca_common::proto::wire::{decode, encode};

fuzz_target!(|bytes: &[u8]| {
    match decode(bytes) {
        Ok(message) => assert_eq!(encode(&message), bytes, "a decoded message re-encodes to its bytes"),
        Err(e) => {
            let _ = e.counter();
        }
    }
});
