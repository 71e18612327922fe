//! An agent that a world started ends with that world: the parent-death
//! signal, asked for by the agent itself so the world can start it with a
//! plain spawn (no code between fork and exec, hence no fork of a large world).

/// Asks the kernel for SIGTERM when `parent` (the world that started this
/// process) dies, however it dies (SIGKILL included). Linux only; elsewhere
/// nothing. Strictly the signal comes when the spawning *thread* ends, so a
/// world spawns its agents from a thread that outlives them.
pub fn die_with(parent: u32) -> Result<(), String> {
    #[cfg(target_os = "linux")]
    {
        // SAFETY: prctl with these arguments only sets a process attribute.
        if unsafe { libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM) } != 0 {
            return Err(format!("--die-with {parent}: prctl: {}", std::io::Error::last_os_error()));
        }
        // The world may have died before the prctl: then no signal will come.
        // SAFETY: getppid cannot fail.
        let now = unsafe { libc::getppid() } as u32;
        if now != parent {
            return Err(format!(
                "--die-with {parent}: that process is no longer this one's parent (it is {now}): the world is gone"
            ));
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = parent;
    Ok(())
}

#[cfg(all(test, target_os = "linux"))]
mod tests {
    use super::*;

    #[test]
    fn a_process_that_is_not_the_parent_is_refused_naming_both() {
        // SAFETY: getppid cannot fail.
        let parent = unsafe { libc::getppid() } as u32;
        assert_eq!(die_with(parent), Ok(()));
        let e = die_with(parent.wrapping_add(1)).unwrap_err();
        assert!(
            e.contains(&format!("--die-with {}", parent.wrapping_add(1))) && e.contains(&parent.to_string()),
            "{e}"
        );
    }
}
