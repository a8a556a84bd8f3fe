//! Helpers shared by the integration tests.
#![allow(dead_code)]

pub mod alloc;

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// A fresh directory under the system temp dir for one test. Several test modules share a
/// process (tests/physics.rs and the other crates each include many files, each with its own
/// copy of this module and its counter), so the directory is claimed with `create_dir`, which
/// fails if it exists: two tests never get the same one.
pub fn temp_dir(tag: &str) -> PathBuf {
    let base = std::env::temp_dir();
    loop {
        let n = COUNTER.fetch_add(1, Ordering::SeqCst);
        let d = base.join(format!("hydronet-test-{}-{tag}-{n}", std::process::id()));
        match std::fs::create_dir(&d) {
            Ok(()) => return d,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => panic!("cannot create {}: {e}", d.display()),
        }
    }
}

/// Write `text` to `dir/name` and return the path.
pub fn write(dir: &std::path::Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// The project root (for shipped networks and components).
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}
