//! Recordings in and out, and `hydronet simulate` end to end: a measured-style recording
//! drives the four corners; the output parses back with every expected channel; bad files
//! fail with file:line; nothing half-written is left behind.

mod common;
use hydronet::recording::Recording;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_hydronet"))
}

fn box_path() -> String {
    common::root().join("networks/ginaf_suspension_box.yaml").display().to_string()
}

fn write_recording(dir: &std::path::Path) -> std::path::PathBuf {
    let mut s = String::from("time [s],FL.cylinder.x [mm],FR.cylinder.x [mm],RL.cylinder.x [mm],RR.cylinder.x [mm],FL.manifold.compression.current [mA],RL.accumulator.p [bar]\n");
    for i in 0..=500 {
        let t = i as f64 * 1e-3;
        let w = 2.0 * std::f64::consts::PI * 2.0 * t;
        s.push_str(&format!(
            "{t:.3},{:.4},{:.4},{:.4},0,400,113\n",
            30.0 * w.sin(),
            -20.0 * w.sin(),
            25.0 * (1.0 - w.cos())
        ));
    }
    common::write(dir, "rec.csv", &s)
}

#[test]
fn simulate_from_a_recording_writes_every_channel() {
    let d = common::temp_dir("simulate");
    let rec = write_recording(&d);
    let out = d.join("out.csv");
    let svg = d.join("out.svg");
    let o = bin()
        .args(["simulate", &box_path(), "--inputs"])
        .arg(&rec)
        .arg("-o")
        .arg(&out)
        .arg("--plot")
        .arg(&svg)
        .args(["--scale", "--static-rate", "0.2"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("RL.accumulator.p"), "unused channels are named: {stderr}");
    assert!(!stderr.contains("compression.current"), "the group current drives the valves: {stderr}");
    let r = Recording::read(&out).unwrap();
    assert_eq!(r.time.len(), 501);
    for n in [
        "FL.piston.p",
        "FL.rod.p",
        "FL.accumulator.p",
        "RR.accumulator.p",
        "RL.cylinder.F",
        "FR.cylinder.x",
        "FL.manifold.compression.dp",
        "RR.manifold.extension.q",
        "FL.manifold.compression.prv4.q",
        "RL.accumulator.V",
        "FL.cylinder.x_rate",
        "RL.accumulator.p_rate",
    ] {
        assert!(r.channel(n).is_some(), "missing {n}");
    }
    // displacement read back in SI, rate scaled as chapter 5 (static at 0.2)
    let x = &r.channel("FL.cylinder.x").unwrap().values;
    let rate = &r.channel("FL.cylinder.x_rate").unwrap().values;
    assert!((x[125] - 0.03).abs() < 1e-6, "{}", x[125]);
    assert!((rate[125] - (0.2 + 0.03 / 0.25)).abs() < 1e-6);
    assert!(std::fs::metadata(&svg).unwrap().len() > 1000);
    // nothing temporary left over
    for e in std::fs::read_dir(&d).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.contains(".tmp"), "left over {name}");
    }
}

#[test]
fn bad_recordings_fail_with_file_and_line() {
    let d = common::temp_dir("simulate-bad");
    let bad = common::write(&d, "bad.csv", "time [s],FL.cylinder.x [mm]\n0,0\n0.001,oops\n");
    let o =
        bin().args(["simulate", &box_path(), "--inputs"]).arg(&bad).arg("-o").arg(d.join("o.csv")).output().unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("bad.csv:3:") && e.contains("oops"), "{e}");
    assert!(!d.join("o.csv").exists());
    // a recording without one cylinder's displacement names it
    let partial = common::write(&d, "partial.csv", "time [s],FL.cylinder.x [mm]\n0,0\n0.001,1\n");
    let o = bin()
        .args(["simulate", &box_path(), "--inputs"])
        .arg(&partial)
        .arg("-o")
        .arg(d.join("o.csv"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("FR.cylinder.x"), "{e}");
    // a bad unit
    let unit = common::write(&d, "unit.csv", "time [s],FL.cylinder.x [parsec]\n0,0\n0.001,1\n");
    let o =
        bin().args(["simulate", &box_path(), "--inputs"]).arg(&unit).arg("-o").arg(d.join("o.csv")).output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("unit.csv:1:"), "{e}");
}

#[test]
fn synthetic_inputs_run_without_a_recording() {
    let d = common::temp_dir("simulate-synth");
    let out = d.join("s.csv");
    let o = bin()
        .args([
            "simulate",
            &box_path(),
            "--input",
            "FL=event:50mm:0.05s:0.2s",
            "--input",
            "RR=sine:10mm:3Hz",
            "--duration",
            "0.3 s",
            "--dt",
            "2 ms",
            "-o",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = Recording::read(&out).unwrap();
    assert_eq!(r.time.len(), 151);
    let x = &r.channel("FL.cylinder.x").unwrap().values;
    assert!((x.iter().cloned().fold(0.0, f64::max) - 0.05).abs() < 1e-4);
    let o = bin()
        .args(["simulate", &box_path(), "--input", "XX=sine:1mm:1Hz", "-o"])
        .arg(d.join("n.csv"))
        .output()
        .unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("not a cylinder"));
}

#[test]
fn recordings_round_trip_through_write_and_read() {
    let d = common::temp_dir("rec-roundtrip");
    let p = write_recording(&d);
    let r = Recording::read(&p).unwrap();
    let q = d.join("copy.csv");
    r.write(&q).unwrap();
    let r2 = Recording::read(&q).unwrap();
    assert_eq!(r.time.len(), r2.time.len());
    for (a, b) in r.channels.iter().zip(&r2.channels) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.unit, b.unit);
        for (x, y) in a.values.iter().zip(&b.values) {
            assert!((x - y).abs() <= 1e-6 * x.abs().max(1e-12), "{} {x} {y}", a.name);
        }
    }
}

#[test]
fn simulate_creates_the_output_folder_it_is_given() {
    // the README's main job writes into out/, which a fresh clone does not have
    let dir = std::env::temp_dir().join(format!("hydronet-outdir-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.join("nested").join("ramp.csv");
    let svg = dir.join("plots").join("ramp.svg");
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_hydronet"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "simulate",
            "networks/ginaf_front_corner.yaml",
            "--input",
            "event:40mm:0.1s:0.2s",
            "--duration",
            "0.5s",
            "-o",
        ])
        .arg(&out)
        .arg("--plot")
        .arg(&svg)
        .status()
        .unwrap();
    assert!(status.success());
    assert!(std::fs::read_to_string(&out).unwrap().starts_with("time [s]"));
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    let _ = std::fs::remove_dir_all(&dir);
}
