//! Logging of both binaries, set up once: `tracing` to stderr, filtered by
//! `RUST_LOG`, else [`DEFAULT_LOG_FILTER`].

/// The log filter of both binaries when `RUST_LOG` is not set: warnings,
/// except zenoh's per-query timeout notices, which a swarm of agents asking
/// for the manifest at once on a loaded machine produces by the hundred while
/// every agent simply asks again.
pub const DEFAULT_LOG_FILTER: &str = "warn,zenoh::net::routing::dispatcher::queries=error";

/// Installs the process's log subscriber (call once, early in `main`).
pub fn init_logging() {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| DEFAULT_LOG_FILTER.into()),
        )
        .with_writer(std::io::stderr)
        .init();
}
