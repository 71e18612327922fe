//! Every class of bad input is refused before anything starts, with one line
//! naming the flag or key: numbers out of range (1e20, NaN, negative, zero
//! where it means nothing), a delay longer than the run, an unsafe scenario
//! name, a lease below its floor, the agent's own flags. `run` refuses before
//! it spawns a single agent: no process is left behind.

use std::process::Command;
use std::time::Duration;
use uavca_tests::*;

const T: Duration = Duration::from_secs(60);

/// Runs a binary that must refuse: non-zero, one line on stderr naming `what`.
fn refused(cmd: &mut Command, what: &str) {
    let o = output_within(cmd, T);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{cmd:?} was accepted");
    assert!(err.contains(what), "{cmd:?}: the refusal does not name {what}: {err}");
    assert_eq!(err.trim().lines().count(), 1, "{cmd:?}: one line, not more: {err}");
}

#[test]
fn bad_scenario_values_are_refused_by_run_before_any_agent_starts() {
    let dir = tmp("bad-values");
    let scenario = repo("scenarios/paper-5.2.toml");
    let run = format!("bad{}", std::process::id());
    for (set, key) in [
        ("link.delay=1e20", "link.delay"),
        ("link.delay=-0.1", "link.delay"),
        ("link.jitter=1e9", "link.jitter"),
        ("sim.duration=nan", "sim.duration"),
        ("sim.duration=0", "sim.duration"),
        ("sim.dt=-0.01", "sim.dt"),
        ("params.speed=inf", "params.speed"),
        ("name=\"../..\"", "name"),
        ("name=\"a/b\"", "name"),
    ] {
        let out = dir.join("run");
        refused(
            Command::new(bin("uavca-world"))
                .arg("run")
                .arg(&scenario)
                .args(["--set", set, "--run", &run, "--out"])
                .arg(&out),
            key,
        );
        assert!(!out.join("trajectory.csv").exists(), "{set}: nothing starts on a bad scenario");
        assert_eq!(count_processes(&["uavca-agent", "--run", &run]), 0, "{set}: an agent was started");
    }
}

#[test]
fn bad_flags_are_refused_naming_the_flag() {
    let ep = free_endpoint();
    let scenario = repo("scenarios/paper-5.2.toml");
    let world = || Command::new(bin("uavca-world"));
    let agent = || Command::new(bin("uavca-agent"));
    refused(world().arg("run").arg(&scenario).args(["--lease", "0.05"]), "--lease");
    refused(world().arg("run").arg(&scenario).args(["--lease", "NaN"]), "--lease");
    refused(world().arg("run").arg(&scenario).args(["--tick-timeout", "0"]), "--tick-timeout");
    refused(world().arg("run").arg(&scenario).args(["--join-timeout", "1e300"]), "--join-timeout");
    refused(world().args(["router", "--listen", &ep, "--for=-3"]), "--for");
    refused(world().args(["bench", "--lockstep", "30,0"]), "--lockstep");
    refused(world().arg("sim").arg(&scenario).args(["--threads", "0"]), "--threads");
    let out = tmp("bad-jitter").join("sweep").display().to_string();
    refused(
        world().arg("sweep").arg(&scenario).args(["--vary", "params.speed=5", "--out", &out, "--start-jitter=-1"]),
        "--start-jitter = -1",
    );
    refused(world().args(["gen", "circle", "-n", "4", "--jitter", "NaN"]), "--jitter = NaN");
    refused(world().args(["gen", "eval", "--case", "2400"]), "--case: 2400");
    refused(world().args(["gen", "train", "--case", "160"]), "--case: 160");
    for (flag, value) in [("--wait", "NaN"), ("--wait", "-1"), ("--idle", "1e20"), ("--lease", "0")] {
        refused(agent().args(["--id", "0", "--connect", &ep, &format!("{flag}={value}")]), flag);
    }
}

/// A fleet beyond the open-file limit: the soft limit is raised up to the hard
/// one when that is enough (100 agents under a soft limit of 64 fly; without
/// the raise the world failed at vehicle 88 with EMFILE), and when the hard
/// limit is too low the run is refused before any agent starts, with the fix.
#[test]
fn a_fleet_beyond_the_open_file_limit_raises_it_or_is_refused_with_the_fix() {
    if Command::new("prlimit").arg("--version").output().is_err() {
        eprintln!(
            "SKIPPED a_fleet_beyond_the_open_file_limit_raises_it_or_is_refused_with_the_fix: no prlimit (util-linux)"
        );
        return;
    }
    let dir = tmp("fd-limit");
    let fleet = dir.join("c100.toml");
    let o = output_within(
        Command::new(bin("uavca-world"))
            .args(["gen", "circle", "-n", "100", "--radius", "40", "--duration", "0.2", "--out"])
            .arg(&fleet),
        T,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let run = |limits: &str, out: &str| {
        let mut cmd = Command::new("prlimit");
        cmd.arg(format!("--nofile={limits}"))
            .arg(bin("uavca-world"))
            .arg("run")
            .arg(&fleet)
            .arg("--out")
            .arg(dir.join(out));
        cmd
    };
    refused(&mut run("64:64", "refused"), "ulimit -n 356");
    assert!(!dir.join("refused").exists(), "nothing started");
    let o = output_within(&mut run("64:4096", "raised"), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(summary(&dir.join("raised"))["completed"], true);
}
