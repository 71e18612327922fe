//! Agent processes started by `uavca-world run`: one per cooperative vehicle,
//! killed and reaped on drop, so nothing is left behind on success, error or Ctrl-C.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant, SystemTime};
use uavca_net::AgentArgs;

/// Linux: the child gets SIGTERM when this process dies, however it dies
/// (SIGKILL included), so a spawned agent never outlives its world; its
/// Ctrl-C handler then ends it with a non-zero exit. (Strictly, when the
/// spawning thread dies: spawn from a thread that waits for the child.)
pub(crate) fn die_with_parent(cmd: &mut Command) {
    #[cfg(target_os = "linux")]
    {
        use std::os::unix::process::CommandExt;
        let parent = std::process::id();
        // SAFETY: the closure runs in the child between fork and exec and calls
        // only async-signal-safe functions (prctl, getppid), allocating nothing.
        unsafe {
            cmd.pre_exec(move || {
                if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                // The parent died before the prctl: nobody will signal us.
                if libc::getppid() as u32 != parent {
                    return Err(std::io::Error::from_raw_os_error(libc::ESRCH));
                }
                Ok(())
            });
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = cmd;
}

/// The folder under cargo's target folder of the `agent` profile (Cargo.toml):
/// fat LTO, one codegen unit, `opt-level = "s"`. Its agent has about half the
/// code of a release agent, and code is most of what an agent keeps resident,
/// which matters for fleets of hundreds of agent processes on one host.
pub const AGENT_PROFILE: &str = "agent";

/// The `uavca-agent` binary: `--agent-bin`; else the `agent` profile's build
/// ([`AGENT_PROFILE`]) unless it is older than the release agent next to this
/// executable; else that release agent.
pub fn agent_binary(explicit: Option<&Path>) -> Result<PathBuf> {
    if let Some(p) = explicit {
        return Ok(p.to_path_buf());
    }
    let me = std::env::current_exe().context("locating uavca-world")?;
    let name = format!("uavca-agent{}", std::env::consts::EXE_SUFFIX);
    let beside = me.with_file_name(&name);
    let lean = me.parent().and_then(Path::parent).map(|target| target.join(AGENT_PROFILE).join(&name));
    let built = |p: &Path| std::fs::metadata(p).ok().filter(|m| m.is_file()).and_then(|m| m.modified().ok());
    let chosen = match pick_agent(built(&beside), lean.as_deref().and_then(built)) {
        Some(AgentBuild::Lean) => lean.expect("a lean build was found at this path"),
        Some(AgentBuild::Beside) => beside,
        None => bail!(
            "uavca-agent not found next to {} (build it with `cargo build --release`, or pass --agent-bin)",
            me.display()
        ),
    };
    tracing::info!(agent = %chosen.display(), "agent binary");
    Ok(chosen)
}

/// How a bench names the agent binary `bin` it measured: the lean build or the release one, with its path.
pub fn agent_build_name(bin: &Path) -> String {
    let dir = bin.parent().and_then(Path::file_name).and_then(|d| d.to_str()).unwrap_or("");
    let what = match dir {
        AGENT_PROFILE => "the `agent` profile's lean build",
        "release" => "the release build",
        _ => "another build",
    };
    let file = bin.file_name().map(|f| f.to_string_lossy()).unwrap_or_default();
    format!("{what} (`…/{dir}/{file}`)")
}

/// Which agent build [`agent_binary`] starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AgentBuild {
    /// The release agent next to the world.
    Beside,
    /// The `agent` profile's.
    Lean,
}

/// The lean build when there is one at least as new as the agent beside the
/// world (its last modification): a release build made after it holds newer
/// code, and a stale lean agent must never fly it.
pub fn pick_agent(beside: Option<SystemTime>, lean: Option<SystemTime>) -> Option<AgentBuild> {
    match (beside, lean) {
        (Some(b), Some(l)) if l >= b => Some(AgentBuild::Lean),
        (None, Some(_)) => Some(AgentBuild::Lean),
        (Some(_), _) => Some(AgentBuild::Beside),
        (None, None) => None,
    }
}

pub struct Agents {
    children: Vec<(u32, Child)>,
}

impl Agents {
    /// Starts one agent per id, each with the flags of `template` (its id
    /// replaced). Each agent asks for its parent-death signal itself
    /// (`--die-with`), so the spawn is a plain one: with code between fork and
    /// exec ([`die_with_parent`]) every agent cost a fork of the whole world,
    /// the larger part of starting a thousand.
    pub fn spawn(bin: &Path, ids: &[u32], template: &AgentArgs) -> Result<Self> {
        let mut agents = Agents { children: Vec::new() };
        let die_with = Some(std::process::id());
        for &id in ids {
            let mut cmd = Command::new(bin);
            cmd.args(AgentArgs { id, die_with, ..template.clone() }.to_args());
            let child = cmd
                .stdin(Stdio::null())
                .spawn()
                .with_context(|| format!("starting {} for vehicle {id}", bin.display()))?;
            agents.children.push((id, child));
        }
        Ok(agents)
    }

    /// Fails if an agent already exited with an error (e.g. refused, bad manifest).
    pub fn check(&mut self) -> Result<()> {
        for (id, c) in &mut self.children {
            if let Some(status) = c.try_wait().context("checking an agent process")? {
                if !status.success() {
                    bail!("the agent of vehicle {id} exited early ({status}); see its message above");
                }
            }
        }
        Ok(())
    }

    /// Waits for every agent to exit by itself, up to `timeout`; kills the rest.
    /// Returns the ids of agents that failed or had to be killed.
    pub fn finish(mut self, timeout: Duration) -> Vec<u32> {
        let deadline = Instant::now() + timeout;
        let mut failed = Vec::new();
        for (id, c) in &mut self.children {
            loop {
                match c.try_wait() {
                    Ok(Some(status)) => {
                        if !status.success() {
                            failed.push(*id);
                        }
                        break;
                    }
                    Ok(None) if Instant::now() < deadline => std::thread::sleep(Duration::from_millis(10)),
                    _ => {
                        let _ = c.kill();
                        let _ = c.wait();
                        failed.push(*id);
                        break;
                    }
                }
            }
        }
        self.children.clear();
        failed
    }
}

impl Drop for Agents {
    fn drop(&mut self) {
        for (_, c) in &mut self.children {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lean_agent_older_than_the_release_agent_is_never_started() {
        let t0 = SystemTime::UNIX_EPOCH + Duration::from_secs(1_000_000);
        let later = t0 + Duration::from_secs(1);
        assert_eq!(pick_agent(Some(later), Some(t0)), Some(AgentBuild::Beside));
        assert_eq!(pick_agent(Some(t0), Some(later)), Some(AgentBuild::Lean));
        assert_eq!(pick_agent(Some(t0), Some(t0)), Some(AgentBuild::Lean));
        assert_eq!(pick_agent(Some(t0), None), Some(AgentBuild::Beside));
        assert_eq!(pick_agent(None, Some(t0)), Some(AgentBuild::Lean));
        assert_eq!(pick_agent(None, None), None);
    }

    #[test]
    fn a_bench_names_the_agent_build_it_ran() {
        let name = |p: &str| agent_build_name(Path::new(p));
        assert_eq!(name("/r/target/agent/uavca-agent"), "the `agent` profile's lean build (`…/agent/uavca-agent`)");
        assert_eq!(name("/r/target/release/uavca-agent"), "the release build (`…/release/uavca-agent`)");
        assert_eq!(name("/opt/bin/uavca-agent"), "another build (`…/bin/uavca-agent`)");
    }
}
