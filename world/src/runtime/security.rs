//! How a world, or a router, secures its Zenoh: mutual TLS from a
//! `uavca-world certs` folder, a user's zenoh config as the base, and the
//! refusal to listen on a network in plain TCP unless told `--insecure`.

use crate::runtime::certs::{CertSpec, DEFAULT_DAYS};
use crate::runtime::private::PrivateFolder;
use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use uavca_net::{is_loopback, AgentArgs, SessionOptions, TlsFiles, Who};

/// The security flags of `run`, `serve` and `router`.
#[derive(Debug, Clone, Default)]
pub struct Security {
    /// Mutual TLS with the certificates in this folder.
    pub tls: Option<PathBuf>,
    /// A user's zenoh config file as the base of the world's (or router's) session.
    pub zenoh_config: Option<PathBuf>,
    /// Listen beyond loopback without TLS anyway.
    pub insecure: bool,
    /// The zenoh lease of this process's links (and of the agents it spawns).
    pub lease: Option<std::time::Duration>,
}

/// The lease of `run`, whose agents are its own children, unless `--lease`
/// says otherwise: zenoh's own default. A world that dies ends its children
/// by the parent-death signal and a dead agent's socket closes at once, so on
/// one host the lease only has to outlast a loaded machine: with 1000 agent
/// processes on 2 cores, an agent's keep-alives missed the 2 s lease while the
/// fleet joined and the router closed its session (measured: the run failed
/// after 20 s; with 10 s it completes).
pub const OWN_AGENTS_LEASE: std::time::Duration = std::time::Duration::from_secs(10);

impl Security {
    /// These flags for a world that spawns its own agents (`run`): the lease
    /// [`OWN_AGENTS_LEASE`] unless one was given.
    pub fn for_own_agents(self, spawns: bool) -> Security {
        match self.lease {
            None if spawns => Security { lease: Some(OWN_AGENTS_LEASE), ..self },
            _ => self,
        }
    }

    /// Refuses an endpoint that would open the run to a network unprotected,
    /// and a plain endpoint when TLS is asked for.
    pub fn check_listen(&self, endpoint: &str) -> Result<()> {
        let tls_endpoint = endpoint.starts_with("tls/");
        match &self.tls {
            Some(dir) if !tls_endpoint => {
                bail!("--listen {endpoint}: with --tls {} the endpoint is tls/HOST:PORT", dir.display())
            }
            None if !self.insecure && !is_loopback(endpoint) => bail!(
                "--listen {endpoint}: plain TCP beyond loopback lets anyone who reaches it steer every vehicle; secure it: `uavca-world certs --out DIR --ids 0-N --host THIS_HOST`, then `--tls DIR` with a tls/HOST:PORT endpoint (agents: `uavca-agent --tls DIR`), or pass --insecure to accept the risk"
            ),
            _ => Ok(()),
        }
    }

    /// The session options of `who` (the world, or a router using the world's
    /// certificate), with `access_control` for a router that enforces it.
    pub fn options(&self, who: Who, access_control: Option<String>) -> Result<SessionOptions> {
        let tls = match &self.tls {
            Some(dir) => {
                let files = TlsFiles::in_dir(dir, who);
                files.check().with_context(|| format!("--tls {}", dir.display()))?;
                Some(files)
            }
            None => None,
        };
        let access_control = if tls.is_some() { access_control } else { None };
        Ok(SessionOptions { base: self.zenoh_config.clone(), tls, access_control, lease: self.lease })
    }

    /// The flags of a spawned agent of vehicle 0 of `run`, joining this world at `endpoint`.
    pub fn agent_args(&self, endpoint: &str, run: &str) -> AgentArgs {
        AgentArgs {
            tls: self.tls.clone(),
            lease: self.lease.map(|l| l.as_secs_f64()),
            ..AgentArgs::new(0, endpoint, run)
        }
    }
}

/// A private folder of fresh certificates for one `run --secure`, removed when dropped.
pub struct EphemeralCerts {
    folder: PrivateFolder,
}

impl EphemeralCerts {
    /// Writes a CA, the world and one certificate per id into a new folder
    /// only this user can read (after removing such folders of dead runs).
    pub fn new(ids: &[u32]) -> Result<Self> {
        let folder = PrivateFolder::new("uavca-secure-")?;
        let spec = CertSpec { out: folder.path(), ids, hosts: &[], days: DEFAULT_DAYS, reuse_ca: false };
        crate::runtime::certs::write_certs(&spec)?;
        Ok(EphemeralCerts { folder })
    }

    pub fn path(&self) -> &Path {
        self.folder.path()
    }
}
