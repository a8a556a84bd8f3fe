//! MDF4 recordings (issue 19): hydronet's own files round-trip bit-exactly; files written by
//! asammdf (plain, deflated, transposed, split into a list of blocks, two channel groups, integer
//! channels with a linear conversion, float32) are read as asammdf itself reads them; hydronet's
//! files are read by asammdf with the values and units written; what hydronet cannot read (two
//! time bases, a string channel) is refused by name; a damaged file gives an error, never a
//! panic; `simulate` takes `--inputs X.mf4` and writes `-o Y.mf4` with the same results as CSV.
//!
//! asammdf is a test-only dependency (`pip install asammdf`, done by `.ci/run`). Without it the
//! cross-checks print that they were skipped, except where `HYDRONET_REQUIRE_ASAMMDF` is set
//! (`.ci/run` sets it), where its absence fails the test.

mod common;
use hydronet::recording::{mdf4, Channel, Recording};
use hydronet::units::Dim;
use std::path::{Path, PathBuf};
use std::process::Command;

fn script() -> PathBuf {
    common::root().join("tests/data/mdf4/asammdf_check.py")
}

/// Whether asammdf can be used; fails when it is required and missing.
fn asammdf() -> bool {
    let ok =
        Command::new("python3").args(["-c", "import asammdf"]).output().map(|o| o.status.success()).unwrap_or(false);
    if !ok {
        assert!(
            std::env::var_os("HYDRONET_REQUIRE_ASAMMDF").is_none(),
            "asammdf is required (HYDRONET_REQUIRE_ASAMMDF is set) but `python3 -c 'import asammdf'` fails: `pip install asammdf`"
        );
        eprintln!("asammdf not installed: MDF4 cross-check skipped (`pip install asammdf`)");
    }
    ok
}

fn channel(name: &str, unit: &str, dim: Dim, values: Vec<f64>) -> Channel {
    Channel { name: name.into(), unit: unit.into(), dim, values }
}

/// A recording with channels in SI and non-SI units, values that are not round in any unit.
fn sample() -> Recording {
    let time: Vec<f64> = (0..1500).map(|i| i as f64 * 0.002 + 0.1).collect();
    let f = |k: f64| time.iter().map(|t| (k * t).sin() * 0.04 + 1e-7 * k).collect::<Vec<_>>();
    Recording {
        channels: vec![
            channel("FL.cylinder.x", "mm", Dim::LENGTH, f(3.1)),
            channel(
                "FL.accumulator.p",
                "bar",
                hydronet::units::Dim::PRESSURE,
                f(7.7).iter().map(|v| 1.25e7 + 1e6 * v).collect(),
            ),
            channel("FL.line.q", "L/min", hydronet::units::Dim::FLOW, f(1.3).iter().map(|v| v * 1e-3).collect()),
            channel("FL.strut.F", "N", hydronet::units::Dim::FORCE, f(0.3).iter().map(|v| v * 1e5).collect()),
            channel("rig.gain", "", Dim::DIMENSIONLESS, f(11.0)),
        ],
        time,
    }
}

#[test]
fn hydronets_own_file_round_trips_bit_exactly() {
    let dir = common::temp_dir("mdf4-round");
    let rec = sample();
    let p = dir.join("r.mf4");
    rec.write(&p).unwrap();
    let back = Recording::read(&p).unwrap();
    assert_eq!(back.time.len(), rec.time.len());
    for (a, b) in rec.time.iter().zip(&back.time) {
        assert_eq!(a.to_bits(), b.to_bits());
    }
    for (a, b) in rec.channels.iter().zip(&back.channels) {
        assert_eq!((&a.name, &a.unit, a.dim), (&b.name, &b.unit, b.dim));
        for (x, y) in a.values.iter().zip(&b.values) {
            assert_eq!(x.to_bits(), y.to_bits(), "{}: {x} came back as {y}", a.name);
        }
    }
    // the same bytes whatever the extension's case, and a file named otherwise is found by its start
    let q = dir.join("r.data");
    std::fs::copy(&p, &q).unwrap();
    assert_eq!(Recording::read(&q).unwrap(), back);
}

#[test]
fn asammdf_reads_what_hydronet_writes() {
    if !asammdf() {
        return;
    }
    let dir = common::temp_dir("mdf4-to-asammdf");
    let rec = sample();
    let p = dir.join("r.mf4");
    rec.write(&p).unwrap();
    let out = Command::new("python3").arg(script()).arg("read").arg(&p).output().unwrap();
    assert!(out.status.success(), "asammdf failed: {}", String::from_utf8_lossy(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let t: Vec<f64> = j["time"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    assert_eq!(t, rec.time);
    for c in &rec.channels {
        let got = &j[&c.name];
        assert_eq!(got["unit"].as_str().unwrap(), c.unit, "{}", c.name);
        let factor = hydronet::recording::parse_header(&format!("x [{}]", c.unit)).unwrap().1;
        let s = got["samples"].as_array().unwrap();
        assert_eq!(s.len(), c.values.len());
        for (x, y) in c.values.iter().zip(s) {
            let want = x / factor;
            let y = y.as_f64().unwrap();
            assert!(
                (y - want).abs() <= 4.0 * f64::EPSILON * want.abs(),
                "{}: asammdf shows {y} {}, hydronet wrote {want}",
                c.name,
                c.unit
            );
        }
    }
}

/// The SI factor of a unit.
fn factor(unit: &str) -> f64 {
    hydronet::recording::parse_header(&format!("x [{unit}]")).unwrap().1
}

fn check_against(rec: &Recording, want: &serde_json::Value, case: &str, stride: usize) {
    let t: Vec<f64> = want["time"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let mine: Vec<f64> = rec.time.iter().step_by(stride).copied().collect();
    assert_eq!(mine, t, "{case}: time");
    let n = want.as_object().unwrap().keys().filter(|k| *k != "time" && *k != "count").count();
    assert_eq!(
        rec.channels.len(),
        n,
        "{case}: channels {:?}",
        rec.channels.iter().map(|c| &c.name).collect::<Vec<_>>()
    );
    for c in &rec.channels {
        let w = &want[&c.name];
        assert_eq!(w["unit"].as_str().unwrap(), c.unit, "{case}: {}", c.name);
        let f = factor(&c.unit);
        let s = w["samples"].as_array().unwrap();
        let mine: Vec<f64> = c.values.iter().step_by(stride).copied().collect();
        assert_eq!(mine.len(), s.len(), "{case}: {}", c.name);
        for (k, (x, y)) in mine.iter().zip(s).enumerate() {
            // asammdf's physical value in the unit, to SI as hydronet converts every unit
            let y = y.as_f64().unwrap() * f;
            assert_eq!(x.to_bits(), y.to_bits(), "{case}: {} sample {k}: hydronet {x}, asammdf {y}", c.name);
        }
    }
}

#[test]
fn hydronet_reads_what_asammdf_writes() {
    if !asammdf() {
        return;
    }
    let dir = common::temp_dir("mdf4-from-asammdf");
    let out = Command::new("python3").arg(script()).arg("write").arg(&dir).output().unwrap();
    assert!(out.status.success(), "asammdf failed: {}", String::from_utf8_lossy(&out.stderr));
    let expected: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("expected.json")).unwrap()).unwrap();
    for (case, want) in expected.as_object().unwrap() {
        let p = dir.join(format!("{case}.mf4"));
        let got = Recording::read(&p);
        if want.as_str() == Some("refuse") {
            let e = got.expect_err(case).to_string();
            assert!(e.contains(&p.display().to_string()), "{case}: the error names the file: {e}");
            match case.as_str() {
                "two_bases" => assert!(e.contains("another time base") && e.contains("resample"), "{e}"),
                "string" => assert!(e.contains("`rig.status`") && e.contains("hydronet reads numbers"), "{e}"),
                _ => {}
            }
            continue;
        }
        let rec = got.unwrap_or_else(|e| panic!("{case}: {e}"));
        if case == "long" {
            assert_eq!(rec.time.len() as u64, want["count"].as_u64().unwrap());
            check_against(&rec, want, case, 997);
        } else {
            check_against(&rec, want, case, 1);
        }
    }
}

#[test]
fn a_damaged_file_gives_an_error_never_a_panic() {
    let rec = sample();
    let mut small = rec.clone();
    small.time.truncate(40);
    for c in &mut small.channels {
        c.values.truncate(40);
    }
    let good = mdf4::encode(&small);
    let p = Path::new("damaged.mf4");
    assert_eq!(
        mdf4::parse(&good, p).unwrap(),
        Recording::read(&{
            let d = common::temp_dir("mdf4-damaged");
            let f = d.join("ok.mf4");
            small.write(&f).unwrap();
            f
        })
        .unwrap()
    );
    // cut short anywhere
    for n in (0..good.len()).step_by(7) {
        let e = mdf4::parse(&good[..n], p).expect_err("a file cut short").to_string();
        assert!(e.starts_with("damaged.mf4: "), "{e}");
    }
    // every byte of the blocks (not of the records: any value is a value) flipped in turn
    let data_start = good.len() - 8 * 6 * 40;
    let mut refused = 0;
    for i in 0..data_start {
        for x in [0xff, 0x01, 0x80] {
            let mut b = good.clone();
            b[i] ^= x;
            if mdf4::parse(&b, p).is_err() {
                refused += 1;
            }
        }
    }
    // most single-byte damage in links, lengths, ids and types is caught (the rest lands in
    // reserved bytes, names, units or the range fields, which change no sample)
    assert!(refused > data_start, "only {refused} of {} damaged files refused", 3 * data_start);
    // links that loop
    let mut b = good.clone();
    let cn = find(&b, b"##CN");
    let at = cn + 24;
    b[at..at + 8].copy_from_slice(&(cn as u64).to_le_bytes());
    let e = mdf4::parse(&b, p).unwrap_err().to_string();
    assert!(e.contains("loops back"), "{e}");
    // not MDF, an MDF 3 file, a CSV named .mf4
    let e = mdf4::parse(b"time [s],x [mm]\n0,1\n1,2\n", p).unwrap_err().to_string();
    assert!(e.contains("not an MDF file"), "{e}");
    let mut v3 = good.clone();
    v3[28..30].copy_from_slice(&330u16.to_le_bytes());
    let e = mdf4::parse(&v3, p).unwrap_err().to_string();
    assert!(e.contains("MDF version 3.30") && e.contains("convert"), "{e}");
}

fn find(b: &[u8], id: &[u8; 4]) -> usize {
    b.windows(4).position(|w| w == id).unwrap()
}

#[test]
fn simulate_takes_and_writes_mdf4_as_it_does_csv() {
    let dir = common::temp_dir("mdf4-sim");
    let root = common::root();
    let inputs = root.join("recordings/independent/strut_compliance_0.6GPa.csv");
    let rec = Recording::read(&inputs).unwrap();
    let mf4_in = dir.join("in.mf4");
    rec.write(&mf4_in).unwrap();
    let run = |input: &Path, out: &Path| {
        let o = Command::new(env!("CARGO_BIN_EXE_hydronet"))
            .arg("simulate")
            .arg(root.join("networks/dyno_strut.yaml"))
            .arg("--inputs")
            .arg(input)
            .arg("-o")
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(&inputs, &dir.join("a.mf4"));
    run(&mf4_in, &dir.join("b.mf4"));
    let (a, b) = (Recording::read(&dir.join("a.mf4")).unwrap(), Recording::read(&dir.join("b.mf4")).unwrap());
    assert!(a.channels.len() > 5 && a.time.len() > 1000);
    assert_eq!(a, b, "the same run from CSV and MDF4 inputs");
    run(&inputs, &dir.join("c.csv"));
    let c = Recording::read(&dir.join("c.csv")).unwrap();
    // the CSV holds 7 digits; the MDF4 file every bit
    for (x, y) in a.channels.iter().zip(&c.channels) {
        assert_eq!(x.name, y.name);
        let scale = x.values.iter().fold(0f64, |m, v| m.max(v.abs())).max(1e-30);
        for (u, v) in x.values.iter().zip(&y.values) {
            assert!((u - v).abs() <= 1e-6 * scale.max(u.abs()), "{}: {u} against CSV {v}", x.name);
        }
    }
}
