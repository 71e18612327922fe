//! Plots of a run: the vehicles' tracks (the paper's Fig. 5/7), the shortest
//! distance `d_tsd` over time (Fig. 6/8) and the safety value `eta_sf` over
//! time, each written as PNG and SVG; plus a generic line chart with error bars
//! for sweeps.
//!
//! Text is set in DejaVu Sans, shipped in `assets/` and registered with
//! plotters from bytes, so no system font is looked up.

mod chart;
mod figure;
mod fleet;
mod run;

pub use chart::{line_chart, Series};
pub use run::plot_run;

use std::path::PathBuf;
use std::sync::OnceLock;

/// DejaVu Sans (Bitstream Vera license, see `assets/LICENSE-DejaVu.txt`).
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");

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

/// Registers the shipped font as "sans-serif", once per process.
fn register_font() -> bool {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    *REGISTERED
        .get_or_init(|| plotters::style::register_font("sans-serif", plotters::style::FontStyle::Normal, FONT).is_ok())
}
