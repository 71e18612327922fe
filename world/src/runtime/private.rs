//! Folders only this user can enter, for one run: the fresh certificates of
//! `run --secure` and the unix socket of a default local `run`. Each is
//! removed when its run ends; a run that was killed leaves one behind, which
//! the next run of the same kind removes once its world process is gone.

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// A folder of mode 0700 under the temporary folder, removed when dropped.
#[derive(Debug)]
pub struct PrivateFolder {
    dir: PathBuf,
}

impl PrivateFolder {
    /// A new folder `<tmp>/<prefix><pid>-<nonce>`, after removing this user's
    /// folders of that prefix whose world process is gone.
    pub fn new(prefix: &str) -> Result<PrivateFolder> {
        use std::os::unix::fs::DirBuilderExt;
        let tmp = std::env::temp_dir();
        remove_dead_runs_folders(&tmp, prefix);
        let dir = tmp.join(format!("{prefix}{}-{}", std::process::id(), nonce()));
        std::fs::DirBuilder::new()
            .mode(0o700)
            .create(&dir)
            .with_context(|| format!("creating the private folder {}", dir.display()))?;
        Ok(PrivateFolder { dir })
    }

    pub fn path(&self) -> &Path {
        &self.dir
    }
}

impl Drop for PrivateFolder {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// The prefix of a default local run's socket folder.
pub const SOCKET_PREFIX: &str = "uavca-run-";

/// A default local `run`'s transport: Zenoh's unix socket in a private folder.
/// Only this user (and root) can reach it: no other local user can steer, end
/// or listen to the run, as anyone could on a loopback TCP port.
#[derive(Debug)]
pub struct PrivateSocket {
    folder: PrivateFolder,
}

impl PrivateSocket {
    pub fn new() -> Result<PrivateSocket> {
        Ok(PrivateSocket { folder: PrivateFolder::new(SOCKET_PREFIX)? })
    }

    /// The socket's endpoint, for the world to listen on and its agents to connect to.
    pub fn endpoint(&self) -> String {
        format!("unixsock-stream/{}", self.folder.path().join("world.sock").display())
    }
}

/// Removes the folders in `tmp` named `<prefix><pid>-...` of this user's
/// runs whose world process is gone. A live process's folder, or another
/// user's, is left alone.
pub fn remove_dead_runs_folders(tmp: &Path, prefix: &str) {
    use std::os::unix::fs::MetadataExt;
    let Ok(entries) = std::fs::read_dir(tmp) else { return };
    // SAFETY: getuid has no preconditions and cannot fail.
    let me = unsafe { libc::getuid() };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        let Some(pid) = name.strip_prefix(prefix).and_then(|r| r.split('-').next()?.parse::<u32>().ok()) else {
            continue;
        };
        let ours = std::fs::symlink_metadata(e.path()).is_ok_and(|m| m.is_dir() && m.uid() == me);
        if ours && !Path::new("/proc").join(pid.to_string()).exists() {
            tracing::info!("removing {}, left by a run that died", e.path().display());
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
}

/// A number that differs between runs of one process (the folder must be new).
fn nonce() -> u128 {
    std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_nanos())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_folders_of_dead_runs_are_removed() {
        let tmp = tempfile::tempdir().unwrap();
        let prefix = "uavca-secure-";
        let dead = tmp.path().join(format!("{prefix}{}-1", u32::MAX - 1));
        let live = tmp.path().join(format!("{prefix}{}-2", std::process::id()));
        let other = tmp.path().join(format!("{prefix}notapid-3"));
        let another_kind = tmp.path().join(format!("{SOCKET_PREFIX}{}-4", u32::MAX - 1));
        for d in [&dead, &live, &other, &another_kind] {
            std::fs::create_dir(d).unwrap();
            std::fs::write(d.join("ca.key"), "k").unwrap();
        }
        remove_dead_runs_folders(tmp.path(), prefix);
        assert!(!dead.exists(), "the folder of a dead world is removed");
        assert!(live.exists() && other.exists(), "a live world's folder, or a stranger's, is left alone");
        assert!(another_kind.exists(), "only folders of the prefix asked for");
    }

    #[test]
    fn a_private_folder_is_the_users_alone_and_goes_with_its_run() {
        use std::os::unix::fs::PermissionsExt;
        let socket = PrivateSocket::new().unwrap();
        let dir = socket.folder.path().to_path_buf();
        let mode = std::fs::metadata(&dir).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o700, "{}", dir.display());
        assert!(socket.endpoint().starts_with("unixsock-stream//") && socket.endpoint().ends_with("/world.sock"));
        drop(socket);
        assert!(!dir.exists(), "removed with its run");
    }
}
