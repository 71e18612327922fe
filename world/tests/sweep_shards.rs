//! `sweep --shard I/N` and `sweep-merge`, as processes: three shards merged
//! equal the unsharded sweep (but for wall time), and shards of another grid
//! or scenario, or a missing one, are refused with one line.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn world(args: &[&str]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_uavca-world"));
    cmd.args(args);
    uavca_tests::output_within(&mut cmd, std::time::Duration::from_secs(120))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("uavca-shards-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios").join(name).display().to_string()
}

/// A sweep of head-on over two keys and two seeds (12 cells, one of them invalid), into `out`.
fn sweep(file: &str, r_conflict_in: &str, out: &Path, shard: Option<&str>) -> Output {
    let out = out.display().to_string();
    let mut args = vec!["sweep", file, "--vary", r_conflict_in, "--vary", "link.delay=0,0.02", "--seeds", "2"];
    args.extend(["--set", "sim.duration=3", "--out", &out, "--jobs", "2"]);
    if let Some(s) = shard {
        args.extend(["--shard", s]);
    }
    let o = world(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// `sweep.csv` without its wall-time column.
fn without_wall_time(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let wall = header.iter().position(|h| *h == "wall_seconds").unwrap();
    assert_eq!(wall, header.len() - 1, "wall time is the last column");
    text.lines().map(|l| l.rsplit_once(',').unwrap().0.to_string()).collect()
}

fn merge(out: &Path, shards: &[&Path]) -> Output {
    let mut args = vec!["sweep-merge".to_string(), "--out".into(), out.display().to_string()];
    args.extend(shards.iter().map(|s| s.display().to_string()));
    world(&args.iter().map(String::as_str).collect::<Vec<_>>())
}

const GRID: &str = "params.r_conflict_in=1.2,1.5,0.5";

#[test]
fn three_shards_merged_equal_the_unsharded_sweep() {
    let head_on = scenario("head-on.toml");
    let whole = tmp("whole");
    sweep(&head_on, GRID, &whole, None);
    let shards: Vec<PathBuf> = (1..=3).map(|i| tmp(&format!("shard{i}"))).collect();
    for (i, dir) in shards.iter().enumerate() {
        sweep(&head_on, GRID, dir, Some(&format!("{}/3", i + 1)));
        // Each shard flies its own slice only: 4 of the 12 cells.
        assert_eq!(without_wall_time(dir).len(), 1 + 4, "shard {}", i + 1);
    }
    let merged = tmp("merged");
    // In any order.
    let o = merge(&merged, &[&shards[2], &shards[0], &shards[1]]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (a, b) = (without_wall_time(&whole), without_wall_time(&merged));
    assert_eq!(a.len(), 1 + 12);
    assert!(a.iter().any(|l| l.contains(",error,")), "the invalid cell is a row with its error");
    assert_eq!(a, b);
    let plot = |d: &Path| std::fs::read(d.join("sweep-min_separation.svg")).unwrap();
    assert!(plot(&whole) == plot(&merged), "the merged plot is the unsharded one");
}

/// The one line of a refused merge.
/// A copy of a shard folder's files (it holds no subfolders that matter here).
fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        if entry.file_type().unwrap().is_file() {
            std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
        }
    }
}

fn refusal(o: &Output) -> String {
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr).trim().to_string();
    assert_eq!(err.lines().count(), 1, "{err}");
    err
}

#[test]
fn a_shard_of_another_grid_or_scenario_or_a_missing_shard_is_refused() {
    let (head_on, crossing) = (scenario("head-on.toml"), scenario("crossing-90.toml"));
    let (one, two) = (tmp("one"), tmp("two"));
    sweep(&head_on, GRID, &one, Some("1/2"));
    sweep(&head_on, GRID, &two, Some("2/2"));
    let other_grid = tmp("other-grid");
    sweep(&head_on, "params.r_conflict_in=1.2,1.6,0.5", &other_grid, Some("2/2"));
    let e = refusal(&merge(&tmp("m1"), &[&one, &other_grid]));
    assert!(e.contains("--vary differs") && e.contains("1.6"), "{e}");
    let other_scenario = tmp("other-scenario");
    sweep(&crossing, GRID, &other_scenario, Some("2/2"));
    let e = refusal(&merge(&tmp("m2"), &[&one, &other_scenario]));
    assert!(e.contains("scenario differs") && e.contains("crossing-90.toml"), "{e}");
    let e = refusal(&merge(&tmp("m3"), &[&two]));
    assert!(e.contains("shard 1/2 is missing"), "{e}");
    let e = refusal(&merge(&tmp("m4"), &[&one, &one]));
    assert!(e.contains("again"), "{e}");
    // A hand-edited manifest or a truncated row is refused with one line, not a panic.
    let edited = tmp("edited");
    copy_dir(&two, &edited);
    let manifest = edited.join("sweep.json");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let index_of_two = text.find("\"index\": 2").expect("the manifest names shard 2");
    std::fs::write(&manifest, format!("{}\"index\": 0{}", &text[..index_of_two], &text[index_of_two + 10..])).unwrap();
    let e = refusal(&merge(&tmp("m5"), &[&one, &edited]));
    assert!(e.contains("sweep.json") && e.contains("index: 0") && e.contains("expected 1 <= index <= count"), "{e}");
    let truncated = tmp("truncated");
    copy_dir(&two, &truncated);
    let csv_path = truncated.join("sweep.csv");
    let csv = std::fs::read_to_string(&csv_path).unwrap();
    let (head, last) = csv.trim_end().rsplit_once('\n').unwrap();
    let cut = last.rsplitn(4, ',').last().unwrap();
    std::fs::write(&csv_path, format!("{head}\n{cut}\n")).unwrap();
    let e = refusal(&merge(&tmp("m6"), &[&one, &truncated]));
    assert!(e.contains("sweep.csv") && e.contains("fields; expected"), "{e}");
    // And a shard that is not one is refused before anything flies.
    let o = world(&["sweep", &head_on, "--vary", GRID, "--shard", "3/2", "--out", &tmp("bad").display().to_string()]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--shard 3/2"));
}
