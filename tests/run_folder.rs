//! Nothing lost: the run folder is written as the run flies. A world killed
//! mid-run leaves every flushed tick (equal to the reference run's rows) and
//! `summarize` rebuilds its summary; Ctrl-C leaves a summary that says the run
//! did not complete; a full disk ends with one line naming the file; an
//! existing `--out` is refused unless `--force`. Loopback only, multicast off.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};
use uavca_tests::*;

const T: Duration = Duration::from_secs(90);

fn world() -> Command {
    Command::new(bin("uavca-world"))
}

/// A lockstep scenario that flies for several seconds of wall time: 8 UAVs across a 40 m circle.
fn long_circle(dir: &Path) -> PathBuf {
    let file = dir.join("circle.toml");
    let o = output_within(world().args(["gen", "circle", "-n", "8", "--radius", "40", "--out"]).arg(&file), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    file
}

/// The data lines of `trajectory.csv` in `dir`.
fn rows(dir: &Path) -> Vec<String> {
    read(dir, "trajectory.csv").lines().skip(1).map(String::from).collect()
}

fn tick_of(line: &str) -> u64 {
    line.split(',').next().unwrap().parse().unwrap()
}

/// Starts `run`, waits until rows of tick 200 are on disk, stops the world
/// with `signal`, and returns the run folder, the rows on disk and the exit output.
fn stop_mid_flight(dir: &Path, scenario: &Path, signal: &str) -> (PathBuf, Vec<String>, String) {
    let out = dir.join("run");
    let run = format!("{}{}", signal.to_lowercase(), std::process::id());
    let mut w = Proc::start(world().arg("run").arg(scenario).args(["--run", &run, "--out"]).arg(&out));
    let flushed = eventually(T, || {
        std::fs::read_to_string(out.join("trajectory.csv")).is_ok_and(|t| {
            t.lines().last().is_some_and(|l| l.split(',').next().and_then(|k| k.parse::<u64>().ok()) >= Some(200))
        })
    });
    assert!(flushed, "no rows of tick 200 reached the disk while the run flew");
    let sent = Command::new("kill").args([&format!("-{signal}"), &w.pid().to_string()]).status().unwrap();
    assert!(sent.success());
    let (status, output) = w.wait_exit(T);
    assert!(!status.success(), "a run stopped by SIG{signal} exits non-zero:\n{output}");
    let needles = ["uavca-agent", "--run", run.as_str()];
    assert!(eventually(Duration::from_secs(10), || count_processes(&needles) == 0), "agents outlived their world");
    (out.clone(), rows(&out), output)
}

/// The reference run's rows (the in-process simulator flies the same ticks).
fn reference(dir: &Path, scenario: &Path) -> Vec<String> {
    let sim = dir.join("sim");
    let o = output_within(world().arg("sim").arg(scenario).arg("--out").arg(&sim), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    rows(&sim)
}

/// The rows on disk are whole ticks, and exactly the reference's first ones.
fn assert_prefix_of_reference(on_disk: &[String], reference: &[String]) {
    assert!(!on_disk.is_empty() && on_disk.len() < reference.len(), "{} of {} rows", on_disk.len(), reference.len());
    assert!(on_disk == &reference[..on_disk.len()], "the rows on disk differ from the reference's");
    let last = tick_of(on_disk.last().unwrap());
    let whole = reference.iter().filter(|l| tick_of(l) <= last).count();
    assert_eq!(on_disk.len(), whole, "the last tick on disk ({last}) is cut short");
}

#[test]
fn a_killed_world_leaves_every_flushed_tick_and_summarize_rebuilds_its_summary() {
    let dir = tmp("folder-kill");
    let scenario = long_circle(&dir);
    let (out, on_disk, _) = stop_mid_flight(&dir, &scenario, "KILL");
    assert!(!out.join("summary.json").exists(), "a SIGKILLed world cannot have written its summary");
    let reference = reference(&dir, &scenario);
    assert_prefix_of_reference(&on_disk, &reference);
    let last = tick_of(on_disk.last().unwrap());
    eprintln!("RESULT SIGKILL mid-run: {} rows (ticks 0..={last}) on disk, all equal to the reference", on_disk.len());

    let o = output_within(world().arg("summarize").arg(&out), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(&out);
    assert_eq!(s["completed"], false, "{s}");
    assert_eq!(s["ticks"], last + 1, "{s}");
    assert!(s["stopped"].as_str().unwrap().contains("rebuilt from the rows on disk"), "{s}");
    // A second summarize would overwrite what is there: refused with one line.
    let again = output_within(world().arg("summarize").arg(&out), T);
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(
        !again.status.success() && err.contains("already has its summary") && err.trim().lines().count() == 1,
        "{err}"
    );
}

#[test]
fn ctrl_c_leaves_the_flown_ticks_and_a_summary_that_says_the_run_did_not_complete() {
    let dir = tmp("folder-int");
    let scenario = long_circle(&dir);
    let (out, on_disk, output) = stop_mid_flight(&dir, &scenario, "INT");
    assert!(output.contains("interrupted"), "{output}");
    let s = summary(&out);
    assert_eq!(s["completed"], false, "{s}");
    assert_eq!(s["stopped"], "interrupted", "{s}");
    let reference = reference(&dir, &scenario);
    assert_prefix_of_reference(&on_disk, &reference);
    assert_eq!(s["ticks"].as_u64().unwrap(), tick_of(on_disk.last().unwrap()) + 1, "{s}");
    // The MCAP log was closed properly: it ends with the format's magic.
    let mcap = std::fs::read(out.join("run.mcap")).unwrap();
    assert!(mcap.ends_with(b"\x89MCAP0\r\n"), "run.mcap was not finished");
    assert!(out.join("trajectories.png").is_file(), "the flown part is plotted");
}

#[test]
fn sim_on_threads_writes_the_same_run_folder_as_on_one() {
    let dir = tmp("sim-threads");
    let scenario = dir.join("random.toml");
    let gen = ["gen", "random", "-n", "100", "--size", "64", "--duration", "3", "--policy", "cone", "--out"];
    let o = output_within(world().args(gen).arg(&scenario), T);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let fly = |threads: &str| {
        let out = dir.join(format!("on-{threads}"));
        let o = output_within(world().arg("sim").arg(&scenario).args(["--threads", threads, "--out"]).arg(&out), T);
        assert!(o.status.success(), "--threads {threads}: {}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let (one, two) = (fly("1"), fly("2"));
    for file in ["trajectory.csv", "metrics.csv", "events.csv"] {
        assert!(read(&one, file) == read(&two, file), "{file} differs on two threads");
    }
    assert!(read(&one, "events.csv").lines().count() > 10, "a flight with encounters");
}

#[test]
fn an_existing_out_folder_is_refused_unless_forced() {
    let dir = tmp("folder-force");
    let out = dir.join("run");
    let sim_in = |out: &Path, extra: &[&str]| {
        output_within(world().arg("sim").arg(repo("scenarios/paper-5.2.toml")).arg("--out").arg(out).args(extra), T)
    };
    let sim = |extra: &[&str]| sim_in(&out, extra);
    assert!(sim(&[]).status.success());
    let o = sim(&[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--out") && err.contains("not empty"), "{err}");
    // Every file a run writes is one `--force` may replace: a second forced run over the first succeeds.
    std::fs::write(out.join("trajectory.csv"), "from before").unwrap();
    assert!(sim(&["--force"]).status.success());
    let flown = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert!(flown.starts_with("tick,"), "--force replaced the old run's files");
    // A file no run writes makes `--force` refuse, naming it, and nothing is removed.
    std::fs::write(out.join("thesis.tex"), "mine").unwrap();
    std::fs::create_dir_all(out.join("sub")).unwrap();
    std::fs::write(out.join("sub").join("data.bin"), "mine").unwrap();
    let o = sim(&["--force"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("\"sub\"") && err.contains("which no run writes"), "{err}");
    assert!(out.join("thesis.tex").exists() && out.join("sub").join("data.bin").exists());
    assert!(out.join("summary.json").exists(), "a refused --force removes nothing");
    // Without a scenario.toml the folder is no run folder.
    let other = dir.join("notes");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(other.join("metrics.csv"), "keep").unwrap();
    let o = sim_in(&other, &["--force"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("not a run folder"), "{err}");
    assert!(other.join("metrics.csv").exists());
    // The working folder, or one above it, is never cleared, run folder or not.
    std::fs::remove_file(out.join("thesis.tex")).unwrap();
    std::fs::remove_dir_all(out.join("sub")).unwrap();
    for target in [".", ".."] {
        let o = output_within(
            world()
                .current_dir(&out)
                .arg("sim")
                .arg(repo("scenarios/paper-5.2.toml"))
                .args(["--out", target, "--force"]),
            T,
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains("working folder"), "--out {target}: {err}");
    }
    assert!(out.join("summary.json").exists());
}

/// Root and `unshare` are needed for a private tmpfs; without them, say so loudly.
fn can_mount() -> Result<(), String> {
    let uid = Command::new("id").arg("-u").output().map_err(|e| format!("id -u: {e}"))?;
    if String::from_utf8_lossy(&uid.stdout).trim() != "0" {
        return Err("not root".into());
    }
    let probe = Command::new("unshare").args(["-m", "true"]).status().map_err(|e| format!("unshare: {e}"))?;
    probe.success().then_some(()).ok_or_else(|| "unshare -m failed".into())
}

#[test]
fn a_full_disk_ends_with_one_line_naming_the_file() {
    if let Err(why) = can_mount() {
        eprintln!("SKIPPED a_full_disk_ends_with_one_line_naming_the_file: needs root for a private tmpfs ({why})");
        return;
    }
    let dir = tmp("folder-full");
    let scenario = long_circle(&dir);
    let disk = dir.join("disk");
    std::fs::create_dir_all(&disk).unwrap();
    // A 256 KiB tmpfs in a mount namespace of the test's own: it vanishes with the process.
    let script = format!(
        "mount -t tmpfs -o size=256k uavca-full {disk} && exec {world} sim {scenario} --out {disk}/run",
        disk = disk.display(),
        world = bin("uavca-world").display(),
        scenario = scenario.display()
    );
    let started = Instant::now();
    let o = output_within(Command::new("unshare").args(["-m", "sh", "-c", &script]), T);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "a full disk must fail the run:\n{err}");
    let lines: Vec<&str> = err.trim().lines().collect();
    assert_eq!(lines.len(), 1, "one line, not more:\n{err}");
    assert!(
        lines[0].contains("No space left on device") && lines[0].contains(&format!("{}/run/", disk.display())),
        "{err}"
    );
    eprintln!("RESULT full disk after {:.1} s: {}", started.elapsed().as_secs_f64(), lines[0]);
}
