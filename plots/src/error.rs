//! Why a plot was not written.

use std::path::PathBuf;

/// Why a plot was not written. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("{}: cannot create the directory: {source}", path.display())]
    CreateDir { path: PathBuf, source: std::io::Error },
    #[error("{}: cannot draw the plot: {message}", path.display())]
    Draw { path: PathBuf, message: String },
    #[error("{}: the shipped font was refused by the font renderer", path.display())]
    Font { path: PathBuf },
}
