//! Plots of a run: the vehicles' tracks (the paper's Fig. 5/7), the shortest
//! distance `d_tsd` over time (Fig. 6/8) and the safety value `eta_sf` over
//! time, each written as PNG and SVG; plus a generic line chart with error bars
//! for sweeps.
//!
//! Text is set in DejaVu Sans, shipped in `assets/` and registered with
//! plotters from bytes, so no system font is looked up.

mod chart;
mod error;
mod figure;
mod fleet;
mod font;
mod run;
mod segments;

pub use chart::{line_chart, Series};
pub use error::PlotError;
pub use run::plot_run;
