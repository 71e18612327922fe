//! Limits on the numbers given on a command line, shared by both binaries.

use std::time::Duration;

/// Longest wait a flag may ask for [s]: about 11.6 days.
pub const MAX_SECONDS: f64 = 1e6;

/// A duration flag out of range: names the flag, the value and what was expected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--{flag} = {value}: expected a number of seconds greater than 0 and at most {MAX_SECONDS:e}")]
pub struct BadSeconds {
    pub flag: String,
    pub value: f64,
}

/// Shortest zenoh lease a flag may ask for [s]: below it, scheduling hiccups
/// on a loaded machine end healthy links.
pub const MIN_LEASE_SECONDS: f64 = 0.2;

/// `--lease` out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--lease = {0}: expected seconds from {MIN_LEASE_SECONDS} to {MAX_SECONDS:e}")]
pub struct BadLease(pub f64);

/// `--lease SECONDS`: at least [`MIN_LEASE_SECONDS`].
pub fn lease(value: f64) -> Result<Duration, BadLease> {
    match seconds("lease", value) {
        Ok(d) if value >= MIN_LEASE_SECONDS => Ok(d),
        _ => Err(BadLease(value)),
    }
}

/// A `--FLAG` in seconds: positive, finite, at most [`MAX_SECONDS`] (so never a panic in `Duration`).
pub fn seconds(flag: &str, value: f64) -> Result<Duration, BadSeconds> {
    if value.is_finite() && value > 0.0 && value <= MAX_SECONDS {
        Ok(Duration::from_secs_f64(value))
    } else {
        Err(BadSeconds { flag: flag.to_string(), value })
    }
}

/// A length flag out of range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--{flag} = {value}: expected a distance in metres, at least 0")]
pub struct BadMetres {
    pub flag: String,
    pub value: f64,
}

/// A `--FLAG` in metres that may be 0 (off): finite and not negative.
pub fn metres(flag: &str, value: f64) -> Result<f64, BadMetres> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(BadMetres { flag: flag.to_string(), value })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_length_that_is_negative_or_not_a_number_is_refused() {
        assert_eq!(metres("jitter", 0.0), Ok(0.0));
        assert_eq!(metres("jitter", 2.5), Ok(2.5));
        for bad in [-0.1, f64::NAN, f64::INFINITY] {
            let e = metres("start-jitter", bad).unwrap_err();
            assert!(e.to_string().starts_with(&format!("--start-jitter = {bad}: expected")), "{e}");
        }
    }

    #[test]
    fn a_lease_below_the_floor_or_not_a_number_is_refused() {
        assert_eq!(lease(2.0), Ok(Duration::from_secs(2)));
        for bad in [0.1, 0.0, -1.0, f64::NAN, 1e20] {
            let e = lease(bad).unwrap_err();
            assert!(e.to_string().starts_with("--lease = "), "{e}");
        }
    }

    #[test]
    fn only_sane_durations_pass() {
        assert_eq!(seconds("wait", 2.5), Ok(Duration::from_millis(2500)));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e20] {
            let e = seconds("wait", bad).unwrap_err();
            assert!(e.to_string().starts_with("--wait = "), "{e}");
        }
    }
}
