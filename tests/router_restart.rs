//! A standalone router killed and restarted in the middle of a realtime run:
//! the run never hangs, and the restarted router carries the next run. Its own test binary, so no other process test runs
//! beside it and loads the machine. Loopback, a free port, multicast off.

use std::process::Command;
use std::time::Duration;
use uavca_tests::*;

const T: Duration = Duration::from_secs(60);

fn world() -> Command {
    Command::new(bin("uavca-world"))
}

#[test]
fn a_restarted_router_never_hangs_the_run() {
    let dir = tmp("router-restart");
    let ep = free_endpoint();
    let router = || {
        let mut r = Proc::start(world().args(["router", "--listen", &ep, "--for", "120"]));
        r.wait_line("zenoh router listening", T);
        r
    };
    let mut first = router();
    let run = format!("restart{}", std::process::id());
    let duration = 6.0;
    let mut w = Proc::start(
        world()
            .arg("run")
            .arg(repo("scenarios/circle-8.toml"))
            .args(["--set", "sim.clock=\"realtime\"", "--set", &format!("sim.duration={duration:?}")])
            .args(["--connect", &ep, "--run", &run, "--out"])
            .arg(&dir),
    );
    w.wait_line("tick 100", T);
    let needles = ["uavca-agent", "--run", run.as_str()];
    let killed = std::time::Instant::now();
    first.kill();
    // The agents lose their world with the router: each ends with one line, at once.
    assert!(eventually(Duration::from_secs(10), || count_processes(&needles) == 0), "agents left behind");
    let agents_done = killed.elapsed();
    let _second = router();
    let second_up = std::time::Instant::now();
    let (status, out) = w.wait_exit(T);
    let world_done = killed.elapsed();
    let s = summary(&dir);
    let left = read(&dir, "events.csv").lines().filter(|l| l.contains(",agent_left,")).count();
    eprintln!(
        "RESULT router killed mid-run and restarted: agents gone after {:.2} s; world {} after {:.2} s with {left} agent_left events; completed {}",
        agents_done.as_secs_f64(),
        status,
        world_done.as_secs_f64(),
        s["completed"]
    );
    assert!(agents_done < Duration::from_secs(3), "agents took {agents_done:?} to notice their router was gone");
    // Never a hang: the world flies its vehicles on their last commands to the end of the run.
    assert!(status.success(), "{out}");
    assert!(world_done < Duration::from_secs_f64(duration + 10.0), "{out}");
    assert_eq!(s["completed"], true);
    // The gap is on record: every agent's loss of its world shows as agent_left.
    assert_eq!(left, 8, "{}", read(&dir, "events.csv"));
    // The restarted router is a working router on the same endpoint: a new
    // lockstep run through it flies exactly as the simulator does.
    let sets = ["--set", "sim.duration=1.0"];
    let o = output_within(
        world().arg("sim").arg(repo("scenarios/circle-8.toml")).args(sets).arg("--out").arg(dir.join("sim")),
        T,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let next = dir.join("next");
    let o = output_within(
        world()
            .arg("run")
            .arg(repo("scenarios/circle-8.toml"))
            .args(sets)
            .args(["--connect", &ep, "--run", &format!("{run}b"), "--out"])
            .arg(&next),
        T,
    );
    assert!(o.status.success(), "a run through the restarted router failed:\n{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        read(&next, "trajectory.csv") == read(&dir.join("sim"), "trajectory.csv"),
        "the run through the restarted router differs from sim"
    );
    eprintln!(
        "RESULT the restarted router ({:.1} s old) carried a second run equal to sim",
        second_up.elapsed().as_secs_f64()
    );
}
