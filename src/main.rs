//! The `hydronet` binary: a thin shell over `hydronet::cli`.
fn main() -> std::process::ExitCode {
    hydronet::cli::main()
}
