//! `uavca-world sweep-merge`: joins the shard folders of one sweep
//! (`sweep --shard I/N`) into one `sweep.csv` and plot, as the unsharded
//! sweep writes them; shards of another scenario or grid are refused.

use crate::lab::sweep::grid::{plot, value_of, Headline, Vary, HEADLINE};
use crate::lab::sweep::manifest::{check_shards, Manifest};
use anyhow::{bail, Context, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The records of a CSV text: fields split on commas outside quotes, `""` an escaped quote.
fn records(text: &str) -> Vec<Vec<String>> {
    let (mut rows, mut row, mut field) = (Vec::new(), Vec::new(), String::new());
    let (mut quoted, mut chars) = (false, text.chars().peekable());
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => row.push(std::mem::take(&mut field)),
            '\n' if !quoted => {
                row.push(std::mem::take(&mut field));
                rows.push(std::mem::take(&mut row));
            }
            c => field.push(c),
        }
    }
    rows
}

/// One shard's `sweep.csv`: its header and its rows (as written) by cell index.
fn shard_rows(dir: &Path) -> Result<(String, BTreeMap<usize, String>)> {
    let path = dir.join("sweep.csv");
    let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let (header, body) = text.split_once('\n').with_context(|| format!("{}: no header line", path.display()))?;
    let columns = records(&format!("{header}\n")).first().map_or(0, Vec::len);
    let mut rows = BTreeMap::new();
    // Rows start with their unquoted index; a quoted field may hold a newline, so split on records.
    let mut rest = body;
    for record in records(body) {
        let index: usize = record[0]
            .parse()
            .with_context(|| format!("{}: row index {:?} is not a number", path.display(), record[0]))?;
        if record.len() != columns {
            bail!("{}: row {index} has {} fields; expected {columns}, as the header", path.display(), record.len());
        }
        let len = record_len(rest);
        rows.insert(index, rest[..len].to_string());
        rest = &rest[len..];
    }
    Ok((header.to_string(), rows))
}

/// The length in bytes of the first record of `text`, its newline included.
fn record_len(text: &str) -> usize {
    let mut quoted = false;
    for (i, c) in text.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '\n' if !quoted => return i + 1,
            _ => {}
        }
    }
    text.len()
}

/// Merges the shard folders into `out`; returns the path of the merged `sweep.csv`.
pub fn merge(out: &Path, shards: &[PathBuf]) -> Result<PathBuf> {
    let manifests: Vec<(PathBuf, Manifest)> =
        shards.iter().map(|d| Ok((d.clone(), Manifest::read(d)?))).collect::<Result<_>>()?;
    let first = check_shards(&manifests)?.clone();
    let (mut header, mut rows) = (None::<String>, BTreeMap::new());
    for dir in shards {
        let (h, r) = shard_rows(dir)?;
        if header.as_ref().is_some_and(|first| *first != h) {
            bail!("{}: sweep.csv has another header than the first shard's", dir.display());
        }
        header = Some(h);
        rows.extend(r);
    }
    if let Some(missing) = (0..first.cells).find(|i| !rows.contains_key(i)) {
        bail!("sweep-merge: no shard holds the row of cell {missing} (of {}): did a shard stop early?", first.cells);
    }
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let mut csv = header.unwrap_or_default() + "\n";
    csv.extend(rows.values().map(String::as_str));
    let path = out.join("sweep.csv");
    std::fs::write(&path, &csv).with_context(|| format!("writing {}", path.display()))?;
    Manifest { shard: None, ..first.clone() }.write(out)?;
    let vary: Vec<Vary> =
        first.vary.iter().map(|(key, values)| Vary { key: key.clone(), values: values.clone() }).collect();
    plot(out, Path::new(&first.scenario), &vary, &first.metric, &ok_cells(&csv, vary.len()))?;
    Ok(path)
}

/// The varied values and headline numbers of every row whose status is `ok`.
fn ok_cells(csv: &str, varied: usize) -> Vec<(Vec<String>, Headline)> {
    // Columns: index, the varied values, seed, status, error, the headline numbers.
    records(csv)
        .into_iter()
        .skip(1)
        .filter(|r| r.get(varied + 2).is_some_and(|s| s == "ok"))
        .map(|r| {
            let headline = HEADLINE.iter().zip(&r[varied + 4..]).map(|(k, v)| (k.to_string(), value_of(v)));
            (r[1..=varied].to_vec(), headline.collect())
        })
        .collect()
}
