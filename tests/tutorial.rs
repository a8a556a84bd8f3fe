//! The tutorial `docs/new-vehicle.md` cannot go stale: its ```sh blocks are run in order in a
//! fresh folder with the built `hydronet` first on the `PATH`; each must succeed, and every
//! line of the ```text block that follows a command block must appear in what the commands
//! printed (stdout and stderr). On a line with a run time (` in 0.20 s`, `x real time`, the
//! thread count) only the text before the timing, and after `real time), `, is compared.

mod common;
use std::path::Path;
use std::process::Command;

/// The fenced blocks of a markdown text: (info string, body), in order, with whether only
/// blank text separates a block from the one before it.
fn blocks(md: &str) -> Vec<(String, String, bool)> {
    let mut out = Vec::new();
    let mut lines = md.lines();
    let mut gap_blank = true;
    while let Some(line) = lines.next() {
        if let Some(info) = line.strip_prefix("```") {
            let mut body = String::new();
            for l in lines.by_ref() {
                if l.starts_with("```") {
                    break;
                }
                body.push_str(l);
                body.push('\n');
            }
            out.push((info.trim().to_string(), body, gap_blank));
            gap_blank = true;
        } else if !line.trim().is_empty() {
            gap_blank = false;
        }
    }
    out
}

/// The parts of an expected output line that do not depend on the machine's speed.
fn stable_parts(line: &str) -> Vec<String> {
    let b = line.as_bytes();
    let cut = (0..b.len().saturating_sub(4))
        .find(|&i| &line[i..i + 4] == " in " && b.get(i + 4).is_some_and(|c| c.is_ascii_digit()));
    match cut {
        None => vec![line.trim().to_string()],
        Some(i) => {
            let mut v = vec![line[..i].trim().to_string()];
            if let Some(j) = line.find("real time), ") {
                v.push(line[j + "real time), ".len()..].trim().to_string());
            }
            v
        }
    }
}

fn run_block(dir: &Path, script: &str) -> String {
    let bin = Path::new(env!("CARGO_BIN_EXE_hydronet"));
    let path = format!("{}:{}", bin.parent().unwrap().display(), std::env::var("PATH").unwrap_or_default());
    let o = Command::new("sh").arg("-ec").arg(script).current_dir(dir).env("PATH", path).output().expect("sh runs");
    let text = format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    assert!(o.status.success(), "the tutorial's command block failed:\n{script}\n--- output ---\n{text}");
    text
}

#[test]
fn the_tutorial_runs_and_its_outputs_hold() {
    let start = std::time::Instant::now();
    let md = std::fs::read_to_string(common::root().join("docs/new-vehicle.md")).unwrap();
    let bl = blocks(&md);
    // the walk the issue asks for: every step is on the page
    let sh: String = bl.iter().filter(|b| b.0 == "sh").map(|b| b.1.as_str()).collect();
    for step in [
        "hydronet new vehicle",
        "hydronet validate",
        "hydronet explain",
        "--road ramp.yaml",
        "--road iso_c.yaml",
        "hydronet sweep",
        "hydronet new circuit",
        "sed -i.bak",
    ] {
        assert!(sh.contains(step), "the tutorial lost its step `{step}`");
    }
    let dir = common::temp_dir("tutorial");
    let mut last: Option<String> = None;
    let (mut commands, mut checked) = (0, 0);
    for (info, body, adjacent) in &bl {
        match info.as_str() {
            "sh" => {
                last = Some(run_block(&dir, body));
                commands += 1;
            }
            "text" if *adjacent && last.is_some() => {
                let out = last.take().unwrap();
                for line in body.lines().filter(|l| !l.trim().is_empty()) {
                    for part in stable_parts(line) {
                        assert!(out.contains(&part), "the tutorial shows\n  {line}\nbut the command printed\n{out}");
                        checked += 1;
                    }
                }
            }
            _ => last = None,
        }
    }
    println!(
        "tutorial: {commands} command blocks, {checked} quoted output lines checked in {:.1} s",
        start.elapsed().as_secs_f64()
    );
    assert!(commands >= 9 && checked >= 60, "{commands} blocks, {checked} lines");
    // what the commands made
    for f in [
        "my_van.yaml",
        "my_van/front_axle.yaml",
        "ramp.csv",
        "ramp.svg",
        "iso_c.csv",
        "sweep/sweep.md",
        "my_corner.csv",
    ] {
        assert!(dir.join(f).exists(), "the tutorial should have made {f}");
    }
}

#[test]
fn stable_parts_cut_timings() {
    assert_eq!(
        stable_parts("van over r: 4.00 s simulated in 0.20 s (20.3x real time), 4000 steps; wrote r.csv"),
        vec!["van over r: 4.00 s simulated", "4000 steps; wrote r.csv"]
    );
    assert_eq!(stable_parts("2 runs of v over r in 0.4 s on 2 threads"), vec!["2 runs of v over r"]);
    assert_eq!(stable_parts("  - strut: 100.0 bar in `accumulator`"), vec!["- strut: 100.0 bar in `accumulator`"]);
}
