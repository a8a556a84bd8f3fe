//! The test layout (issue 18): with `autotests = false` a test file that no crate includes
//! would silently never run. Every `tests/*.rs` file is either a crate of its own in
//! Cargo.toml (`[[test]] path = ...`) or a module of one of those crates
//! (`#[path = "FILE.rs"]`), and exactly one.

mod common;

#[test]
fn every_test_file_is_compiled_exactly_once() {
    let root = common::root();
    let cargo = std::fs::read_to_string(root.join("Cargo.toml")).unwrap();
    let crates: Vec<String> = cargo
        .lines()
        .filter_map(|l| l.trim().strip_prefix("path = \"tests/"))
        .map(|p| p.trim_end_matches('"').to_string())
        .collect();
    assert!(crates.len() >= 4, "{crates:?}");
    let mut included: Vec<String> = Vec::new();
    for c in &crates {
        let text = std::fs::read_to_string(root.join("tests").join(c)).unwrap_or_else(|e| panic!("tests/{c}: {e}"));
        included.extend(
            text.lines()
                .filter_map(|l| l.trim().strip_prefix("#[path = \""))
                .map(|p| p.trim_end_matches("\"]").to_string()),
        );
    }
    let mut missing = Vec::new();
    for entry in std::fs::read_dir(root.join("tests")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().to_string();
        if !name.ends_with(".rs") {
            continue;
        }
        let n = crates.iter().filter(|c| **c == name).count() + included.iter().filter(|c| **c == name).count();
        if n != 1 {
            missing.push(format!("tests/{name} is compiled {n} times"));
        }
    }
    assert!(missing.is_empty(), "{}: list each test file once, as a module of a crate in tests/*.rs (`#[path = \"FILE.rs\"] mod FILE;`) or as a [[test]] in Cargo.toml", missing.join("; "));
}
