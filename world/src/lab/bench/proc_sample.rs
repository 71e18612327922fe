//! Resident memory and threads of this process's `uavca-agent` children,
//! sampled from `/proc` while a run flies (Linux; elsewhere, no samples).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// One child's figures at one moment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProcSample {
    pub rss_bytes: u64,
    /// The anonymous part of `rss_bytes`: the process's own memory. The rest
    /// is file pages (the binary's code), which every agent shares.
    pub private_bytes: u64,
    pub threads: u32,
}

/// What `/proc/<pid>/status` says of the process's memory and threads.
fn parse_status(status: &str) -> Option<ProcSample> {
    let field = |name: &str| {
        status.lines().find_map(|l| l.strip_prefix(name)).and_then(|v| v.split_whitespace().next()?.parse::<u64>().ok())
    };
    Some(ProcSample {
        rss_bytes: field("VmRSS:")? * 1024,
        private_bytes: field("RssAnon:")? * 1024,
        threads: u32::try_from(field("Threads:")?).ok()?,
    })
}

/// The parent pid and command name of `/proc/<pid>/stat` (the name may hold spaces, in parentheses).
fn parse_stat(stat: &str) -> Option<(u32, &str)> {
    let open = stat.find('(')?;
    let close = stat.rfind(')')?;
    let name = &stat[open + 1..close];
    let ppid = stat[close + 1..].split_whitespace().nth(1)?.parse().ok()?;
    Some((ppid, name))
}

/// Every live child of this process named `name`, sampled once.
pub fn children_named(name: &str) -> Vec<ProcSample> {
    let me = std::process::id();
    let Ok(entries) = std::fs::read_dir("/proc") else { return Vec::new() };
    entries
        .flatten()
        .filter(|e| e.file_name().to_str().is_some_and(|n| n.bytes().all(|b| b.is_ascii_digit())))
        .filter_map(|e| {
            let stat = std::fs::read_to_string(e.path().join("stat")).ok()?;
            let (ppid, comm) = parse_stat(&stat)?;
            if ppid != me || !name.starts_with(comm) {
                return None;
            }
            parse_status(&std::fs::read_to_string(e.path().join("status")).ok()?)
        })
        .collect()
}

/// Samples `name` children every `every` until `stop` is set; all samples.
pub fn sample_until(name: &str, every: Duration, stop: &AtomicBool) -> Vec<ProcSample> {
    let mut all = Vec::new();
    while !stop.load(Ordering::Relaxed) {
        all.extend(children_named(name));
        std::thread::sleep(every);
    }
    all
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_and_stat_are_read_as_the_kernel_writes_them() {
        let status =
            "Name:\tuavca-agent\nVmPeak:\t  20000 kB\nVmRSS:\t   12800 kB\nRssAnon:\t    1340 kB\nRssFile:\t   11460 kB\nThreads:\t7\n";
        let sample = ProcSample { rss_bytes: 12800 * 1024, private_bytes: 1340 * 1024, threads: 7 };
        assert_eq!(parse_status(status), Some(sample));
        assert_eq!(parse_status("Name:\tx\n"), None);
        // The kernel truncates names to 15 bytes; a name may hold ") ".
        assert_eq!(parse_stat("4242 (uavca-agent) S 17 4242 17 0"), Some((17, "uavca-agent")));
        assert_eq!(parse_stat("9 (a) b) R 3 9"), Some((3, "a) b")));
    }
}
