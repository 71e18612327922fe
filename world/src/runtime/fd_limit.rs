//! Enough open files for a fleet: the world holds a link per agent (plus
//! zenoh's and the run folder's own), so a fleet beyond the usual soft limit
//! of 1024 would fail part way with EMFILE. The soft limit is raised up to
//! the hard one where that is enough; where it is not, the run is refused
//! before anything starts, with the fix in one line.

use anyhow::{bail, Result};

/// Open files the world needs beside one per agent.
pub const FD_MARGIN: u64 = 256;

/// Makes sure this process may open `FD_MARGIN` files more than `agents`.
pub fn ensure_for(agents: usize) -> Result<()> {
    let needed = agents as u64 + FD_MARGIN;
    let mut limit = libc::rlimit { rlim_cur: 0, rlim_max: 0 };
    // SAFETY: getrlimit writes the struct it is given and nothing else.
    if unsafe { libc::getrlimit(libc::RLIMIT_NOFILE, &mut limit) } != 0 {
        return Ok(()); // No limit to read: nothing to raise either.
    }
    let (soft, hard) = (limit.rlim_cur, limit.rlim_max);
    if soft >= needed {
        return Ok(());
    }
    if hard < needed {
        bail!(
            "{agents} agents need about {needed} open files, and this process may open at most {hard} (the hard limit, `ulimit -Hn`); raise it, e.g. `ulimit -n {needed}` as root, or LimitNOFILE={needed} for a service"
        );
    }
    let raised = libc::rlimit { rlim_cur: needed, rlim_max: limit.rlim_max };
    // SAFETY: setrlimit reads the struct it is given; raising the soft limit up to the hard one is always allowed.
    if unsafe { libc::setrlimit(libc::RLIMIT_NOFILE, &raised) } != 0 {
        bail!(
            "{agents} agents need about {needed} open files; raising the soft limit from {soft} failed: {}",
            std::io::Error::last_os_error()
        );
    }
    tracing::info!(from = soft, to = needed, "raised the open-file limit for {agents} agents");
    Ok(())
}
