//! An agent that finds no world gives up in time with one line naming the endpoint and the run.

use std::process::Command;
use std::time::{Duration, Instant};

#[test]
fn no_world_within_wait_exits_nonzero_naming_endpoint_and_run() {
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let ep = format!("tcp/127.0.0.1:{port}");
    let started = Instant::now();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_uavca-agent"));
    cmd.args(["--id", "0", "--connect", &ep, "--run", "nowhere", "--wait", "1"]).stderr(std::process::Stdio::piped());
    let out = uavca_tests::output_within(&mut cmd, Duration::from_secs(30));
    assert!(started.elapsed() < Duration::from_secs(20));
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(&ep) && err.contains("nowhere"), "{err}");
    assert!(err.trim().lines().count() == 1, "{err}");
}

#[test]
fn a_bad_wait_is_refused_with_one_line() {
    for wait in ["1e20", "0", "-3", "NaN"] {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_uavca-agent"));
        cmd.args(["--id", "0", "--connect", "tcp/127.0.0.1:9", &format!("--wait={wait}")])
            .stderr(std::process::Stdio::piped());
        let out = uavca_tests::output_within(&mut cmd, Duration::from_secs(30));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains("--wait") && err.trim().lines().count() == 1,
            "--wait {wait}: {err}"
        );
    }
}
