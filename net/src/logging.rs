//! Logging of both binaries, set up once: `tracing` to stderr, filtered by
//! `RUST_LOG`, else [`DEFAULT_LOG_FILTER`].

/// The log filter of both binaries when `RUST_LOG` is not set: warnings,
/// except zenoh's per-query timeout notices, which a swarm of agents asking
/// for the manifest at once on a loaded machine produces by the hundred while
/// every agent simply asks again, the unix socket link's notice of each
/// failed connect, which agents retrying a world that just ended print as it
/// goes, and the Foxglove SDK's warnings, one per message it could not write
/// (a full disk made thousands) and one more when its writer closes after
/// that: the run folder reports the error itself, once, naming the file.
pub const DEFAULT_LOG_FILTER: &str =
    "warn,zenoh::net::routing::dispatcher::queries=error,zenoh_link_unixsock_stream::unicast=error,foxglove=error";

/// Installs the process's log subscriber (call once, early in `main`).
/// Colours only on a terminal: a log piped to a file or a test stays plain text.
pub fn init_logging() {
    use std::io::IsTerminal;
    tracing_subscriber::fmt()
        .with_ansi(std::io::stderr().is_terminal())
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| DEFAULT_LOG_FILTER.into()),
        )
        .with_writer(std::io::stderr)
        .init();
}
