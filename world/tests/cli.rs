//! The `uavca-world` binary: run folders, determinism, and refusals before anything starts.

use std::path::{Path, PathBuf};
use std::process::Command;

fn world() -> Command {
    Command::new(env!("CARGO_BIN_EXE_uavca-world"))
}

/// `Command::output` with a deadline; the child is killed and reaped if it overruns (or the test panics).
trait RunWithin {
    fn run(&mut self) -> std::process::Output;
}

impl RunWithin for Command {
    fn run(&mut self) -> std::process::Output {
        uavca_tests::output_within(self, std::time::Duration::from_secs(120))
    }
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
    world().arg("sim").arg(scenario).arg("--out").arg(out).args(extra).run()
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
        // Unbounded work from one value is refused before anything starts.
        (vec!["--set", "sim.dt=1e-300"], "at most 1e7 ticks a run"),
        (vec!["--set", "sim.duration=1e9"], "at most 1e7 ticks a run"),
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
fn work_beyond_its_bounds_is_refused_before_it_starts() {
    let dir = tmp("bounds");
    std::fs::create_dir_all(&dir).unwrap();
    let refused = |args: &[&std::ffi::OsStr], says: &str| {
        let o = world().args(args).run();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    };
    let os = |s: &'static str| std::ffi::OsStr::new(s);
    // A device and a FIFO are not read (one would never end, the other never begin).
    let fifo = dir.join("fifo.toml");
    let made = Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success());
    assert!(made, "mkfifo");
    for path in [std::ffi::OsStr::new("/dev/zero"), fifo.as_os_str()] {
        refused(&[os("sim"), path], "not a regular file");
    }
    let big = dir.join("big.toml");
    std::fs::write(&big, vec![b'#'; 17 << 20]).unwrap();
    refused(&[os("sim"), big.as_os_str()], "expected at most 16777216");
    // A fleet and a duration whose product is beyond the bound, however generated.
    let fleet = dir.join("fleet.toml");
    let o = world()
        .args(["gen", "random", "-n", "20000", "--size", "4000", "--duration", "600", "--out"])
        .arg(&fleet)
        .run();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("vehicle-ticks"));
    refused(
        &[
            os("sweep"),
            repo("scenarios/head-on.toml").as_os_str(),
            os("--vary"),
            os("params.r_safe=0.5,1"),
            os("--seeds"),
            os("1000000000000000000"),
            os("--out"),
            dir.join("sw").as_os_str(),
        ],
        "at most 1000000 a sweep",
    );
    assert!(!dir.join("sw").exists(), "a refused sweep makes no folder");
    refused(&[os("bench-sim"), os("--n"), os("4294967295")], "vehicle-ticks a size");
}

#[test]
fn generated_scenarios_fly() {
    let dir = tmp("gen");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("c.toml");
    let o = world().args(["gen", "circle", "-n", "6", "--radius", "8", "--out"]).arg(&file).run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = sim(&file, &dir.join("run"), &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("run/trajectory.csv")).unwrap();
    assert!(csv.lines().nth(1).unwrap().starts_with("0,0.0,0,8.0,"), "{}", csv.lines().nth(1).unwrap());
    let o = world().args(["gen", "random", "-n", "4", "--seed", "7"]).run();
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("random-4-seed7"));
    // Past 1000 vehicles: ids 0..=1199 are all vehicles, flown by pilots.
    let big = dir.join("big.toml");
    let o =
        world().args(["gen", "random", "-n", "1200", "--size", "280", "--duration", "0.05", "--out"]).arg(&big).run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = sim(&big, &dir.join("big"), &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("big/trajectory.csv")).unwrap();
    let mut ids: Vec<u32> = csv
        .lines()
        .skip(1)
        .filter(|l| l.starts_with("0,"))
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    ids.sort();
    assert_eq!(ids, (0..1200).collect::<Vec<u32>>(), "every id 0..=1199 flies from tick 0");
    // A pilot flies each: every one is cooperative and answered every tick.
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("big/summary.json")).unwrap()).unwrap();
    let vehicles = summary["vehicles"].as_array().unwrap();
    assert_eq!(vehicles.len(), 1200);
    assert!(vehicles.iter().all(|v| v["cooperative"] == true), "no id past 1000 is taken for an intruder");
    assert_eq!(summary["commands"]["missing"].as_u64().unwrap_or(0), 0, "every vehicle's pilot answered every tick");
}

#[test]
fn the_mcap_log_reads_back_with_every_channel() {
    let dir = tmp("mcap");
    let o = sim(&repo("scenarios/paper-5.1.toml"), &dir, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(dir.join("run.mcap")).unwrap();
    let mut per_topic: std::collections::BTreeMap<String, usize> = Default::default();
    let (mut first, mut last) = (u64::MAX, 0u64);
    let mut schemas: std::collections::BTreeMap<String, String> = Default::default();
    let mut with_metrics: std::collections::BTreeMap<String, usize> = Default::default();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        if m.channel.topic.starts_with("/vehicle/") {
            // The plots: JSON with JSON schemas.
            assert_eq!((m.channel.message_encoding.as_str(), schema.encoding.as_str()), ("json", "jsonschema"));
            let v: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            if v.get("d_tsd").is_some() {
                *with_metrics.entry(m.channel.topic.clone()).or_default() += 1;
            }
        } else {
            // The scene, the frames and the log: Foxglove's own schemas.
            assert_eq!((m.channel.message_encoding.as_str(), schema.encoding.as_str()), ("protobuf", "protobuf"));
            schemas.insert(m.channel.topic.clone(), schema.name.clone());
        }
        *per_topic.entry(m.channel.topic.clone()).or_default() += 1;
        first = first.min(m.log_time);
        last = last.max(m.log_time);
    }
    let traj = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let rows: Vec<Vec<&str>> = traj.lines().skip(1).map(|l| l.split(',').collect()).collect();
    for id in ["0", "1000", "1001"] {
        let n = rows.iter().filter(|r| r[2] == id).count();
        assert_eq!(per_topic[&format!("/vehicle/{id}/state")], n, "{per_topic:?}");
        assert!(!per_topic.contains_key(&format!("/vehicle/{id}/command")), "the command rides in the state");
        let modes = rows.iter().filter(|r| r[2] == id).map(|r| r[8]).collect::<Vec<_>>();
        let changes = 1 + modes.windows(2).filter(|w| w[0] != w[1]).count();
        assert_eq!(per_topic[&format!("/vehicle/{id}/mode")], changes);
    }
    let events = std::fs::read_to_string(dir.join("events.csv")).unwrap().lines().count() - 1;
    assert_eq!(per_topic["/events"], events);
    let want = [("/events", "foxglove.Log"), ("/scene", "foxglove.SceneUpdate"), ("/tf", "foxglove.FrameTransforms")];
    assert_eq!(schemas, want.map(|(t, n)| (t.to_string(), n.to_string())).into_iter().collect());
    // A frame per tick; the metrics (in the state messages) as metrics.csv has them.
    let ticks: std::collections::BTreeSet<&str> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(per_topic["/tf"], ticks.len());
    let metrics = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    let samples_of_0 = metrics.lines().skip(1).filter(|l| l.split(',').nth(2) == Some("0")).count();
    assert!(samples_of_0 > 0);
    assert_eq!(with_metrics["/vehicle/0/state"], samples_of_0);
    // The log spans the run: from tick 0 to the last row or event (an arrival is stamped at the tick it is seen).
    let t_rows: f64 = rows.last().unwrap()[1].parse().unwrap();
    let t_events: f64 = std::fs::read_to_string(dir.join("events.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse::<f64>().unwrap())
        .fold(0.0, f64::max);
    assert_eq!(first, 0);
    assert_eq!(last, (t_rows.max(t_events) * 1e9).round() as u64);
}

#[test]
fn a_sweep_writes_every_row_and_reports_a_bad_cell() {
    let dir = tmp("sweep");
    let o = world()
        .args(["sweep"])
        .arg(repo("scenarios/paper-5.2.toml"))
        .args([
            "--vary",
            "params.r_conflict_in=1.5,1.9",
            "--vary",
            "params.r_conflict_out=2.0,1.8",
            "--seeds",
            "2",
            "--start-jitter",
            "0.05",
            "--jobs",
            "2",
            "--out",
        ])
        .arg(&dir)
        .run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(
        lines[0].starts_with("index,params.r_conflict_in,params.r_conflict_out,seed,status,error,min_separation"),
        "{}",
        lines[0]
    );
    assert_eq!(lines.len(), 1 + 8, "{csv}");
    let bad: Vec<&&str> = lines.iter().skip(1).filter(|l| l.contains(",error,")).collect();
    assert_eq!(bad.len(), 2, "only the (1.9, 1.8) cell is invalid, once per seed:\n{csv}");
    assert!(bad.iter().all(|l| l.contains("1.9,1.8") && l.contains("params.r_conflict_out")), "{csv}");
    let ok: Vec<&&str> = lines.iter().skip(1).filter(|l| l.contains(",ok,")).collect();
    assert_eq!(ok.len(), 6);
    // Seeds jitter the starts: the two seeds of a cell differ.
    let sep = |l: &str| l.split(',').nth(6).unwrap().to_string();
    assert_ne!(sep(ok[0]), sep(ok[1]), "{csv}");
    let png = std::fs::read(dir.join("sweep-min_separation.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000);
    assert!(dir.join("sweep-min_separation.svg").is_file());
}

#[test]
fn report_regenerates_results_and_figures() {
    let dir = tmp("report");
    std::fs::create_dir_all(dir.join("scenarios")).unwrap();
    for f in std::fs::read_dir(repo("scenarios")).unwrap().flatten() {
        std::fs::copy(f.path(), dir.join("scenarios").join(f.file_name())).unwrap();
    }
    let o = world().args(["report", "--quick", "--repo"]).arg(&dir).run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(dir.join("RESULTS.md")).unwrap();
    assert!(md.contains("uavca-world report"));
    // Every figure the text links to exists.
    let links: Vec<&str> = md.split("](").skip(1).map(|s| s.split(')').next().unwrap()).collect();
    assert!(links.len() >= 13, "{links:?}");
    assert!(md.contains("head-on, cooperative: 2.236 m") && md.contains("| cone | all |"), "{md}");
    for l in links {
        let p = dir.join(l);
        assert!(std::fs::read(&p).unwrap().starts_with(b"\x89PNG"), "{}", p.display());
    }
    // The paper's 5.2 row under the paper law keeps R_s with no LoS.
    assert!(md.lines().any(|l| l.starts_with("| paper-5.2 | paper | line_of_sight | 1.199 | 0 |")), "{md}");
}

#[test]
fn feasibility_reports_the_head_on_limit() {
    let dir = tmp("feas");
    let o = world().arg("feasibility").arg(repo("scenarios/paper-5.2.toml")).arg("--out").arg(&dir).run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("head-on, cooperative: 2.236 m"), "{text}");
    assert!(text.contains("R_c_in = 1.5 is inside it"), "{text}");
    assert_eq!(
        text.lines().filter(|l| l.trim_start().chars().next().is_some_and(|c| c.is_ascii_digit())).count(),
        12,
        "{text}"
    );
    assert!(std::fs::read(dir.join("feasibility.png")).unwrap().starts_with(b"\x89PNG"));
}

#[test]
fn bench_policies_quick_ranks_every_policy_on_the_same_runs() {
    let dir = tmp("bench");
    let o = world().args(["bench-policies", "--quick", "--repo"]).arg(repo("")).arg("--out").arg(&dir).run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("bench.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    // 9 cases x 2 delays x 2 compensation settings, for each of 4 policies.
    assert_eq!(rows.len(), 4 * 9 * 2 * 2, "{csv}");
    for p in ["none", "paper", "cone", "orca"] {
        assert_eq!(rows.iter().filter(|r| r[0] == p).count(), 36);
    }
    assert!(rows.iter().all(|r| r[5] == "ok"), "{csv}");
    // Every loss is the law's or excused for one reason; attributable collisions <= raw.
    let n = |r: &Vec<&str>, i: usize| r[i].parse::<u32>().unwrap();
    assert!(rows.iter().all(|r| n(r, 8) + n(r, 9) + n(r, 10) + n(r, 11) == n(r, 7)), "{csv}");
    assert!(rows.iter().all(|r| n(r, 13) <= n(r, 12)), "{csv}");
    // Of the attributable ones, those with a third party near: never more.
    assert!(rows.iter().all(|r| n(r, 22) <= n(r, 8) && n(r, 23) <= n(r, 13)), "{csv}");
    // A pair alone is never crowded; the circles of the quick set are.
    let crowded = |group: &str| rows.iter().filter(|r| r[1] == group).map(|r| n(r, 22)).sum::<u32>();
    assert_eq!(crowded("head-on"), 0, "{csv}");
    assert!(crowded("circle") > 0, "{csv}");
    // The same cases for every policy.
    let cases = |p: &str| rows.iter().filter(|r| r[0] == p).map(|r| (r[2], r[3], r[4])).collect::<Vec<_>>();
    assert_eq!(cases("none"), cases("cone"));
    let md = std::fs::read_to_string(dir.join("bench.md")).unwrap();
    assert!(md.contains("| cone | all |") && md.contains("| orca | all |"), "{md}");
    for m in ["los-share", "collisions", "min-separation", "arrivals", "path-ratio", "time-to-goal", "control-effort"] {
        assert!(dir.join(format!("bench-{m}.png")).is_file(), "{m}");
    }
}

#[test]
fn bench_policies_flies_the_evaluation_set_apart_from_the_tuning_suite() {
    let dir = tmp("bench-eval");
    let o = world()
        .args(["bench-policies", "--cases", "eval", "--quick", "--shard", "2/3", "--repo"])
        .arg(repo(""))
        .arg("--out")
        .arg(&dir)
        .run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("bench.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    // The quick set's 48 cases, every third from the second: 16, x 2 delays x 2 settings x 4 laws.
    assert_eq!(rows.len(), 16 * 2 * 2 * 4, "{csv}");
    assert!(rows.iter().all(|r| r[2].starts_with("eval-") && r[5] == "ok"), "{csv}");
    let md = std::fs::read_to_string(dir.join("bench.md")).unwrap();
    assert!(md.contains("| intruder |") && md.contains("| overtaken |"), "{md}");
    // Overrides reach every case: a guard flown on the tuning suite changes cone's runs only.
    let guarded = tmp("bench-guard");
    let o = world()
        .args(["bench-policies", "--quick", "--set", "params.cone_guard=true", "--repo"])
        .arg(repo(""))
        .arg("--out")
        .arg(&guarded)
        .run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bad = world()
        .args(["bench-policies", "--quick", "--set", "params.cone_guard=maybe", "--repo"])
        .arg(repo(""))
        .arg("--out")
        .arg(tmp("bench-bad"))
        .run();
    assert!(!bad.status.success());
    assert!(
        String::from_utf8_lossy(&bad.stderr).contains("params.cone_guard"),
        "{}",
        String::from_utf8_lossy(&bad.stderr)
    );
}

#[test]
fn a_sweep_can_fly_agent_processes() {
    let dir = tmp("sweep-run");
    let o = world()
        .arg("sweep")
        .arg(repo("scenarios/paper-5.2.toml"))
        .args(["--vary", "link.delay=0,0.03", "--engine", "run", "--jobs", "1", "--out"])
        .arg(&dir)
        .run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().filter(|l| l.contains(",ok,")).count(), 2, "{csv}");
    // Each cell is a full run folder written by `uavca-world run`.
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("runs/0000/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["engine"], "run");
    assert_eq!(summary["min_vehicle_separation"].as_f64().unwrap(), 1.199377851630144);
}

#[test]
fn sim_refuses_a_direct_link_naming_link_mode_before_anything_starts() {
    let out = tmp("direct");
    let o = sim(
        &repo("scenarios/paper-5.2.toml"),
        &out,
        &["--set", "link.mode=\"direct\"", "--set", "sim.clock=\"realtime\""],
    );
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("link.mode"), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!out.exists(), "no run folder for a refused run");
}

#[test]
fn sim_on_the_realtime_clock_says_what_ran() {
    let out = tmp("virtual-realtime");
    let o = sim(
        &repo("scenarios/paper-5.2.toml"),
        &out,
        &["--set", "sim.clock=\"realtime\"", "--set", "link.delay=0.0237"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let written: toml::Table = std::fs::read_to_string(out.join("scenario.toml")).unwrap().parse().unwrap();
    assert_eq!(written["sim"]["clock"].as_str(), Some("realtime"));
    assert_eq!(written["link"]["delay"].as_float(), Some(0.0237));
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["clock"], "realtime");
    assert_eq!(summary["engine"], "sim");
    // A sub-tick delay: each state goes with the first truth at or after it
    // falls due (3 ticks), where lockstep rounds it to the nearest tick (2).
    assert_eq!(summary["link"]["age"]["p50"].as_f64(), Some(0.03));
    // The written scenario reruns to the same flight on the same clock.
    let again = tmp("virtual-realtime-again");
    assert!(sim(&out.join("scenario.toml"), &again, &[]).status.success());
    assert_eq!(
        std::fs::read(out.join("trajectory.csv")).unwrap(),
        std::fs::read(again.join("trajectory.csv")).unwrap()
    );
}

#[test]
fn huge_or_nonsense_durations_are_refused_naming_the_flag() {
    let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
    let ep = format!("tcp/127.0.0.1:{port}");
    let scenario = repo("scenarios/paper-5.2.toml");
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["router", "--listen", &ep, "--for", "1e20"], "--for"),
        (vec!["router", "--listen", &ep, "--for", "NaN"], "--for"),
        (vec!["run", scenario.to_str().unwrap(), "--tick-timeout", "1e20"], "--tick-timeout"),
        (vec!["serve", scenario.to_str().unwrap(), "--listen", &ep, "--join-timeout=-1"], "--join-timeout"),
    ];
    for (args, flag) in cases {
        let o = world().args(&args).run();
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(flag) && err.trim().lines().count() == 1, "{args:?}: {err}");
    }
}

#[test]
fn an_mcap_path_is_checked_before_the_run_folder_is_made() {
    let dir = tmp("mcap-paths");
    std::fs::create_dir_all(&dir).unwrap();
    let scenario = repo("scenarios/head-on.toml");
    let fly = |out: &str, mcap: &Path, extra: &[&str]| {
        world().arg("sim").arg(&scenario).arg("--out").arg(dir.join(out)).arg("--mcap").arg(mcap).args(extra).run()
    };
    let o = fly("a", Path::new("/nonexistent/x.mcap"), &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("/nonexistent") && err.contains("does not exist"), "{err}");
    assert!(!dir.join("a").exists(), "no run folder is made for a run that cannot write its log");
    let log = dir.join("log.mcap");
    std::fs::write(&log, "someone's file").unwrap();
    let o = fly("b", &log, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("the file exists") && err.contains("--force"), "{err}");
    assert_eq!(std::fs::read(&log).unwrap(), b"someone's file", "an existing file is never replaced unasked");
    assert!(!dir.join("b").exists());
    let o = fly("c", &log, &["--force"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read(&log).unwrap().ends_with(b"\x89MCAP0\r\n"), "--force replaces it with the run's log");
}

#[test]
fn bench_sim_flies_each_law_asked_and_refuses_an_unknown_one() {
    let o = world()
        .args(["bench-sim", "--policy", "cone,orca", "--n", "10,40", "--ticks", "20", "--all-pairs-up-to", "0"])
        .run();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8_lossy(&o.stdout);
    let rows: Vec<&str> = table.lines().filter(|l| l.starts_with("| `")).collect();
    // One row per law and size, law by law, each law's cost against its own first size.
    let laws: Vec<&str> = rows.iter().map(|r| r.split('|').nth(1).unwrap().trim()).collect();
    assert_eq!(laws, ["`cone`", "`cone`", "`orca`", "`orca`"], "{table}");
    assert!(rows[0].contains("| 1.00× |") && rows[2].contains("| 1.00× |"), "{table}");
    let o = world().args(["bench-sim", "--policy", "warp", "--n", "10"]).run();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("--policy") && err.contains("warp"), "{err}");
}
