//! `uavca-world bench --quick` as CI runs it: every figure measured, every
//! check held (its regression thresholds are loose, and it states no goal: the figures are for BENCHMARKS.md,
//! not for timing assertions here). Its own test binary, so no other process
//! test loads the machine beside it. Loopback only; the bench's processes are
//! its children and die with it (the guard kills it on a panic or timeout).

use std::process::Command;
use std::time::Duration;
use uavca_tests::*;

#[test]
fn the_quick_bench_measures_every_figure_and_holds_its_thresholds() {
    let out = tmp("bench-quick").join("BENCHMARKS.md");
    std::fs::create_dir_all(out.parent().unwrap()).unwrap();
    std::fs::write(&out, "# Benchmarks\n\nkept above\n").unwrap();
    let mut bench = Proc::start(Command::new(bin("uavca-world")).args(["bench", "--quick", "--out"]).arg(&out));
    let (status, log) = bench.wait_exit(Duration::from_secs(300));
    let section = std::fs::read_to_string(&out).unwrap_or_default();
    eprintln!("{section}");
    assert!(status.success(), "{log}");
    assert!(section.starts_with("# Benchmarks\n\nkept above\n\n<!-- begin"), "the rest of the file is kept");
    for needle in [
        "### Lockstep against the raw-Zenoh floor",
        "### Realtime",
        "### Live view",
        "### Simulator",
        "### Writing the run folder",
    ] {
        assert!(section.contains(needle), "{needle} missing");
    }
    // One lockstep row per size and link delay, each with a positive floor and
    // tight floor, over TCP and (the last two columns) over the private unix socket.
    let rows: Vec<&str> =
        section.lines().filter(|l| l.contains("| zero delay |") || l.contains("| one-tick delay |")).collect();
    assert_eq!(rows.len(), 6, "{section}");
    for row in rows {
        let column = |k: usize| -> f64 { row.split('|').nth(k).unwrap().trim().parse().unwrap() };
        assert!(column(7) > 0.0 && column(9) > 0.0 && column(13) > 0.0, "{row}");
        let ratio = column(13) / column(9);
        assert!((ratio - column(14)).abs() <= 0.006 * ratio.max(1.0), "socket / TCP tight floors: {row}");
    }
    // The quick bench flies smaller sizes than the goals are set at: it states none.
    assert!(!section.contains("Goal, "), "{section}");
    assert_eq!(section.matches("- holds: ").count(), 6, "{section}");
    // The live view's row: three positive rates, an unchanged trajectory, and
    // the stalled viewer's messages counted from its runs' summaries.
    let live = section.lines().find(|l| l.contains("| byte-identical |")).expect("the live view's row");
    let column = |k: usize| -> f64 { live.split('|').nth(k).unwrap().trim().parse().unwrap() };
    assert!(column(3) > 0.0 && column(4) > 0.0 && column(5) > 0.0, "{live}");
    let missed: Vec<u64> = live.split('|').nth(9).unwrap().split('/').map(|n| n.trim().parse().unwrap()).collect();
    assert!(missed[1] > 0 && missed[0] <= missed[1], "dropped / queued for the stalled viewer: {live}");
    assert!(!section.contains("FAILS"), "{section}");
}
