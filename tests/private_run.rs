//! A default local `run` is private: the world listens on a unix socket in a
//! folder only its user can enter, and on no TCP port, so another local user
//! can neither steer nor end it. Needs root to act as another user (uid
//! 65534); without it the test says so loudly and skips.

use std::os::unix::ffi::OsStrExt;
use std::os::unix::fs::{MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;
use uavca_tests::*;

const T: Duration = Duration::from_secs(60);

/// The private socket folders of world `pid`.
fn socket_folders(pid: u32) -> Vec<PathBuf> {
    let prefix = format!("uavca-run-{pid}-");
    std::fs::read_dir(std::env::temp_dir())
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .map(|e| e.path())
        .collect()
}

/// Connects to the unix socket `path` as uid/gid 65534 (in a forked child,
/// which calls only async-signal-safe functions). `Ok(())` if it connected,
/// else the child's errno.
fn connect_as_nobody(path: &Path) -> Result<(), i32> {
    let mut addr: libc::sockaddr_un = unsafe { std::mem::zeroed() };
    addr.sun_family = libc::AF_UNIX as libc::sa_family_t;
    let bytes = path.as_os_str().as_bytes();
    assert!(bytes.len() < addr.sun_path.len(), "socket path too long");
    for (d, s) in addr.sun_path.iter_mut().zip(bytes) {
        *d = *s as libc::c_char;
    }
    // SAFETY: the child runs only async-signal-safe calls on memory prepared before the fork.
    unsafe {
        let pid = libc::fork();
        assert!(pid >= 0, "fork");
        if pid == 0 {
            if libc::setgid(65534) != 0 || libc::setuid(65534) != 0 {
                libc::_exit(100);
            }
            let fd = libc::socket(libc::AF_UNIX, libc::SOCK_STREAM, 0);
            let len = std::mem::size_of::<libc::sockaddr_un>() as libc::socklen_t;
            let r = libc::connect(fd, &addr as *const libc::sockaddr_un as *const libc::sockaddr, len);
            let errno = *libc::__errno_location();
            libc::_exit(if r == 0 { 0 } else { errno.clamp(1, 99) });
        }
        let mut status = 0;
        libc::waitpid(pid, &mut status, 0);
        assert!(libc::WIFEXITED(status), "the child did not exit");
        match libc::WEXITSTATUS(status) {
            0 => Ok(()),
            100 => panic!("could not become uid 65534"),
            e => Err(e),
        }
    }
}

/// Inodes of the TCP sockets listening on this machine (`/proc/net/tcp{,6}`, state `0A`).
fn listening_tcp_inodes() -> Vec<String> {
    let mut out = Vec::new();
    for f in ["/proc/net/tcp", "/proc/net/tcp6"] {
        for line in std::fs::read_to_string(f).unwrap_or_default().lines().skip(1) {
            let cols: Vec<&str> = line.split_whitespace().collect();
            if cols.get(3) == Some(&"0A") {
                out.extend(cols.get(9).map(|s| s.to_string()));
            }
        }
    }
    out
}

/// The socket inodes process `pid` holds open.
fn socket_inodes(pid: u32) -> Vec<String> {
    std::fs::read_dir(format!("/proc/{pid}/fd"))
        .map(|d| {
            d.flatten()
                .filter_map(|e| std::fs::read_link(e.path()).ok())
                .filter_map(|l| l.to_string_lossy().strip_prefix("socket:[")?.strip_suffix(']').map(str::to_string))
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn another_local_user_cannot_reach_a_default_run() {
    // SAFETY: getuid has no preconditions.
    if unsafe { libc::getuid() } != 0 {
        eprintln!("SKIPPED another_local_user_cannot_reach_a_default_run: needs root to act as another user");
        return;
    }
    let dir = tmp("private-run");
    let run = format!("private{}", std::process::id());
    let mut w = Proc::start(
        Command::new(bin("uavca-world"))
            .arg("run")
            .arg(repo("scenarios/circle-8.toml"))
            .args(["--set", "sim.clock=\"realtime\"", "--set", "sim.duration=30.0", "--run", &run, "--out"])
            .arg(dir.join("run")),
    );
    w.wait_line("tick 50", T);
    let folders = socket_folders(w.pid());
    assert_eq!(folders.len(), 1, "one private socket folder for the run: {folders:?}");
    let folder = &folders[0];
    let meta = std::fs::metadata(folder).unwrap();
    assert_eq!(meta.permissions().mode() & 0o777, 0o700, "{}", folder.display());
    assert_eq!(meta.uid(), 0, "the folder is its user's");
    let socket = folder.join("world.sock");
    assert!(socket.exists(), "the world listens on {}", socket.display());
    // Another user is stopped at the folder: EACCES, before any zenoh handshake.
    assert_eq!(connect_as_nobody(&socket), Err(libc::EACCES), "uid 65534 reached the world's socket");
    // And there is no TCP port to go around it.
    let listening = listening_tcp_inodes();
    let world_tcp: Vec<String> = socket_inodes(w.pid()).into_iter().filter(|i| listening.contains(i)).collect();
    assert!(world_tcp.is_empty(), "the world listens on TCP too: inodes {world_tcp:?}");
    // Its own user's agents fly the run: it ends when interrupted, its folder with it.
    let sent = Command::new("kill").args(["-INT", &w.pid().to_string()]).status().unwrap();
    assert!(sent.success());
    let (status, out) = w.wait_exit(T);
    assert!(!status.success() && out.contains("interrupted"), "{out}");
    assert!(!folder.exists(), "the socket folder outlived its run: {}", folder.display());
}
