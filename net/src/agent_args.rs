//! The agent's command line, once: `uavca-agent` parses it, and the world
//! builds the same struct and renders it back into the argv of an agent it
//! spawns, so the two binaries cannot disagree on a flag's name.

use std::ffi::OsString;
use std::path::PathBuf;

/// `uavca-agent`'s flags.
#[derive(Debug, Clone, PartialEq, clap::Parser)]
#[command(name = "uavca-agent", version, about = "One UAV of a uavca run, as its own process.")]
pub struct AgentArgs {
    /// The vehicle id to fly (from the scenario's [[vehicles]]).
    #[arg(long)]
    pub id: u32,
    /// Zenoh endpoint of the world's router (or any router that reaches it), e.g. tcp/127.0.0.1:7447.
    #[arg(long)]
    pub connect: String,
    /// Run name; default: the only run the router knows.
    #[arg(long)]
    pub run: Option<String>,
    /// Give up if no world is found within this many seconds.
    #[arg(long, default_value_t = AgentArgs::WAIT)]
    pub wait: f64,
    /// After this many seconds without a message, check that the world is still there (and give up if not).
    #[arg(long, default_value_t = AgentArgs::IDLE)]
    pub idle: f64,
    /// Mutual TLS with the certificates in DIR (`uavca-world certs`): ca.pem and agent-<id>.pem/.key.
    /// The endpoint is then `tls/HOST:PORT`.
    #[arg(long, value_name = "DIR")]
    pub tls: Option<PathBuf>,
    /// A zenoh config file (json5) as the base; uavca's settings go on top (see the README).
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// Seconds a silent link lives before the world counts as gone (zenoh's lease; default 2, at least 0.2).
    #[arg(long, value_name = "SECONDS")]
    pub lease: Option<f64>,
    /// End (SIGTERM) when process PID, this one's parent, ends: what
    /// `uavca-world run` asks of the agents it starts.
    #[arg(long, value_name = "PID", hide = true)]
    pub die_with: Option<u32>,
    /// Bench only: echo the floor's probes instead of flying (`uavca-world bench`).
    #[arg(long, hide = true)]
    pub floor_echo: bool,
    /// Bench only, with --floor-echo: echo inside Zenoh's callback (the tight floor).
    #[arg(long, hide = true, requires = "floor_echo")]
    pub floor_in_callback: bool,
}

impl AgentArgs {
    /// `--wait`'s default [s].
    pub const WAIT: f64 = 30.0;
    /// `--idle`'s default [s].
    pub const IDLE: f64 = 60.0;

    /// Vehicle `id` of run `run` at `connect`, every other flag at its default.
    pub fn new(id: u32, connect: &str, run: &str) -> AgentArgs {
        AgentArgs {
            id,
            connect: connect.to_string(),
            run: Some(run.to_string()),
            wait: AgentArgs::WAIT,
            idle: AgentArgs::IDLE,
            tls: None,
            zenoh_config: None,
            lease: None,
            die_with: None,
            floor_echo: false,
            floor_in_callback: false,
        }
    }

    /// The argv (without the program) that parses back into these flags;
    /// a flag at its default is left out.
    pub fn to_args(&self) -> Vec<OsString> {
        let mut out: Vec<OsString> = vec!["--id".into(), self.id.to_string().into(), "--connect".into()];
        out.push(self.connect.clone().into());
        let mut flag = |name: &str, value: OsString| out.extend([name.into(), value]);
        if let Some(run) = &self.run {
            flag("--run", run.into());
        }
        if self.wait != AgentArgs::WAIT {
            flag("--wait", self.wait.to_string().into());
        }
        if self.idle != AgentArgs::IDLE {
            flag("--idle", self.idle.to_string().into());
        }
        if let Some(dir) = &self.tls {
            flag("--tls", dir.clone().into_os_string());
        }
        if let Some(file) = &self.zenoh_config {
            flag("--zenoh-config", file.clone().into_os_string());
        }
        if let Some(lease) = self.lease {
            flag("--lease", lease.to_string().into());
        }
        if let Some(pid) = self.die_with {
            flag("--die-with", pid.to_string().into());
        }
        if self.floor_echo {
            out.push("--floor-echo".into());
        }
        if self.floor_in_callback {
            out.push("--floor-in-callback".into());
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    fn round_trip(a: &AgentArgs) -> AgentArgs {
        let argv = std::iter::once(OsString::from("uavca-agent")).chain(a.to_args());
        AgentArgs::try_parse_from(argv).unwrap()
    }

    #[test]
    fn the_rendered_flags_parse_back_into_the_same_args() {
        let plain = AgentArgs::new(7, "tcp/127.0.0.1:7447", "paper-5_2");
        assert_eq!(round_trip(&plain), plain);
        assert_eq!(plain.to_args().len(), 6, "defaults are left out: {:?}", plain.to_args());
        let every = AgentArgs {
            wait: 5.5,
            idle: 0.25,
            tls: Some("/tmp/certs".into()),
            zenoh_config: Some("z.json5".into()),
            lease: Some(0.2),
            die_with: Some(4321),
            floor_echo: true,
            floor_in_callback: true,
            ..plain
        };
        assert_eq!(round_trip(&every), every);
    }

    #[test]
    fn the_tight_floor_needs_the_floor() {
        let r = AgentArgs::try_parse_from(["uavca-agent", "--id", "1", "--connect", "x", "--floor-in-callback"]);
        assert!(r.is_err());
    }
}
