//! The `uavca-world` binary: run folders, determinism, and refusals before anything starts.

use std::path::{Path, PathBuf};
use std::process::Command;

fn world() -> Command {
    Command::new(env!("CARGO_BIN_EXE_uavca-world"))
}

fn repo(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join(p)
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("uavca-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn sim(scenario: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let out = world().arg("sim").arg(scenario).arg("--out").arg(out).args(extra).output().unwrap();
    out
}

#[test]
fn sim_writes_the_run_folder_and_is_byte_identical() {
    let (a, b) = (tmp("a"), tmp("b"));
    let o = sim(&repo("scenarios/paper-5.2.toml"), &a, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("paper-5.2") && stdout.contains("arrived 3/3"), "{stdout}");
    for f in ["scenario.toml", "trajectory.csv", "events.csv", "summary.json", "metrics.csv"] {
        assert!(a.join(f).is_file(), "{f} missing");
    }
    assert!(sim(&repo("scenarios/paper-5.2.toml"), &b, &[]).status.success());
    let ta = std::fs::read(a.join("trajectory.csv")).unwrap();
    assert_eq!(ta, std::fs::read(b.join("trajectory.csv")).unwrap());
    assert!(ta.starts_with(b"tick,t,id,x,y,psi,v,omega,mode\n"));
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(a.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["los_events"], 0);
    assert_eq!(summary["vehicles"].as_array().unwrap().len(), 3);
    // The recorded scenario reruns to the same trajectory.
    let c = tmp("c");
    assert!(sim(&a.join("scenario.toml"), &c, &[]).status.success());
    assert_eq!(ta, std::fs::read(c.join("trajectory.csv")).unwrap());
}

#[test]
fn bad_input_is_refused_with_one_clear_line() {
    let out = tmp("bad");
    for (args, key) in [
        (vec!["--set", "params.r_conflict_out=1.0"], "params.r_conflict_out"),
        (vec!["--set", "sim.dt=0"], "sim.dt"),
        (vec!["--set", "params.policy=warp"], "params.policy"),
        (vec!["--set", "nonsense"], "KEY=VALUE"),
    ] {
        let o = sim(&repo("scenarios/paper-5.2.toml"), &out, &args);
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(key), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!out.join("trajectory.csv").exists(), "nothing starts on a bad scenario");
    }
    let o = sim(Path::new("/nonexistent/x.toml"), &out, &[]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("/nonexistent/x.toml"));
}

#[test]
fn generated_scenarios_fly() {
    let dir = tmp("gen");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("c.toml");
    let o = world().args(["gen", "circle", "-n", "6", "--radius", "8", "--out"]).arg(&file).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = sim(&file, &dir.join("run"), &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("run/trajectory.csv")).unwrap();
    assert!(csv.lines().nth(1).unwrap().starts_with("0,0,0,8,"), "{}", csv.lines().nth(1).unwrap());
    let o = world().args(["gen", "random", "-n", "4", "--seed", "7"]).output().unwrap();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("random-4-seed7"));
}
