//! The `agent` profile's lean agent (`cargo build --profile agent -p uavca-agent`,
//! target/agent/uavca-agent): it flies bit for bit as the release agent and as
//! `sim`, and `run` starts it only while it is not older than the release agent.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, SystemTime};
use uavca_tests::{bin, file_or_skip, read, repo, tmp, Proc};

const T: Duration = Duration::from_secs(120);

/// The lean agent beside the release build, or `None` after saying loudly why the test skips.
fn lean_agent(test: &str) -> Option<PathBuf> {
    let world = bin("uavca-world");
    let target = world.parent().and_then(Path::parent).unwrap_or(Path::new("target"));
    let lean = target.join("agent").join("uavca-agent");
    file_or_skip(test, lean, "lean agent", "build it with `cargo build --profile agent -p uavca-agent`")
}

/// `world` flies `scenario` (`sim`, or `run` with `agent_bin` when given) and returns its trajectory.
fn fly(world: &Path, engine: &str, scenario: &str, sets: &[&str], agent_bin: Option<&Path>, out: &Path) -> String {
    let mut cmd = Command::new(world);
    cmd.arg(engine).arg(repo(scenario)).arg("--out").arg(out).arg("--force");
    for s in sets {
        cmd.args(["--set", s]);
    }
    if let Some(a) = agent_bin {
        cmd.arg("--agent-bin").arg(a);
    }
    let (status, output) = Proc::start(&mut cmd).wait_exit(T);
    assert!(status.success(), "{engine} {scenario} {sets:?} failed:\n{output}");
    read(out, "trajectory.csv")
}

#[test]
fn the_lean_agent_flies_bit_for_bit_as_the_release_agent_and_sim() {
    let Some(lean) = lean_agent("the_lean_agent_flies_bit_for_bit_as_the_release_agent_and_sim") else { return };
    let world = bin("uavca-world");
    let dir = tmp("lean");
    for (scenario, sets) in [
        ("scenarios/paper-5.2.toml", vec![]),
        ("scenarios/paper-5.2.toml", vec!["link.delay=0.03"]),
        ("scenarios/circle-8.toml", vec!["params.policy=cone", "link.delay=0.02"]),
    ] {
        let sim = fly(&world, "sim", scenario, &sets, None, &dir.join("sim"));
        let released = fly(&world, "run", scenario, &sets, Some(&bin("uavca-agent")), &dir.join("release"));
        let leaned = fly(&world, "run", scenario, &sets, Some(&lean), &dir.join("lean"));
        assert!(sim.lines().count() > 200, "{scenario}: a real flight");
        assert!(released == sim, "{scenario} {sets:?}: the release agent's run differs from sim");
        assert!(leaned == sim, "{scenario} {sets:?}: the lean agent's run differs from sim");
    }
}

/// Sets a file's last modification.
fn set_modified(p: &Path, t: SystemTime) {
    std::fs::File::options().write(true).open(p).and_then(|f| f.set_modified(t)).expect("set the modification time");
}

#[test]
fn run_starts_the_lean_agent_only_while_it_is_not_older_than_the_release_agent() {
    // A target folder of our own: the world and its release agent copied into
    // release/, and as agent/uavca-agent a script that leaves a mark, then
    // becomes the release agent.
    let dir = tmp("lean-pick");
    let (release, lean_dir) = (dir.join("release"), dir.join("agent"));
    std::fs::create_dir_all(&release).unwrap();
    std::fs::create_dir_all(&lean_dir).unwrap();
    let world = release.join("uavca-world");
    std::fs::copy(bin("uavca-world"), &world).unwrap();
    std::fs::copy(bin("uavca-agent"), release.join("uavca-agent")).unwrap();
    let mark = dir.join("lean-started");
    let script = lean_dir.join("uavca-agent");
    let body =
        format!("#!/bin/sh\ntouch '{}'\nexec '{}' \"$@\"\n", mark.display(), release.join("uavca-agent").display());
    std::fs::write(&script, body).unwrap();
    std::fs::set_permissions(&script, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    let now = SystemTime::now();
    for (lean_age, started) in [(Duration::from_secs(3600), false), (Duration::ZERO, true)] {
        let _ = std::fs::remove_file(&mark);
        set_modified(&release.join("uavca-agent"), now - Duration::from_secs(60));
        set_modified(&script, now - Duration::from_secs(60) - lean_age);
        let trajectory = fly(&world, "run", "scenarios/paper-5.2.toml", &[], None, &dir.join("out"));
        assert!(trajectory.lines().count() > 200);
        assert_eq!(mark.exists(), started, "lean agent {lean_age:?} older than the release agent: started {started}");
    }
}
