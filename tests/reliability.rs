//! Reliability (issue 16), tried as a hostile input would: outputs never replace what they
//! should not (special files, links, read-only files, an earlier study's folder) and leave no
//! temporary behind, even on SIGINT/SIGTERM; inputs are bounded before work (file size,
//! expanded sub-circuit instances, output samples and memory); a closed pipe ends quietly;
//! `validate` catches what `simulate` of a vehicle would fail on and agrees with `hydronet
//! schema` on every shipped file; `bench replay` does not replay at a guessed current; names
//! are escaped when printed.

mod common;
use std::io::Read;
use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_hydronet"));
    c.current_dir(common::root());
    c
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("run hydronet")
}

fn text(o: &Output) -> (String, String) {
    (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

const CORNER: &str = "networks/ginaf_front_corner.yaml";

fn simulate_to(out: &str) -> Output {
    run(&["simulate", CORNER, "--input", "sine:10mm:1Hz", "--duration", "0.2s", "-o", out])
}

fn no_panic(stderr: &str) {
    assert!(
        !stderr.contains("panicked") && !stderr.contains("RUST_BACKTRACE") && !stderr.contains("stack backtrace"),
        "a panic:\n{stderr}"
    );
}

// ---- 1. outputs ----------------------------------------------------------------------------

#[test]
fn dev_full_is_a_write_error_and_stays_a_device() {
    if !Path::new("/dev/full").exists() {
        return;
    }
    let o = simulate_to("/dev/full");
    let (out, err) = text(&o);
    assert!(!o.status.success(), "exit 0 on a full device:\n{out}");
    assert!(!out.contains("wrote"), "said it wrote /dev/full:\n{out}");
    assert!(err.contains("No space left on device"), "{err}");
    assert!(std::fs::metadata("/dev/full").unwrap().file_type().is_char_device(), "/dev/full was replaced");
    no_panic(&err);
}

#[test]
fn dev_null_is_written_through() {
    let o = simulate_to("/dev/null");
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    // 27: the manifold lost its extension-outlet junction (issue 15: the extension set
    // discharges straight into the piston chamber); 36 with the nine junctions' and chambers'
    // `NODE.void` (session 9, cavitation in time)
    assert!(out.contains("wrote /dev/null (36 channels)"), "{out}");
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device(), "/dev/null was replaced");
}

#[test]
fn a_fifo_is_written_through_not_replaced() {
    let d = common::temp_dir("fifo");
    let fifo = d.join("out.csv");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            let mut s = String::new();
            std::fs::File::open(&fifo).unwrap().read_to_string(&mut s).unwrap();
            s
        })
    };
    let o = simulate_to(fifo.to_str().unwrap());
    let got = reader.join().unwrap();
    assert!(o.status.success(), "{:?}", text(&o));
    assert!(got.starts_with("time [s],piston.p [bar]"), "{}", &got[..got.len().min(200)]);
    // the header and 201 rows (0 to 0.2 s at 1 ms) went through the FIFO
    assert_eq!(got.lines().count(), 202);
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO was replaced by a file");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1, "debris left beside the FIFO");
}

#[test]
fn a_symlink_is_followed_and_stays_a_link() {
    let d = common::temp_dir("link");
    let target = common::write(&d, "real.csv", "old");
    let link = d.join("link.csv");
    std::os::unix::fs::symlink("real.csv", &link).unwrap();
    let o = simulate_to(link.to_str().unwrap());
    assert!(o.status.success(), "{:?}", text(&o));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link was replaced");
    assert!(std::fs::read_to_string(&target).unwrap().starts_with("time [s]"), "the link's target was not written");
    // a dangling link writes the file it names
    let dangling = d.join("dangling.csv");
    std::os::unix::fs::symlink("new.csv", &dangling).unwrap();
    assert!(simulate_to(dangling.to_str().unwrap()).status.success());
    assert!(std::fs::read_to_string(d.join("new.csv")).unwrap().starts_with("time [s]"));
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 4, "debris left");
}

#[test]
fn a_read_only_file_is_refused_and_kept() {
    let d = common::temp_dir("ro");
    let p = common::write(&d, "ro.csv", "keep me");
    std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o444)).unwrap();
    let o = simulate_to(p.to_str().unwrap());
    let (out, err) = text(&o);
    assert!(!o.status.success(), "{out}");
    assert!(err.contains("read-only"), "{err}");
    // refused before the run: nothing simulated
    assert!(!out.contains("simulated"), "{out}");
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "keep me");
    assert!(std::fs::metadata(&p).unwrap().permissions().readonly());
}

#[test]
fn a_replaced_file_keeps_its_permissions_and_a_failed_write_keeps_the_old_file() {
    let d = common::temp_dir("mode");
    let p = common::write(&d, "x.csv", "old");
    std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o640)).unwrap();
    hydronet::output::write_atomically(&p, |tmp| std::fs::write(tmp, "new")).unwrap();
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
    assert_eq!(std::fs::metadata(&p).unwrap().permissions().mode() & 0o777, 0o640);
    let e = hydronet::output::write_atomically(&p, |tmp| {
        std::fs::write(tmp, "half")?;
        Err(std::io::Error::other("the plot failed"))
    });
    assert!(e.is_err());
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1, "a temporary left behind");
    // a writer that panics leaves no temporary either
    let r = std::panic::catch_unwind(|| {
        let _ = hydronet::output::write_atomically(&p, |tmp| -> std::io::Result<()> {
            std::fs::write(tmp, "half").unwrap();
            panic!("writer bug")
        });
    });
    assert!(r.is_err());
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1, "a temporary left behind by a panic");
    assert!(hydronet::output::live_temporaries().iter().all(|t| !t.starts_with(&d)));
    // a folder is refused
    assert!(hydronet::output::write_atomically(&d, |tmp| std::fs::write(tmp, "x")).is_err());
    assert!(d.is_dir());
}

#[test]
fn a_missing_folder_is_refused_unless_mkdir() {
    let d = common::temp_dir("mkdir");
    let out = d.join("no").join("such").join("cv1.yaml");
    let o = run(&["bench", "fit", "check_valve", "bench/cv1_steady.csv", "-o", out.to_str().unwrap()]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("does not exist") && err.contains("--mkdir"), "{err}");
    assert!(!d.join("no").exists(), "the folder was created anyway");
    let o = run(&["bench", "fit", "check_valve", "bench/cv1_steady.csv", "-o", out.to_str().unwrap(), "--mkdir"]);
    assert!(o.status.success(), "{:?}", text(&o));
    assert!(std::fs::read_to_string(&out).unwrap().contains("kind: check_valve"));
    // simulate creates its output folder (documented), and says so
    let csv = d.join("made").join("x.csv");
    let o = simulate_to(csv.to_str().unwrap());
    let (_, err) = text(&o);
    assert!(o.status.success());
    assert!(err.contains("created the folder"), "{err}");
}

#[test]
fn an_earlier_study_is_not_overwritten_without_force() {
    let d = common::temp_dir("study");
    let sweep = d.join("sweep");
    std::fs::create_dir_all(&sweep).unwrap();
    common::write(&sweep, "sweep.csv", "the first study");
    let start = Instant::now();
    let o = run(&[
        "sweep",
        "vehicles/ginaf_dakar_2008.yaml",
        "--road",
        "roads/ramp.yaml",
        "--param",
        "friction_force=0N,2kN",
        "-o",
        sweep.to_str().unwrap(),
    ]);
    let (out, err) = text(&o);
    assert!(!o.status.success(), "{out}");
    assert!(err.contains("earlier study") && err.contains("sweep.csv") && err.contains("--force"), "{err}");
    assert!(start.elapsed() < Duration::from_secs(5), "refused only after the runs");
    assert_eq!(std::fs::read_to_string(sweep.join("sweep.csv")).unwrap(), "the first study");
    // a diagnosis's plots folder that holds files, likewise (before the diagnosis runs)
    let plots = d.join("plots");
    std::fs::create_dir_all(&plots).unwrap();
    common::write(&plots, "residual_FL.x.svg", "<svg/>");
    let start = Instant::now();
    let o = run(&["diagnose", "experiments/vehicle_friction.yaml", "--plots", plots.to_str().unwrap()]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("--plots") && err.contains("--force"), "{err}");
    assert!(start.elapsed() < Duration::from_secs(5));
}

/// The child half of [`temporaries_are_removed_on_sigterm_and_sigint`]: with the signal
/// cleanup installed, a writer that fills its temporary, prints its path and waits.
#[test]
fn child_writer_waiting_for_a_signal() {
    let Ok(target) = std::env::var("HYDRONET_RELIABILITY_CHILD") else { return };
    hydronet::output::install_signal_cleanup();
    let _ = hydronet::output::write_atomically(Path::new(&target), |tmp| {
        std::fs::write(tmp, "half a recording")?;
        println!("TEMPORARY {}", tmp.display());
        std::thread::sleep(Duration::from_secs(30));
        Ok(())
    });
    panic!("the signal did not end the writer");
}

#[test]
fn temporaries_are_removed_on_sigterm_and_sigint() {
    for (sig, name) in [(15, "TERM"), (2, "INT"), (1, "HUP")] {
        let d = common::temp_dir("signal");
        let target = d.join("out.csv");
        // the child test's full name: this module's path within its test crate (tests/files.rs)
        let child_test = match module_path!().split_once("::") {
            Some((_crate, module)) => format!("{module}::child_writer_waiting_for_a_signal"),
            None => "child_writer_waiting_for_a_signal".to_string(),
        };
        let mut child = Command::new(std::env::current_exe().unwrap())
            .args(["--exact", child_test.as_str(), "--nocapture", "--test-threads", "1"])
            .env("HYDRONET_RELIABILITY_CHILD", &target)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // wait until the temporary exists
        let mut out = child.stdout.take().unwrap();
        let mut seen = String::new();
        let mut buf = [0u8; 256];
        let start = Instant::now();
        // libtest prints `test NAME ... ` before the child's line, on the same line
        let tmp = loop {
            if let Some(i) = seen.find("TEMPORARY ") {
                if let Some(j) = seen[i..].find('\n') {
                    break PathBuf::from(seen[i + "TEMPORARY ".len()..i + j].trim());
                }
            }
            let n = out.read(&mut buf).unwrap();
            assert!(n > 0 && start.elapsed() < Duration::from_secs(20), "the child never wrote: {seen}");
            seen.push_str(&String::from_utf8_lossy(&buf[..n]));
        };
        assert!(tmp.exists(), "{}", tmp.display());
        assert!(Command::new("kill").arg(format!("-{name}")).arg(child.id().to_string()).status().unwrap().success());
        let status = child.wait().unwrap();
        assert_eq!(status.signal(), Some(sig), "SIG{name}: {status:?}");
        assert!(!tmp.exists(), "SIG{name} left the temporary {}", tmp.display());
        assert!(!target.exists());
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0, "SIG{name} left debris");
    }
}

// ---- 2. limits before work -----------------------------------------------------------------

fn circuit_importing(dir: &Path, path: &str) -> PathBuf {
    common::write(
        dir,
        "imports.yaml",
        &format!("circuit: imports\nimport: {{ cv: {path} }}\nnodes:\n  a: {{ kind: boundary, pressure: 2 bar }}\n  b: {{ kind: boundary, pressure: 1 bar }}\nbranches:\n  v: {{ component: cv, from: a, to: b }}\n"),
    )
}

#[test]
fn endless_imports_fail_fast() {
    let d = common::temp_dir("zero");
    for dev in ["/dev/zero", "/dev/urandom"] {
        let f = circuit_importing(&d, dev);
        let start = Instant::now();
        let o = run(&["validate", f.to_str().unwrap()]);
        let (_, err) = text(&o);
        assert!(start.elapsed() < Duration::from_secs(3), "{dev}: {:?}", start.elapsed());
        assert!(!o.status.success());
        assert!(err.contains(&format!("cannot read `{dev}`")) && err.contains("imports.yaml:2:15"), "{err}");
        assert!(err.contains("not a text file") || err.contains("not UTF-8 text"), "{err}");
        no_panic(&err);
    }
    // an endless stream of text stops at the limit, which says how to raise it
    let fifo = d.join("endless.yaml");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let f = circuit_importing(&d, "endless.yaml");
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            use std::io::Write;
            let mut w = std::fs::OpenOptions::new().write(true).open(&fifo).unwrap();
            let line = "a: 1\n".repeat(1000);
            while w.write_all(line.as_bytes()).is_ok() {}
        })
    };
    let start = Instant::now();
    let o = run(&["--max-file-size", "1MiB", "validate", f.to_str().unwrap()]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("larger than the input limit of 1 MiB") && err.contains("--max-file-size"), "{err}");
    assert!(start.elapsed() < Duration::from_secs(3));
    writer.join().unwrap();
}

#[test]
fn a_large_file_is_refused_before_it_is_read() {
    let d = common::temp_dir("large");
    let big = d.join("big.yaml");
    std::fs::File::create(&big).unwrap().set_len(300 << 20).unwrap(); // sparse: no disk used
    let start = Instant::now();
    let o = run(&["validate", big.to_str().unwrap()]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(
        err.contains("larger than the input limit of 256 MiB (the file has 300 MiB)")
            && err.contains("--max-file-size"),
        "{err}"
    );
    assert!(start.elapsed() < Duration::from_secs(2));
    // raised, the file is read, and its first byte (a NUL) stops it
    let o = run(&["--max-file-size", "1GiB", "validate", big.to_str().unwrap()]);
    let (_, err) = text(&o);
    assert!(err.contains("NUL byte at line 1, column 1"), "{err}");
    // the same for recordings
    let o = run(&["simulate", CORNER, "--inputs", big.to_str().unwrap(), "-o", "/dev/null"]);
    assert!(text(&o).1.contains("larger than the input limit"), "{:?}", text(&o));
}

/// `c0` has one orifice; `cK` instances `c(K-1)` twice in series.
fn doubling_chain(d: &Path, levels: usize) {
    common::write(
        d,
        "c0.yaml",
        "circuit: c0\nports: [a, b]\nbranches:\n  o: { kind: orifice, from: a, to: b, area: 1 mm^2 }\n",
    );
    for i in 1..=levels {
        common::write(
            d,
            &format!("c{i}.yaml"),
            &format!("circuit: c{i}\nports: [a, b]\nimport: {{ sub: c{}.yaml }}\nnodes:\n  m: junction\ninstances:\n  x: {{ circuit: sub, connect: {{ a: a, b: m }} }}\n  y: {{ circuit: sub, connect: {{ a: m, b: b }} }}\n", i - 1),
        );
    }
}

#[test]
fn expanded_instances_are_counted_before_flattening() {
    let d = common::temp_dir("instances");
    doubling_chain(&d, 20);
    common::write(&d, "top.yaml", "circuit: top\nimport: { sub: c20.yaml }\nnodes:\n  s: { kind: boundary, pressure: 2 bar }\n  t: { kind: boundary, pressure: 1 bar }\ninstances:\n  i: { circuit: sub, connect: { a: s, b: t } }\n");
    let start = Instant::now();
    let o = run(&["validate", d.join("top.yaml").to_str().unwrap()]);
    let (_, err) = text(&o);
    assert!(start.elapsed() < Duration::from_secs(2), "{:?}", start.elapsed());
    assert!(!o.status.success());
    // 1 + 2 (1 + 2 (1 + ...)) over 20 levels: 2^21 - 1 instances
    assert!(
        err.contains("expands to 2097151 sub-circuit instances")
            && err.contains("top.yaml:7:3")
            && err.contains("--max-instances"),
        "{err}"
    );
    // c5 expands to 2^6 - 2 = 62 instances: within the default, refused under a limit of 61
    let c5 = d.join("c5.yaml");
    let c = hydronet::model::load_circuit(&c5).unwrap_or_else(|r| panic!("{r}"));
    assert_eq!(c.branches.len(), 32);
    let o = run(&["--max-instances", "61", "validate", c5.to_str().unwrap()]);
    assert!(text(&o).1.contains("expands to 62 sub-circuit instances"), "{:?}", text(&o));
    assert!(run(&["--max-instances", "62", "validate", c5.to_str().unwrap()]).status.success());
}

#[test]
fn simulate_refuses_an_output_it_cannot_hold() {
    for (args, figure) in [
        (["--duration", "1e6s", "--dt", "1ms"], "1.000e9 output samples"),
        (["--duration", "2s", "--dt", "1e-9s"], "2.000e9 output samples"),
    ] {
        let start = Instant::now();
        let o = run(&[
            "simulate",
            CORNER,
            "--input",
            "sine:10mm:1Hz",
            args[0],
            args[1],
            args[2],
            args[3],
            "-o",
            "/dev/null",
        ]);
        let (_, err) = text(&o);
        assert!(start.elapsed() < Duration::from_secs(2), "{:?}", start.elapsed());
        assert!(!o.status.success());
        assert!(err.contains(figure) && err.contains("--max-samples"), "{err}");
    }
    // the memory estimate: 2001 samples of the corner's channels do not fit in 100 KiB
    let o = run(&[
        "--max-output-memory",
        "100KiB",
        "simulate",
        CORNER,
        "--input",
        "sine:10mm:1Hz",
        "--duration",
        "2s",
        "-o",
        "/dev/null",
    ]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("of memory") && err.contains("--max-output-memory"), "{err}");
    // a vehicle, and a sweep (every run's recording is held)
    let start = Instant::now();
    let o = run(&[
        "simulate",
        "vehicles/ginaf_dakar_2008.yaml",
        "--road",
        "roads/ramp.yaml",
        "--duration",
        "1e6s",
        "-o",
        "/dev/null",
    ]);
    assert!(text(&o).1.contains("5.000e8 output samples"), "{:?}", text(&o));
    let o = run(&[
        "sweep",
        "vehicles/ginaf_dakar_2008.yaml",
        "--road",
        "roads/ramp.yaml",
        "--param",
        "friction_force=0N,1kN",
        "--duration",
        "1e5s",
        "-o",
        "/tmp/hydronet-never-written",
    ]);
    assert!(text(&o).1.contains("2 runs of --duration"), "{:?}", text(&o));
    assert!(start.elapsed() < Duration::from_secs(5));
}

// ---- 3. broken pipes -----------------------------------------------------------------------

/// Run with a stdout pipe whose reading end is closed before the command writes.
fn closed_stdout(args: &[&str]) {
    let mut child = bin().args(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    drop(child.stdout.take());
    let mut err = String::new();
    child.stderr.take().unwrap().read_to_string(&mut err).unwrap();
    let status = child.wait().unwrap();
    assert!(status.code() == Some(0) || status.signal() == Some(13), "{args:?}: {status:?}\n{err}");
    no_panic(&err);
    assert!(err.is_empty(), "{args:?} printed on a closed pipe:\n{err}");
}

#[test]
fn a_closed_pipe_ends_quietly() {
    closed_stdout(&["schema"]);
    closed_stdout(&[
        "validate",
        "networks/ginaf_front_corner.yaml",
        "networks/ginaf_rear_axle.yaml",
        "networks/ginaf_manifold.yaml",
    ]);
    closed_stdout(&["bench", "replay", "components/prv4.yaml", "bench/prv4_flowstep_400ma_100lpm.csv", "--json"]);
    closed_stdout(&["solve", "networks/ginaf_rear_axle.yaml"]);
}

// ---- 4. validate and the schema ------------------------------------------------------------

/// The shipped GINAF truck in a scratch folder with one line of its axle file replaced.
fn truck_with(tag: &str, key: &str, value: &str) -> PathBuf {
    let d = common::temp_dir(tag);
    for sub in ["vehicles", "networks", "components"] {
        assert!(Command::new("cp").arg("-r").arg(common::root().join(sub)).arg(&d).status().unwrap().success());
    }
    let axle = d.join("vehicles/ginaf_dakar_2008/axle.yaml");
    let body = std::fs::read_to_string(&axle).unwrap();
    let mut found = false;
    let out: Vec<String> = body
        .lines()
        .map(|l| {
            if l.trim_start().starts_with(&format!("{key}:")) {
                found = true;
                format!("  {key}: {value}")
            } else {
                l.to_string()
            }
        })
        .collect();
    assert!(found, "{key} not in the axle file");
    std::fs::write(&axle, out.join("\n") + "\n").unwrap();
    d.join("vehicles/ginaf_dakar_2008.yaml")
}

fn line_of(file: &Path, key: &str) -> usize {
    std::fs::read_to_string(file).unwrap().lines().position(|l| l.trim_start().starts_with(&format!("{key}:"))).unwrap()
        + 1
}

#[test]
fn validate_finds_what_a_vehicle_simulation_would_fail_on() {
    let axle = common::root().join("vehicles/ginaf_dakar_2008/axle.yaml");
    // a zero-length cylinder: cylinder_bottom at cylinder_top
    let v = truck_with("cyl", "cylinder_bottom", "[ 0.00 m, 0.523 m, 1.12 m]");
    let o = run(&["validate", v.to_str().unwrap()]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("`cylinder_top` and `cylinder_bottom` of the front axle coincide"), "{err}");
    assert!(err.contains(&format!("axle.yaml:{}:20", line_of(&axle, "cylinder_bottom"))), "{err}");
    // the lower ball joint on the lower arm's pivot axis
    let v = truck_with("bj", "lower_ball_joint", "[ 0.10 m, 0.22 m, 0.44 m]");
    let o = run(&["validate", v.to_str().unwrap()]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("corner FL (front axle): the lower ball joint lies on the lower pivot axis"), "{err}");
    assert!(err.contains(&format!("axle.yaml:{}:21", line_of(&axle, "lower_ball_joint"))), "{err}");
    // simulate fails the same way, located, before any run
    let o = run(&["simulate", v.to_str().unwrap(), "--road", "roads/ramp.yaml", "-o", "/dev/null"]);
    assert!(text(&o).1.contains(&format!("axle.yaml:{}:21", line_of(&axle, "lower_ball_joint"))), "{:?}", text(&o));
    // a linkage that cannot be tabulated, at the hardpoints
    let v = truck_with("tab", "upper_ball_joint", "[ 0.00 m, 0.30 m, 0.80 m]");
    let o = run(&["validate", v.to_str().unwrap()]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(
        err.contains("cannot be tabulated")
            && err.contains(&format!("axle.yaml:{}:", line_of(&axle, "lower_arm_front"))),
        "{err}"
    );
    // the shipped vehicles pass
    for f in ["vehicles/ginaf_dakar_2008.yaml", "vehicles/van_ambulance.yaml"] {
        assert!(run(&["validate", f]).status.success(), "{f}");
    }
}

/// Every shipped YAML file (networks, components, vehicles, roads, experiments, templates).
fn shipped_yaml() -> Vec<PathBuf> {
    fn walk(d: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "yaml") {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    for sub in ["networks", "components", "vehicles", "roads", "experiments", "templates"] {
        walk(&common::root().join(sub), &mut out);
    }
    out.sort();
    out
}

#[test]
fn every_shipped_circuit_and_component_file_meets_the_schema() {
    let schema: serde_json::Value = serde_json::from_str(&String::from_utf8(run(&["schema"]).stdout).unwrap()).unwrap();
    let validator = jsonschema::validator_for(&schema).expect("the schema is a valid JSON Schema");
    let mut checked = 0;
    for f in shipped_yaml() {
        // the schema is that of circuit and component files
        let Some(kind) = hydronet::spec::file_kind(&f) else { continue };
        if kind != "circuit" && kind != "component" {
            continue;
        }
        let body = std::fs::read_to_string(&f).unwrap();
        if body.contains("{{") {
            continue; // a template with placeholders
        }
        let doc: serde_json::Value = serde_saphyr::from_str(&body).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let errors: Vec<String> =
            validator.iter_errors(&doc).map(|e| format!("{} at {}", e, e.instance_path())).collect();
        assert!(errors.is_empty(), "{} fails `hydronet schema`:\n{}", f.display(), errors.join("\n"));
        // and `validate` accepts it too
        assert!(run(&["validate", f.to_str().unwrap()]).status.success(), "{}", f.display());
        checked += 1;
    }
    assert!(checked >= 20, "only {checked} files checked");
    // the validator is not vacuous: an unknown field, a missing `from` and a wrong kind fail
    for bad in [
        "circuit: x\nnodes:\n  a: { kind: junction, colour: red }\n",
        "circuit: x\nbranches:\n  o: { kind: orifice, to: b, area: 1 mm^2 }\n",
        "component: v\nkind: orifice\nareaa: 1 mm^2\n",
        "circuit: x\ninstances:\n  i: { connect: { a: b } }\n",
    ] {
        let doc: serde_json::Value = serde_saphyr::from_str(bad).unwrap();
        assert!(!validator.is_valid(&doc), "the schema accepts:\n{bad}");
    }
}

// ---- 5. bench replay -----------------------------------------------------------------------

#[test]
fn replay_does_not_guess_the_current() {
    let d = common::temp_dir("current");
    let shipped = std::fs::read_to_string(common::root().join("bench/prv4_flowstep_400ma_100lpm.csv")).unwrap();
    let stripped = shipped.replace(", current 400 mA", "");
    assert_ne!(stripped, shipped);
    let f = common::write(&d, "prv4_flowstep.csv", &stripped);
    let o = run(&["bench", "replay", "components/prv4.yaml", f.to_str().unwrap()]);
    let (out, err) = text(&o);
    assert!(!o.status.success(), "{out}");
    assert!(err.contains("does not say which solenoid current") && err.contains("--current"), "{err}");
    // given, it replays as the shipped file does (nrmse 0.0064 at 400 mA)
    let o = run(&["bench", "replay", "components/prv4.yaml", f.to_str().unwrap(), "--current", "400mA", "--json"]);
    assert!(o.status.success(), "{:?}", text(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["current"]["source"], "header");
    assert_eq!(j["current"]["current_ma"], 400.0);
    let nrmse = j["nrmse"].as_f64().unwrap();
    assert!(nrmse < 0.01, "{nrmse}");
    // at another current the replay is visibly worse: the current matters
    let o = run(&["bench", "replay", "components/prv4.yaml", f.to_str().unwrap(), "--current", "600mA", "--json"]);
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(j["nrmse"].as_f64().unwrap() > 5.0 * nrmse, "{}", j["nrmse"]);
    // the shipped file says its current, and the text report names it
    let o = run(&["bench", "replay", "components/prv4.yaml", "bench/prv4_flowstep_400ma_100lpm.csv"]);
    assert!(text(&o).0.contains("current 400 mA, from the recording's header"), "{:?}", text(&o));
    // a file with a current column says so; --current then conflicts
    let o = run(&["bench", "replay", "components/prv4.yaml", "bench/prv4_steady.csv"]);
    assert!(text(&o).0.contains("`current_ma` column"));
    assert!(!run(&["bench", "replay", "components/prv4.yaml", "bench/prv4_steady.csv", "--current", "400mA"])
        .status
        .success());
}

// ---- 6. names are escaped ------------------------------------------------------------------

#[test]
fn names_with_escapes_and_line_breaks_are_escaped_when_printed() {
    let d = common::temp_dir("names");
    let f = common::write(
        &d,
        "evil.yaml",
        "circuit: \"evil\\e[2J\\nok: fake\"\nnodes:\n  \"a\\e[31m\": { kind: boundary, pressure: 2 bar }\n  \"b\\u202e\": { kind: boundary, pressure: 1 bar }\nbranches:\n  \"o\\r\\n\": { kind: orifice, from: \"a\\e[31m\", to: \"b\\u202e\", area: 1 mm^2 }\n",
    );
    let o = run(&["validate", f.to_str().unwrap()]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("(circuit `evil\\x1b[2J\\nok: fake`)"), "{out}");
    let o = run(&["solve", f.to_str().unwrap()]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{err}");
    assert!(out.contains("a\\x1b[31m") && out.contains("b\\u{202e}") && out.contains("o\\r\\n"), "{out}");
    for s in [&out, &err] {
        assert!(
            !s.contains('\x1b') && !s.contains('\u{202e}') && !s.contains('\r'),
            "raw control characters printed:\n{s:?}"
        );
    }
    // an error report quoting such a name
    let bad = common::write(&d, "bad.yaml", "circuit: x\nnodes:\n  a: { kind: junction, \"col\\e[5mour\": red }\n");
    let o = run(&["validate", bad.to_str().unwrap()]);
    let (_, err) = text(&o);
    assert!(!o.status.success());
    assert!(err.contains("col\\x1b[5mour") && !err.contains('\x1b'), "{err:?}");
}
