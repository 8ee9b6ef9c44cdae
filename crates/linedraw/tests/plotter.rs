//! `linedraw render MODEL -o plot.svg --plotter` read back: what a pen plotter gets is what the
//! printed report says. The file has no background and no opacity, and as many paths as the
//! report's `after` row has strokes; where `vpype` is on PATH, `vpype read FILE stat` agrees.
//!
//! Skips (passing, with a message) without the bunny unless `LINEDRAW_REQUIRE_MODELS=1`, and
//! skips the vpype check without `vpype` unless `LINEDRAW_REQUIRE_VPYPE=1`.

use std::path::Path;
use std::process::Command;

mod common;
use common::{linedraw, tmpdir};

fn model(name: &str) -> Option<String> {
    linedraw_models::model_path(name).map(|p| p.to_string_lossy().into_owned())
}

/// Writes the bunny's plotter SVG and returns its path and the stroke count of the report's
/// `after` row.
fn plot_bunny(name: &str) -> Option<(std::path::PathBuf, usize)> {
    let bunny = model("stanford-bunny.ply")?;
    let d = tmpdir(name);
    let svg = d.join("plot.svg");
    let o = linedraw(&["render", &bunny, "-o", svg.to_str().unwrap(), "--plotter"]);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(o.status.success(), "{err}");
    let after = err
        .lines()
        .find(|l| l.starts_with("after"))
        .unwrap_or_else(|| panic!("no report in {err}"));
    let strokes: usize = after
        .split_whitespace()
        .nth(1)
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("{after}"));
    Some((svg, strokes))
}

#[test]
fn plotter_svg_of_the_bunny_matches_its_report() {
    let Some((svg, strokes)) = plot_bunny("plot") else {
        return;
    };
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(!text.contains("<rect"), "a background rectangle");
    assert!(!text.contains("opacity"), "an opacity attribute");
    let paths = text.matches("<path").count();
    assert!(strokes > 100, "{strokes} strokes");
    assert_eq!(paths, strokes, "paths in the file vs strokes in the report");
    // One pen-down per path: a single M in each.
    for d in text.split(" d=\"").skip(1) {
        let d = d.split('"').next().unwrap();
        assert_eq!(d.matches('M').count(), 1, "{d}");
    }
}

/// The `vpype` executable, or `None` (with a message) when it is not on PATH; a failure when
/// `LINEDRAW_REQUIRE_VPYPE=1`.
fn vpype() -> Option<std::path::PathBuf> {
    let found = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join("vpype"))
            .find(|p| p.is_file())
    });
    if found.is_none() {
        let msg = "vpype is not on PATH (pip install vpype)";
        if std::env::var("LINEDRAW_REQUIRE_VPYPE").as_deref() == Ok("1") {
            panic!("{msg}, and LINEDRAW_REQUIRE_VPYPE=1");
        }
        eprintln!("skipping the vpype check: {msg}");
    }
    found
}

/// The number after `key` (`Path count`, `Layer count`) in each line of vpype's `stat` output
/// that has it, in order.
fn stat_values(stat: &str, key: &str) -> Vec<usize> {
    stat.lines()
        .filter_map(|l| l.trim().strip_prefix(key))
        .filter_map(|r| r.trim_start_matches(':').trim().parse().ok())
        .collect()
}

#[test]
fn vpype_reads_as_many_paths_as_the_report_says() {
    let Some(vpype) = vpype() else {
        return;
    };
    let Some((svg, strokes)) = plot_bunny("vpype") else {
        return;
    };
    let o = Command::new(&vpype)
        .args(["read", svg.to_str().unwrap(), "stat"])
        .output()
        .expect("run vpype");
    let stat = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "vpype failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    eprintln!("{stat}");
    let totals = stat
        .split("Totals")
        .nth(1)
        .unwrap_or_else(|| panic!("{stat}"));
    assert_eq!(
        stat_values(totals, "Path count"),
        vec![strokes],
        "vpype's path count vs the report's strokes\n{stat}"
    );
    // One vpype layer per non-empty pen layer of the file.
    let text = std::fs::read_to_string(&svg).unwrap();
    let layers = text
        .split("<g ")
        .skip(1)
        .filter(|g| g.split("</g>").next().unwrap().contains("<path"))
        .count();
    assert_eq!(stat_values(totals, "Layer count"), vec![layers], "{stat}");
    assert!(Path::new(&svg).exists());
}
