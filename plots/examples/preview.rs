//! Renders the plots of the given scenarios (default: paper-5.1 and paper-5.2)
//! into `<out>/<scenario name>/`, plus a demo sweep chart into `<out>/sweep-demo.*`.
//!
//! `cargo run -p uavca-plots --example preview -- [OUT] [SCENARIO.toml ...]`

use std::path::PathBuf;
use uavca_common::engine::flight::Flight;
use uavca_common::Scenario;
use uavca_plots::{line_chart, plot_run, Series};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = PathBuf::from(args.next().unwrap_or_else(|| "/tmp/plots-preview".into()));
    let mut files: Vec<String> = args.collect();
    if files.is_empty() {
        let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenarios");
        files = vec![format!("{root}/paper-5.1.toml"), format!("{root}/paper-5.2.toml")];
    }
    for f in &files {
        let (s, _) = Scenario::parse(&std::fs::read_to_string(f)?, &[])?;
        let core = Flight::new(&s).in_process()?;
        let policy = s.params.policy.as_str();
        for p in plot_run(&out.join(&s.name), &s, core.rows(), core.samples(), 1, policy)? {
            println!("{}", p.display());
        }
    }
    let series = vec![
        Series {
            label: "paper".into(),
            points: (0..8).map(|k| (k as f64 * 0.05, 0.9 - 0.08 * k as f64, Some(0.04 + 0.01 * k as f64))).collect(),
        },
        Series { label: "none".into(), points: (0..8).map(|k| (k as f64 * 0.05, 0.1, Some(0.02))).collect() },
    ];
    for p in line_chart(
        &out.join("sweep-demo"),
        "demo · min separation vs delay",
        "delay [s]",
        "min separation [m]",
        &series,
    )? {
        println!("{}", p.display());
    }
    Ok(())
}
