//! Session configs: a client that connects, a router that listens, each on a
//! user's zenoh config file if given, with uavca's own settings on top (listed
//! in the README), and mutual TLS when certificate files are given.

use crate::{NetError, Result};
use std::path::{Path, PathBuf};
use std::time::Duration;
use zenoh::Config;

/// One identity's files for mutual TLS: the CA that signed every certificate,
/// and this process's own certificate and key.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TlsFiles {
    pub ca: PathBuf,
    pub certificate: PathBuf,
    pub key: PathBuf,
}

/// Who a certificate in a `uavca-world certs` folder belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Who {
    World,
    Agent(u32),
}

impl TlsFiles {
    /// The files of `who` in a folder written by `uavca-world certs`:
    /// `ca.pem`, and `world.pem`/`world.key` or `agent-<id>.pem`/`agent-<id>.key`.
    pub fn in_dir(dir: &Path, who: Who) -> TlsFiles {
        let stem = match who {
            Who::World => "world".to_string(),
            Who::Agent(id) => format!("agent-{id}"),
        };
        TlsFiles {
            ca: dir.join("ca.pem"),
            certificate: dir.join(format!("{stem}.pem")),
            key: dir.join(format!("{stem}.key")),
        }
    }

    /// Refuses a set with a file missing, naming it.
    pub fn check(&self) -> Result<()> {
        for f in [&self.ca, &self.certificate, &self.key] {
            if !f.is_file() {
                return Err(NetError::MissingTlsFile { path: f.display().to_string() });
            }
        }
        Ok(())
    }
}

/// What a session is built from besides its role and endpoint.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SessionOptions {
    /// A user's zenoh config file as the base (their endpoints, TLS,
    /// authentication, anything else); uavca's settings are applied on top.
    pub base: Option<PathBuf>,
    /// Mutual TLS with these files.
    pub tls: Option<TlsFiles>,
    /// A router's `access_control` block (json5), default deny.
    pub access_control: Option<String>,
    /// How long a silent link is kept before zenoh declares its peer gone
    /// (`transport/link/tx/lease`); `None` is [`DEFAULT_LEASE`].
    pub lease: Option<Duration>,
}

/// The default lease: a link cut for 1 s survives it (keep-alives every
/// lease / 4 = 0.5 s), a dead peer across hosts is noticed within 2 s
/// (zenoh's own default is 10 s).
pub const DEFAULT_LEASE: Duration = Duration::from_secs(2);

fn insert(c: &mut Config, key: &str, value: &str) -> Result<()> {
    c.insert_json5(key, value).map_err(|e| NetError::Config {
        key: key.into(),
        value: value.into(),
        reason: e.to_string(),
    })
}

/// A JSON string literal.
fn quoted(text: &str) -> String {
    format!("\"{}\"", text.replace('\\', "\\\\").replace('"', "\\\""))
}

fn path_text(p: &Path) -> String {
    quoted(&p.display().to_string())
}

fn base(options: &SessionOptions) -> Result<Config> {
    match &options.base {
        None => Ok(Config::default()),
        Some(path) => Config::from_file(path)
            .map_err(|e| NetError::ConfigFile { path: path.display().to_string(), reason: e.to_string() }),
    }
}

/// uavca's settings for every session: peers are found only through the
/// endpoints given; the lease decides how soon a silent peer is gone.
fn common(c: &mut Config, options: &SessionOptions) -> Result<()> {
    insert(c, "scouting/multicast/enabled", "false")?;
    // No plugin (a REST server, say) opens a port of its own.
    insert(c, "plugins_loading/enabled", "false")?;
    insert(c, "scouting/gossip/enabled", "false")?;
    let lease = options.lease.unwrap_or(DEFAULT_LEASE);
    insert(c, "transport/link/tx/lease", &lease.as_millis().to_string())?;
    insert(c, "transport/link/tx/keep_alive", "4")
}

/// Mutual TLS: TLS 1.3 (zenoh's only version), both sides prove who they are
/// with a certificate signed by the one CA; the client checks the router's name.
fn tls(c: &mut Config, files: &TlsFiles, listen: bool) -> Result<()> {
    insert(c, "transport/link/tls/root_ca_certificate", &path_text(&files.ca))?;
    let side = if listen { "listen" } else { "connect" };
    insert(c, &format!("transport/link/tls/{side}_certificate"), &path_text(&files.certificate))?;
    insert(c, &format!("transport/link/tls/{side}_private_key"), &path_text(&files.key))?;
    insert(c, "transport/link/tls/enable_mtls", "true")?;
    insert(c, "transport/link/tls/verify_name_on_connect", "true")?;
    // TLS only: a `tcp/` endpoint by mistake is refused, not silently left open.
    insert(c, "transport/link/protocols", r#"["tls"]"#)
}

/// A client that connects to `endpoint`, retrying until the router is there
/// (`connect/timeout_ms = -1`, so an agent may start before the world).
pub fn client_config(endpoint: &str, options: &SessionOptions) -> Result<Config> {
    let mut c = base(options)?;
    insert(&mut c, "mode", r#""client""#)?;
    insert(&mut c, "connect/endpoints", &format!("[{}]", quoted(endpoint)))?;
    insert(&mut c, "connect/timeout_ms", "-1")?;
    insert(&mut c, "connect/retry", "{ period_init_ms: 50, period_max_ms: 500, period_increase_factor: 2 }")?;
    // A client never listens, whatever the user's config asks (the listen guard
    // of `--listen` must not be bypassed through `--zenoh-config`).
    insert(&mut c, "listen/endpoints", "[]")?;
    common(&mut c, options)?;
    if let Some(files) = &options.tls {
        tls(&mut c, files, false)?;
    }
    listens_only_on(&c, &[])?;
    Ok(c)
}

/// A router listening on `endpoint` (the world's embedded one, or `uavca-world router`).
pub fn router_config(endpoint: &str, options: &SessionOptions) -> Result<Config> {
    let mut c = base(options)?;
    insert(&mut c, "mode", r#""router""#)?;
    insert(&mut c, "listen/endpoints", &format!("[{}]", quoted(endpoint)))?;
    // A router sleeps `scouting/delay` on open even with multicast off.
    insert(&mut c, "scouting/delay", "0")?;
    insert(&mut c, "transport/unicast/accept_pending", "1024")?;
    insert(&mut c, "transport/unicast/max_sessions", "4096")?;
    common(&mut c, options)?;
    if let Some(files) = &options.tls {
        tls(&mut c, files, true)?;
    }
    if let Some(acl) = &options.access_control {
        insert(&mut c, "access_control", acl)?;
    }
    listens_only_on(&c, &[endpoint])?;
    Ok(c)
}

/// The endpoints the session of config `c` listens on, as its effective
/// config says (after the user's base config and uavca's settings).
pub fn listen_endpoints(c: &Config) -> Vec<String> {
    let json = c.get_json("listen/endpoints").unwrap_or_default();
    json.trim_matches(|ch| ch == '[' || ch == ']')
        .split(',')
        .map(|e| e.trim().trim_matches('"').to_string())
        .filter(|e| !e.is_empty())
        .collect()
}

/// The listen guard on the effective config: the session listens on exactly
/// `allowed` (the endpoint `--listen` checked, or none for a client).
fn listens_only_on(c: &Config, allowed: &[&str]) -> Result<()> {
    let listens = listen_endpoints(c);
    if listens.iter().map(String::as_str).eq(allowed.iter().copied()) {
        Ok(())
    } else {
        Err(NetError::Config {
            key: "listen/endpoints".into(),
            value: format!("{listens:?}"),
            reason: format!("expected exactly {allowed:?}, what the listen guard checked"),
        })
    }
}

/// Does `endpoint` (`tcp/HOST:PORT`, `tls/HOST:PORT`) only listen on or
/// reach this machine? `127.0.0.0/8`, `::1` and `localhost`; not `0.0.0.0`.
pub fn is_loopback(endpoint: &str) -> bool {
    // A unix socket is reached only on this machine, through its folder's permissions.
    if endpoint.starts_with("unixsock-stream/") {
        return true;
    }
    let address = endpoint.split_once('/').map_or(endpoint, |(_, rest)| rest);
    let address = address.split('#').next().unwrap_or(address);
    let host = match address.rsplit_once(':') {
        Some((host, _port)) => host.trim_start_matches('[').trim_end_matches(']'),
        None => address,
    };
    host == "localhost" || host.parse::<std::net::IpAddr>().is_ok_and(|ip| ip.is_loopback())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loopback_endpoints_are_told_apart_from_network_ones() {
        for ep in [
            "tcp/127.0.0.1:7447",
            "tls/localhost:7447",
            "tcp/[::1]:7447",
            "tcp/127.1.2.3:1",
            "unixsock-stream//tmp/x/world.sock",
        ] {
            assert!(is_loopback(ep), "{ep}");
        }
        for ep in ["tcp/0.0.0.0:7447", "tcp/[::]:7447", "tls/10.0.0.1:7447", "tcp/example.org:7447"] {
            assert!(!is_loopback(ep), "{ep}");
        }
    }

    #[test]
    fn a_users_config_is_the_base_and_uavcas_settings_go_on_top() {
        let dir = std::env::temp_dir().join(format!("uavca-net-base-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("zenoh.json5");
        std::fs::write(
            &file,
            r#"{ mode: "peer", scouting: { multicast: { enabled: true } }, queries_default_timeout: 1234 }"#,
        )
        .unwrap();
        let options = SessionOptions { base: Some(file), ..Default::default() };
        let c = client_config("tcp/127.0.0.1:7447", &options).unwrap();
        let json = |key: &str| c.get_json(key).unwrap();
        assert_eq!(json("queries_default_timeout"), "1234", "the user's own setting stays");
        assert_eq!(json("mode"), "\"client\"");
        assert_eq!(json("scouting/multicast/enabled"), "false");
        let bad = SessionOptions { base: Some(dir.join("missing.json5")), ..Default::default() };
        let listening = dir.join("listening.json5");
        std::fs::write(
            &listening,
            r#"{ listen: { endpoints: { client: ["tcp/0.0.0.0:0"], peer: ["tcp/0.0.0.0:0"], router: ["tcp/0.0.0.0:7448", "tcp/[::]:7449"] } } }"#,
        )
        .unwrap();
        let open = SessionOptions { base: Some(listening), ..Default::default() };
        assert_eq!(listen_endpoints(&client_config("tcp/127.0.0.1:7447", &open).unwrap()), Vec::<String>::new());
        let router = router_config("tcp/127.0.0.1:7447", &open).unwrap();
        assert_eq!(listen_endpoints(&router), vec!["tcp/127.0.0.1:7447"], "only what --listen checked");
        assert_eq!(router.get_json("plugins_loading/enabled").unwrap(), "false");
        assert!(matches!(client_config("tcp/127.0.0.1:1", &bad), Err(NetError::ConfigFile { .. })));
    }
}
