//! Every command `hydronet --help` lists has its section in docs/format.md
//! (`### \`hydronet NAME\``), with a synopsis block (issue 21: `explain` and `characterize`
//! had none).

mod common;

#[test]
fn every_command_in_help_has_its_docs_section() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hydronet")).arg("--help").output().unwrap();
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout).into_owned();
    let commands: Vec<String> = help
        .lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|c| c != "help")
        .collect();
    assert!(commands.len() >= 10, "{commands:?}");
    let doc = std::fs::read_to_string(common::root().join("docs/format.md")).unwrap();
    let missing: Vec<&String> =
        commands.iter().filter(|c| !doc.lines().any(|l| l.trim_end() == format!("### `hydronet {c}`"))).collect();
    assert!(missing.is_empty(), "docs/format.md has no section for: {missing:?}");
    // each section opens with its synopsis
    for c in &commands {
        let at = doc.find(&format!("### `hydronet {c}`")).unwrap();
        let rest = &doc[at..];
        let next = rest[4..].find("\n### ").map(|i| i + 4).unwrap_or(rest.len());
        assert!(
            rest[..next].contains(&format!("hydronet {c} ")) || rest[..next].contains(&format!("hydronet {c}\n")),
            "`hydronet {c}`: no synopsis"
        );
    }
}

#[test]
fn characterize_asks_for_the_vehicle_side_instead_of_guessing_it() {
    let d = common::temp_dir("char_cli");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hydronet"))
        .args(["characterize", "networks/interconnected_axle.yaml", "-o"])
        .arg(&d)
        .current_dir(common::root())
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--corner-mass") && err.contains("--installation-ratio"), "{err}");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hydronet"))
        .args([
            "characterize",
            "networks/interconnected_axle.yaml",
            "--corner-mass",
            "3000kg",
            "--installation-ratio",
            "1",
            "--steps",
            "5",
            "-o",
        ])
        .arg(&d)
        .current_dir(common::root())
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("roll stiffness 1725.5 kN/m per strut"), "{text}");
    assert!(text.contains("rod side 92.5 bar (`right.accumulator`)"), "{text}");
    // at its default 1 m/s the cross-connected axle cavitates in roll: named, not -464 kN
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("cavitates (roll)"), "{err}");
}

/// `hydronet completions SHELL` prints a script that knows the commands and their options
/// (generated from the clap definitions, so a new command is completed without a copy);
/// an unknown shell is refused with the known ones listed.
#[test]
fn completions_know_every_command() {
    let run = |args: &[&str]| std::process::Command::new(env!("CARGO_BIN_EXE_hydronet")).args(args).output().unwrap();
    for shell in ["bash", "zsh", "fish"] {
        let o = run(&["completions", shell]);
        assert!(o.status.success(), "{shell}: {}", String::from_utf8_lossy(&o.stderr));
        let script = String::from_utf8_lossy(&o.stdout);
        for word in ["simulate", "diagnose", "characterize", "road", "write-model", "template", "interconnected"] {
            assert!(script.contains(word), "{shell} completion lacks `{word}`");
        }
    }
    let o = run(&["completions", "tcsh"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("bash"));
}

/// `--help` explains how quantities are written (issue 19), and no argument is listed
/// without its help text.
#[test]
fn help_explains_quantities_and_every_argument() {
    let run = |args: &[&str]| {
        String::from_utf8_lossy(
            &std::process::Command::new(env!("CARGO_BIN_EXE_hydronet")).args(args).output().unwrap().stdout,
        )
        .into_owned()
    };
    let top = run(&["--help"]);
    assert!(top.contains("125 bar") && top.contains("wrong dimension"), "{top}");
    for c in ["validate", "solve", "simulate", "explain", "characterize", "sweep", "diagnose", "import"] {
        let help = run(&[c, "--help"]);
        let args: Vec<&str> = help
            .lines()
            .skip_while(|l| !l.starts_with("Arguments:"))
            .skip(1)
            .take_while(|l| l.starts_with("  "))
            .collect();
        for a in args {
            assert!(
                a.trim().split_once("  ").is_some_and(|(_, text)| !text.trim().is_empty()),
                "`hydronet {c}`: argument without help: `{a}`"
            );
        }
        for l in help.lines().filter(|l| l.trim_start().starts_with("-o, --output")) {
            assert!(
                l.trim().split_once("  ").is_some_and(|(_, text)| !text.trim().is_empty()),
                "`hydronet {c}`: -o without help"
            );
        }
    }
}
