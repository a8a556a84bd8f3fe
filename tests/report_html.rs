//! The HTML reports (`--report OUT.html`, issue 19) of `simulate`, `sweep` and `diagnose`:
//! one self-contained file each, loaded in a real headless browser.
//!
//! Each report carries what it holds (`data-expect`) and a script that, once a browser has laid
//! the page out, counts the figures that drew (an SVG with a non-empty bounding box and drawn
//! elements) and the tables with rows, and writes `figures=F/F tables=T/T errors=0` into
//! `data-rendered` (src/html/mod.rs). The tests run Debian's Chromium (`/usr/bin/chromium`, or
//! `HYDRONET_CHROMIUM`) with `--dump-dom` and read that line. Without a browser they check the
//! file only and say so, unless `HYDRONET_REQUIRE_CHROMIUM=1` (set by `.ci/run`, which installs
//! the package), when its absence fails them. A page with a broken figure must read as broken:
//! the check is shown to fail on one.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

fn hydronet() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydronet"))
}

fn run(cmd: &mut Command) {
    let out = cmd.current_dir(common::root()).output().unwrap();
    assert!(
        out.status.success(),
        "{cmd:?} failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn chromium() -> Option<PathBuf> {
    let p = std::env::var_os("HYDRONET_CHROMIUM").map(PathBuf::from).unwrap_or_else(|| "/usr/bin/chromium".into());
    if p.is_file() {
        return Some(p);
    }
    assert!(
        std::env::var("HYDRONET_REQUIRE_CHROMIUM").as_deref() != Ok("1"),
        "HYDRONET_REQUIRE_CHROMIUM=1 but no browser at {} (apt-get install chromium)",
        p.display()
    );
    eprintln!("no Chromium at {}: the reports are checked as files only", p.display());
    None
}

/// What the page's self-check wrote after the browser laid it out (`None` without a browser).
fn rendered(page: &Path) -> Option<String> {
    let browser = chromium()?;
    let profile = common::temp_dir("chromium-profile");
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--virtual-time-budget=5000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--dump-dom")
        .arg(format!("file://{}", page.canonicalize().unwrap().display()))
        .output()
        .expect("start chromium");
    let _ = std::fs::remove_dir_all(&profile);
    let dom = String::from_utf8_lossy(&out.stdout).to_string();
    let key = "data-rendered=\"";
    let start = dom.find(key).unwrap_or_else(|| {
        panic!("the page's self-check did not run in the browser (no data-rendered):\n{}", &dom[..dom.len().min(2000)])
    }) + key.len();
    Some(dom[start..start + dom[start..].find('"').unwrap()].to_string())
}

/// The file's own checks, and the browser's: every declared figure and table rendered, no
/// script error. Returns the declared (figures, tables).
fn check_page(page: &Path, min_figures: usize) -> (usize, usize) {
    let html = std::fs::read_to_string(page).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"), "not a whole page");
    // self-contained: nothing is fetched (the SVG namespace is a name, not a fetch)
    for needle in ["<link", " src=", "@import", "url(http"] {
        assert!(!html.contains(needle), "the report refers outside itself: `{needle}`");
    }
    let key = "data-expect='{\"figures\":";
    let at = html.find(key).expect("data-expect") + key.len();
    let rest = &html[at..];
    let figures: usize = rest[..rest.find(',').unwrap()].parse().unwrap();
    let tables: usize = rest[rest.find("\"tables\":").unwrap() + 9..rest.find('}').unwrap()].parse().unwrap();
    assert!(figures >= min_figures, "{figures} figures, expected at least {min_figures}");
    assert_eq!(html.matches("<figure>").count(), figures);
    assert_eq!(html.matches("<table>").count(), tables);
    assert!(html.contains("FNV-1a 64") && html.contains(env!("CARGO_PKG_VERSION")), "inputs and version");
    if let Some(r) = rendered(page) {
        assert_eq!(r, format!("figures={figures}/{figures} tables={tables}/{tables} errors=0"), "{}", page.display());
    }
    (figures, tables)
}

#[test]
fn a_vehicle_run_reports_its_plot_with_the_bump_stops_and_both_sides() {
    let dir = common::temp_dir("report-vehicle");
    let page = dir.join("ramp.html");
    run(hydronet()
        .args(["simulate", "vehicles/ginaf_dakar_2008.yaml", "--road", "roads/ramp.yaml", "--duration", "1.5s"])
        .arg("-o")
        .arg(dir.join("ramp.csv"))
        .arg("--report")
        .arg(&page));
    check_page(&page, 1);
    let html = std::fs::read_to_string(&page).unwrap();
    // the ramp's first compression nears the front's compression stop: drawn and named
    assert!(html.contains("compression bump stop"), "the bump stop is not marked");
    for name in
        ["FL.x_rate", "FR.x_rate", "RL.x_rate", "RR.x_rate", "125.0 bar", "113.0 bar", "vehicles/ginaf_dakar_2008.yaml"]
    {
        assert!(html.contains(name), "`{name}` missing from the report");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_diagnosis_reports_effects_channels_and_the_split() {
    let dir = common::temp_dir("report-diagnose");
    let page = dir.join("diagnosis.html");
    run(hydronet().args(["diagnose", "experiments/independent/strut_viscous_2k.yaml", "--report"]).arg(&page));
    let (figures, _) = check_page(&page, 1);
    let html = std::fs::read_to_string(&page).unwrap();
    assert!(html.contains("viscous_friction"), "the found effect is not in the report");
    assert!(html.contains("estimation part"), "the estimation/validation split is not marked");
    // one figure per compared channel: measured, baseline, final model
    assert_eq!(figures, html.matches("measured (grey), the baseline model (dashed)").count());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_sweep_reports_its_table_and_plots() {
    let dir = common::temp_dir("report-sweep");
    let page = dir.join("sweep.html");
    run(hydronet()
        .args([
            "sweep",
            "vehicles/ginaf_dakar_2008.yaml",
            "--road",
            "roads/ramp.yaml",
            "--param",
            "friction_force=0N,2kN",
        ])
        .args(["--duration", "1.5s", "-o"])
        .arg(dir.join("study"))
        .arg("--report")
        .arg(&page));
    let (figures, tables) = check_page(&page, 2);
    assert_eq!((figures, tables), (2, 2));
    let html = std::fs::read_to_string(&page).unwrap();
    let csv = std::fs::read_to_string(dir.join("study/sweep.csv")).unwrap();
    // every run of sweep.csv is a row of the report's table
    assert_eq!(html.matches("<tr>").count() - 1 - 4, csv.lines().count() - 1, "{html}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_self_check_reads_a_broken_figure_as_broken() {
    let dir = common::temp_dir("report-broken");
    let mut doc = hydronet::html::Document::new("a broken figure");
    doc.figure("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"100\" height=\"50\"></svg>", "an empty SVG");
    doc.table("t", &["a"], &[vec!["1".into()]]);
    let page = dir.join("broken.html");
    doc.write(&page, "test").unwrap();
    if let Some(r) = rendered(&page) {
        assert_eq!(r, "figures=0/1 tables=2/2 errors=0", "an empty figure must not count as drawn");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_circuit_run_reports_its_pressures_forces_and_displacements() {
    let dir = common::temp_dir("report-circuit");
    let page = dir.join("corner.html");
    run(hydronet()
        .args(["simulate", "networks/ginaf_front_corner.yaml", "--input", "event:60mm:0.1s:0.2s", "--duration", "0.5s"])
        .arg("-o")
        .arg(dir.join("corner.csv"))
        .arg("--report")
        .arg(&page));
    check_page(&page, 1);
    let html = std::fs::read_to_string(&page).unwrap();
    for name in
        ["accumulator.p", "cylinder force [kN]", "cylinder displacement [mm]", "networks/ginaf_front_corner.yaml"]
    {
        assert!(html.contains(name), "`{name}` missing from the report");
    }
    // every channel of the CSV has its row of ranges
    let csv = std::fs::read_to_string(dir.join("corner.csv")).unwrap();
    let channels = csv.lines().next().unwrap().split(',').count() - 1;
    assert!(html.contains(&format!("{channels} channels")), "{channels} channels");
    std::fs::remove_dir_all(&dir).ok();
}
