//! The extension module is built by the workspace's test build.
//!
//! `.ci/run` runs `cargo test --release --locked --workspace`, which compiles this target and
//! with it the package's library, whose `cdylib` is the Python extension module
//! (`lib_hydronet.so`). The CI stages that file into the `hydronet` package and runs pytest on
//! it, instead of building the wheel with maturin: maturin would compile hydronet a second time
//! with another feature resolution of its dependencies (about 2.5 minutes of the CI's budget).
//! This check fails if the build stops producing the module the CI stages.

use std::path::PathBuf;

fn main() {
    // the test executable sits in target/<profile>/deps, beside the library's artifacts
    let exe = std::env::current_exe().expect("the test executable's path");
    let deps = exe.parent().map(PathBuf::from).expect("the test executable's folder");
    let module = deps.join(format!("{}_hydronet{}", std::env::consts::DLL_PREFIX, std::env::consts::DLL_SUFFIX));
    assert!(
        module.is_file(),
        "the extension module {} was not built by this test build (python/Cargo.toml must keep crate-type cdylib)",
        module.display()
    );
    println!("extension module built: {}", module.display());
}
