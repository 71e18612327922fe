//! Harness for the cross-crate tests: the built binaries, free loopback
//! endpoints, and child processes that are killed and reaped on drop, also
//! when a test panics.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// A built binary of the workspace (`uavca-world`, `uavca-agent`), next to the test's own target dir.
pub fn bin(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().and_then(Path::parent).expect("target/<profile>/deps");
    let path = dir.join(name);
    assert!(path.is_file(), "{} not built: run the tests with `cargo test --release --workspace`", path.display());
    path
}

pub fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// A fresh temporary directory for one test.
pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("uavca-it-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A free TCP port on loopback, as a Zenoh endpoint.
pub fn free_endpoint() -> String {
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    format!("tcp/127.0.0.1:{}", l.local_addr().unwrap().port())
}

/// A child process that is killed and reaped when dropped. Its stderr lines
/// are collected on a thread so a test can wait for a line (an event, not a sleep).
pub struct Proc {
    child: Option<Child>,
    lines: std::sync::mpsc::Receiver<String>,
    seen: Vec<String>,
}

impl Proc {
    pub fn start(cmd: &mut Command) -> Proc {
        cmd.stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .env("RUST_LOG", "uavca_world=info,uavca_agent=info");
        let mut child = cmd.spawn().expect("spawn");
        let (tx, rx) = std::sync::mpsc::channel();
        for stream in [
            child.stderr.take().map(|s| Box::new(s) as Box<dyn std::io::Read + Send>),
            child.stdout.take().map(|s| Box::new(s) as _),
        ]
        .into_iter()
        .flatten()
        {
            let tx = tx.clone();
            std::thread::spawn(move || {
                for line in BufReader::new(stream).lines().map_while(Result::ok) {
                    let _ = tx.send(line);
                }
            });
        }
        Proc { child: Some(child), lines: rx, seen: Vec::new() }
    }

    pub fn pid(&self) -> u32 {
        self.child.as_ref().unwrap().id()
    }

    /// Waits for an output line containing `needle`; panics after `timeout`.
    pub fn wait_line(&mut self, needle: &str, timeout: Duration) -> String {
        if let Some(l) = self.seen.iter().find(|l| l.contains(needle)) {
            return l.clone();
        }
        let deadline = Instant::now() + timeout;
        loop {
            let left = deadline.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(l) => {
                    self.seen.push(l.clone());
                    if l.contains(needle) {
                        return l;
                    }
                }
                Err(_) => panic!("no line containing {needle:?} within {timeout:?}; saw:\n{}", self.seen.join("\n")),
            }
        }
    }

    /// Waits for the process to exit; panics (and kills it) after `timeout`.
    pub fn wait_exit(&mut self, timeout: Duration) -> (ExitStatus, String) {
        let deadline = Instant::now() + timeout;
        let child = self.child.as_mut().unwrap();
        loop {
            if let Some(status) = child.try_wait().unwrap() {
                // Collect what is left of the output.
                while let Ok(l) = self.lines.recv_timeout(Duration::from_millis(200)) {
                    self.seen.push(l);
                }
                self.child = None;
                return (status, self.seen.join("\n"));
            }
            if Instant::now() >= deadline {
                let _ = child.kill();
                let _ = child.wait();
                panic!("process did not exit within {timeout:?}; output:\n{}", self.seen.join("\n"));
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    /// Is the process still running? (An exit is kept for [`Proc::wait_exit`].)
    pub fn running(&mut self) -> bool {
        self.child.as_mut().is_some_and(|c| matches!(c.try_wait(), Ok(None)))
    }

    pub fn kill(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

impl Drop for Proc {
    fn drop(&mut self) {
        self.kill();
    }
}

/// Live processes whose command line contains every one of `needles`.
pub fn count_processes(needles: &[&str]) -> usize {
    pids_of(needles).len()
}

/// The pids of live (not zombie) processes whose command line contains every one of `needles`.
pub fn pids_of(needles: &[&str]) -> Vec<u32> {
    let mut pids = Vec::new();
    for entry in std::fs::read_dir("/proc").unwrap().flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else { continue };
        let Ok(raw) = std::fs::read(entry.path().join("cmdline")) else { continue };
        let cmdline = String::from_utf8_lossy(&raw).replace('\0', " ");
        let stat = std::fs::read_to_string(entry.path().join("stat")).unwrap_or_default();
        let zombie = stat.rsplit(')').next().is_some_and(|rest| rest.trim_start().starts_with('Z'));
        if !zombie && needles.iter().all(|n| cmdline.contains(n)) {
            pids.push(pid);
        }
    }
    pids
}

/// A process's resident set size [bytes], if it is still there.
pub fn rss_bytes(pid: u32) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Polls `check` until it holds or `timeout` passes.
pub fn eventually(timeout: Duration, mut check: impl FnMut() -> bool) -> bool {
    let deadline = Instant::now() + timeout;
    while Instant::now() < deadline {
        if check() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    check()
}

/// Reads a run folder's file.
pub fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file)).unwrap_or_else(|e| panic!("reading {}: {e}", dir.join(file).display()))
}

pub fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&read(dir, "summary.json")).unwrap()
}

/// Runs a command to completion like `Command::output`, but killed and reaped
/// (with a panic naming it) if it is not done within `timeout`.
pub fn output_within(cmd: &mut Command, timeout: Duration) -> std::process::Output {
    use std::io::Read;
    struct Reap(Child);
    impl Drop for Reap {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
    let child = cmd.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn");
    let mut guard = Reap(child);
    // Each pipe is read on its own thread into a channel: a grandchild that
    // inherited the pipe and outlives the child holds it open, and then the
    // read must not be waited for without a bound.
    let read = |s: Option<Box<dyn Read + Send>>| {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            let mut buf = Vec::new();
            if let Some(mut s) = s {
                let _ = s.read_to_end(&mut buf);
            }
            let _ = tx.send(buf);
        });
        rx
    };
    let out = read(guard.0.stdout.take().map(|s| Box::new(s) as Box<dyn Read + Send>));
    let err = read(guard.0.stderr.take().map(|s| Box::new(s) as Box<dyn Read + Send>));
    let deadline = Instant::now() + timeout;
    let status = loop {
        if let Some(status) = guard.0.try_wait().expect("try_wait") {
            break status;
        }
        assert!(Instant::now() < deadline, "{cmd:?} did not finish within {timeout:?}");
        std::thread::sleep(Duration::from_millis(10));
    };
    let rest = |rx: std::sync::mpsc::Receiver<Vec<u8>>, what: &str| {
        let left = deadline.saturating_duration_since(Instant::now()).max(Duration::from_secs(5));
        rx.recv_timeout(left)
            .unwrap_or_else(|_| panic!("{cmd:?} exited but its {what} stayed open (a process it started?)"))
    };
    std::process::Output { status, stdout: rest(out, "stdout"), stderr: rest(err, "stderr") }
}

/// The Python of the venv `.ci/run` makes for the third-party clients
/// (`tests/python/requirements.txt`): `UAVCA_TEST_PYTHON`, else
/// `.venv-tests/bin/python` in the repository. `None` after saying loudly
/// that test `test` is skipped and how to make the venv.
pub fn python_client(test: &str) -> Option<PathBuf> {
    let python =
        std::env::var_os("UAVCA_TEST_PYTHON").map(PathBuf::from).unwrap_or_else(|| repo(".venv-tests/bin/python"));
    file_or_skip(
        test,
        python,
        "Python clients",
        "make them: python3 -m venv .venv-tests && .venv-tests/bin/pip install -r tests/python/requirements.txt",
    )
}

/// `path` if it is a file; else `None` after saying loudly that test `test`
/// is skipped for want of `what`, and `how` to make it (`.ci/run` does).
pub fn file_or_skip(test: &str, path: PathBuf, what: &str, how: &str) -> Option<PathBuf> {
    if path.is_file() {
        return Some(path);
    }
    eprintln!("SKIPPED {test}: no {what} at {} ({how}; .ci/run does)", path.display());
    None
}
