//! `sweep.json`: what a sweep (or one shard of it) was asked to fly, so that
//! `sweep-merge` joins only shards of one sweep and says in one line what differs.

use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;
use uavca_common::score::summary::Engine;

/// One slice of a sweep's grid: the cells whose index is `index - 1` modulo `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// 1-based.
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// Does this shard fly cell `cell`? Interleaved, so every shard gets a
    /// share of each part of the grid (of the slow and of the fast cells).
    pub fn has(&self, cell: usize) -> bool {
        cell as u64 % self.count == self.index - 1
    }

    /// One of N, 1-based: what `--shard` accepts and a manifest must hold.
    fn is_valid(&self) -> bool {
        self.index >= 1 && self.index <= self.count
    }
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let bad = || format!("--shard {s}: expected I/N with 1 <= I <= N, e.g. 2/8");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (u64, u64) = (i.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        let shard = Shard { index, count };
        shard.is_valid().then_some(shard).ok_or_else(bad)
    }
}

/// Everything that decides a sweep's rows. Two shards belong together when
/// all of it but `shard` is equal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The scenario file as given, and a hash of its text: shards must agree
    /// on its file name and its content, not on the folder it was read from.
    pub scenario: String,
    pub scenario_hash: String,
    pub overrides: Vec<String>,
    /// `(key, values)` of each `--vary`, in order.
    pub vary: Vec<(String, Vec<String>)>,
    pub seeds: u64,
    pub start_jitter: f64,
    pub engine: Engine,
    pub metric: String,
    /// Cells of the whole grid.
    pub cells: usize,
    pub shard: Option<Shard>,
}

pub const FILE: &str = "sweep.json";

/// FNV-1a, 64 bits: a fixed, portable fingerprint of the scenario text.
pub fn text_hash(text: &str) -> String {
    let h = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3));
    format!("{h:016x}")
}

impl Manifest {
    pub fn write(&self, dir: &Path) -> Result<()> {
        let path = dir.join(FILE);
        let text = serde_json::to_string_pretty(self).expect("a manifest always serializes");
        std::fs::write(&path, text + "\n").with_context(|| format!("writing {}", path.display()))
    }

    pub fn read(dir: &Path) -> Result<Manifest> {
        let path = dir.join(FILE);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {} (is {} a sweep folder?)", path.display(), dir.display()))?;
        let m: Manifest = serde_json::from_str(&text).with_context(|| format!("reading {}", path.display()))?;
        // Serde does not run `--shard`'s check: a hand-edited file must not index out of the grid.
        if let Some(s) = m.shard.filter(|s| !s.is_valid()) {
            bail!(
                "{}: shard {{ index: {}, count: {} }}: expected 1 <= index <= count",
                path.display(),
                s.index,
                s.count
            );
        }
        Ok(m)
    }

    /// The first thing (other than the shard) in which `other` differs from this sweep, as `what (ours vs theirs)`.
    pub fn difference(&self, other: &Manifest) -> Option<String> {
        let show = |v: &dyn std::fmt::Debug| format!("{v:?}");
        // By file name: the same file may sit in another folder on another host.
        let name = |p: &str| Path::new(p).file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        let fields: [(&str, String, String); 9] = [
            ("scenario", name(&self.scenario), name(&other.scenario)),
            ("scenario text (hash)", self.scenario_hash.clone(), other.scenario_hash.clone()),
            ("--set", show(&self.overrides), show(&other.overrides)),
            ("--vary", show(&self.vary), show(&other.vary)),
            ("--seeds", self.seeds.to_string(), other.seeds.to_string()),
            ("--start-jitter", show(&self.start_jitter), show(&other.start_jitter)),
            ("--engine", self.engine.to_string(), other.engine.to_string()),
            ("--metric", self.metric.clone(), other.metric.clone()),
            ("shard count", show(&self.shard.map(|s| s.count)), show(&other.shard.map(|s| s.count))),
        ];
        fields.into_iter().find(|(_, a, b)| a != b).map(|(what, a, b)| format!("{what} differs ({a} vs {b})"))
    }
}

/// Checks that `shards` (folder, manifest) are exactly shards 1..=N of one sweep; returns the first manifest.
pub fn check_shards(shards: &[(std::path::PathBuf, Manifest)]) -> Result<&Manifest> {
    let Some((first_dir, first)) = shards.first() else { bail!("sweep-merge: expected at least one shard folder") };
    let Some(shard) = first.shard else {
        bail!("{}: not a shard (a whole sweep, made without --shard)", first_dir.display())
    };
    // By index, not a slot per shard: the count comes from a file.
    let mut seen = std::collections::BTreeMap::new();
    for (dir, m) in shards {
        if let Some(d) = first.difference(m) {
            bail!("{}: not a shard of the sweep in {}: {d}", dir.display(), first_dir.display());
        }
        let Some(s) = m.shard.filter(Shard::is_valid) else {
            bail!("{}: not a shard 1..={} of the sweep in {}", dir.display(), shard.count, first_dir.display())
        };
        if let Some(other) = seen.insert(s.index, dir) {
            bail!("{}: shard {}/{} again (also {})", dir.display(), s.index, s.count, other.display());
        }
    }
    // At most `shards.len()` are seen, so the first gap is found within that many steps.
    if let Some(missing) = (1..=shard.count).find(|i| !seen.contains_key(i)) {
        bail!("sweep-merge: shard {missing}/{} is missing", shard.count);
    }
    Ok(first)
}
