//! The plots of real runs of the reference simulator, checked as files.

use std::path::{Path, PathBuf};
use uavca_common::engine::flight::Flight;
use uavca_common::record::metrics::Sample;
use uavca_common::record::rows::TrajectoryRow;
use uavca_common::Scenario;
use uavca_plots::{line_chart, plot_run, PlotError, Series};

fn run(name: &str) -> (Scenario, Vec<TrajectoryRow>, Vec<Sample>) {
    let path = format!("{}/../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    let (s, _) = Scenario::parse(&text, &[]).unwrap();
    let core = Flight::new(&s).in_process().unwrap();
    (s, core.rows().to_vec(), core.samples().to_vec())
}

/// A fresh directory of this process, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("uavca-plots-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Checks the PNG signature, the size, and the IHDR width and height; returns the bytes.
fn check_png(path: &Path, size: (u32, u32)) -> Vec<u8> {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
    assert!(bytes.len() > 10_000, "{}: only {} bytes", path.display(), bytes.len());
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), size, "{}", path.display());
    bytes
}

fn check_svg(path: &Path, must_contain: &[&str]) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let t = text.trim();
    assert!(t.starts_with("<svg") || t.starts_with("<?xml"), "{}: starts {:?}", path.display(), &t[..20]);
    assert!(t.ends_with("</svg>"), "{}", path.display());
    for s in must_contain {
        assert!(text.contains(s), "{} lacks {s:?}", path.display());
    }
    text
}

/// How many pixels have exactly this colour.
fn count_color(png: &[u8], rgb: [u8; 3]) -> usize {
    let mut decoder = png::Decoder::new(png);
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    buf[..info.buffer_size()].chunks(channels).filter(|p| p[..3] == rgb).count()
}

const BLUE: [u8; 3] = [31, 119, 180]; // first vehicle
const ORANGE: [u8; 3] = [255, 127, 14]; // second
const GREEN: [u8; 3] = [44, 160, 44]; // third

#[test]
fn paper_5_1_writes_three_plots_with_intruders_and_obstacles() {
    let (s, rows, samples) = run("paper-5.1");
    assert!(!s.intruders.is_empty() && !s.obstacles.is_empty());
    let dir = TempDir::new("5.1");
    let written = plot_run(&dir.0, &s, &rows, &samples, 1, "paper").unwrap();
    let names: Vec<String> = written.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
    assert_eq!(
        names,
        ["trajectories.png", "trajectories.svg", "distance.png", "distance.svg", "safety.png", "safety.svg"]
    );
    for p in &written {
        assert!(p.starts_with(&dir.0));
        match p.extension().unwrap().to_str().unwrap() {
            "png" => {
                check_png(p, (1200, 900));
            }
            _ => {
                check_svg(p, &["paper-5.1", "policy paper"]);
            }
        }
    }
    let traj = check_svg(
        &dir.0.join("trajectories.svg"),
        &["UAV 0", "intruder 1000", "intruder 1001", "obstacle", "R_s", "x [m]", "y [m]", "trajectories"],
    );
    assert!(traj.contains("<circle") || traj.contains("<path") || traj.contains("<polyline"));
    check_svg(&dir.0.join("distance.svg"), &["R_s", "wingspan", "t [s]", "shortest distance d_tsd [m]", "UAV 0"]);
    check_svg(&dir.0.join("safety.svg"), &["safety value η_sf [s]", "t [s]", "intruder 1001"]);
    // The tracks are drawn in their vehicles' colours: UAV 0 and both intruders.
    let png = std::fs::read(dir.0.join("trajectories.png")).unwrap();
    for c in [BLUE, ORANGE, GREEN] {
        assert!(count_color(&png, c) > 500, "{c:?}: {}", count_color(&png, c));
    }
    // The distance plot carries the three vehicles' curves too.
    let png = std::fs::read(dir.0.join("distance.png")).unwrap();
    for c in [BLUE, ORANGE, GREEN] {
        assert!(count_color(&png, c) > 300, "{c:?}: {}", count_color(&png, c));
    }
}

#[test]
fn paper_5_2_writes_three_plots_and_overwrites() {
    let (s, rows, samples) = run("paper-5.2");
    let dir = TempDir::new("5.2");
    let nested = dir.0.join("run").join("plots");
    let first = plot_run(&nested, &s, &rows, &samples, 1, "paper").unwrap();
    let second = plot_run(&nested, &s, &rows, &samples, 1, "paper").unwrap();
    assert_eq!(first, second);
    for p in &second {
        if p.extension().unwrap() == "png" {
            check_png(p, (1200, 900));
        } else {
            check_svg(p, &["paper-5.2", "UAV 1", "UAV 2"]);
        }
    }
}

#[test]
fn empty_records_still_plot() {
    let (s, _, _) = run("paper-5.2");
    let dir = TempDir::new("empty");
    let written = plot_run(&dir.0, &s, &[], &[], 1, "none").unwrap();
    assert_eq!(written.len(), 6);
    for p in written.iter().filter(|p| p.extension().unwrap() == "svg") {
        check_svg(p, &["paper-5.2 · policy none"]);
    }
}

#[test]
fn line_chart_writes_png_and_svg_with_error_bars() {
    let dir = TempDir::new("chart");
    let series = vec![
        Series {
            label: "paper".into(),
            points: (0..6).map(|k| (k as f64 * 0.1, 1.0 - k as f64 * 0.1, Some(0.05 + 0.01 * k as f64))).collect(),
        },
        Series { label: "none".into(), points: (0..6).map(|k| (k as f64 * 0.1, 0.3, None)).collect() },
    ];
    let stem = dir.0.join("sweeps").join("min_sep_vs_delay_r0.5");
    let written = line_chart(&stem, "min separation vs delay", "delay [s]", "min separation [m]", &series).unwrap();
    assert_eq!(
        written,
        vec![dir.0.join("sweeps/min_sep_vs_delay_r0.5.png"), dir.0.join("sweeps/min_sep_vs_delay_r0.5.svg")]
    );
    let png = check_png(&written[0], (1200, 900));
    assert!(count_color(&png, BLUE) > 200 && count_color(&png, ORANGE) > 200);
    let svg = check_svg(&written[1], &["min separation vs delay", "delay [s]", "min separation [m]", "paper", "none"]);
    // Six error bars, each a vertical line with two caps, in the first series' colour.
    let blue = "#1F77B4";
    assert!(svg.to_uppercase().matches(blue).count() >= 6 * 3, "{}", svg.to_uppercase().matches(blue).count());
    // The same chart without error bars has fewer strokes in that colour.
    let plain =
        vec![Series { label: "paper".into(), points: series[0].points.iter().map(|p| (p.0, p.1, None)).collect() }];
    let written = line_chart(&dir.0.join("plain"), "t", "x", "y", &plain).unwrap();
    let plain_svg = std::fs::read_to_string(&written[1]).unwrap();
    assert!(plain_svg.to_uppercase().matches(blue).count() + 18 <= svg.to_uppercase().matches(blue).count());
}

#[test]
fn errors_name_the_file() {
    let dir = TempDir::new("errors");
    let file = dir.0.join("not-a-dir");
    std::fs::write(&file, b"x").unwrap();
    let stem = file.join("chart");
    let e = line_chart(&stem, "t", "x", "y", &[]).unwrap_err();
    assert!(matches!(e, PlotError::CreateDir { .. }));
    assert!(e.to_string().contains("not-a-dir"), "{e}");
    let (s, rows, samples) = run("paper-5.2");
    let e = plot_run(&file, &s, &rows, &samples, 1, "paper").unwrap_err();
    assert!(e.to_string().contains("not-a-dir"), "{e}");
}
