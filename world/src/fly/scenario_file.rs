//! Loading a scenario file with `--set` overrides: refused before anything starts.

use anyhow::{bail, Context, Result};
use std::io::Read;
use std::path::Path;
use uavca_common::model::scenario::Override;
use uavca_common::Scenario;

/// Reads, overrides and validates a scenario; prints the Theorem 1 premise warnings.
/// The scenario is in canonical form: the world and every agent run exactly what `scenario.toml` says.
pub fn load(path: &Path, overrides: &[Override]) -> Result<Scenario> {
    from_text(path, &read(path)?, overrides)
}

/// The largest scenario file read [bytes]: far beyond any fleet a run may fly
/// (a vehicle takes under 100 bytes), and a bound on what a wrong path costs.
pub const MAX_SCENARIO_BYTES: u64 = 16 << 20;

/// The text of a scenario file: a regular file (not a device, a FIFO or a
/// folder) of at most [`MAX_SCENARIO_BYTES`].
pub fn read(path: &Path) -> Result<String> {
    let what = || format!("reading scenario file {}", path.display());
    let meta = std::fs::metadata(path).with_context(what)?;
    if !meta.is_file() {
        bail!("scenario file {}: {}, not a regular file; give a .toml file", path.display(), kind_of(&meta));
    }
    if meta.len() > MAX_SCENARIO_BYTES {
        bail!("scenario file {}: {} bytes, expected at most {MAX_SCENARIO_BYTES}", path.display(), meta.len());
    }
    let mut text = String::new();
    // `take`: a file that grows after the check is still read only up to the bound.
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_SCENARIO_BYTES + 1).read_to_string(&mut text))
        .with_context(what)?;
    if text.len() as u64 > MAX_SCENARIO_BYTES {
        bail!("scenario file {}: grew past {MAX_SCENARIO_BYTES} bytes while read", path.display());
    }
    Ok(text)
}

/// [`load`] for the already read `text` of the file at `path`.
pub fn from_text(path: &Path, text: &str, overrides: &[Override]) -> Result<Scenario> {
    let loaded =
        Scenario::load(text, overrides).with_context(|| format!("scenario file {} is not valid", path.display()))?;
    for w in loaded.warnings {
        tracing::warn!("{}: {w}", path.display());
        eprintln!("warning: {w}");
    }
    Ok(loaded.scenario)
}

/// What a file that is not a regular file is, in words.
fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_dir() {
        "a folder"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a file"
    }
}
