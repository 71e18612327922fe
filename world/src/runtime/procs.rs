//! Agent processes started by `uavca-world run`: one per cooperative vehicle,
//! killed and reaped on drop, so nothing is left behind on success, error or Ctrl-C.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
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

/// The `uavca-agent` binary: `--agent-bin`, or next to this executable.
pub fn agent_binary(explicit: Option<&Path>) -> Result<PathBuf> {
    if let Some(p) = explicit {
        return Ok(p.to_path_buf());
    }
    let me = std::env::current_exe().context("locating uavca-world")?;
    let candidate = me.with_file_name(format!("uavca-agent{}", std::env::consts::EXE_SUFFIX));
    if candidate.is_file() {
        Ok(candidate)
    } else {
        bail!(
            "uavca-agent not found next to {} (build it with `cargo build --release`, or pass --agent-bin)",
            me.display()
        )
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
