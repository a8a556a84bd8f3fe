//! The `hydronet` binary: the command line over the `hydronet` library.
//!
//! The binary is the command-line code and nothing else: `cli` parses the arguments (clap,
//! quantities through their value parsers), checks and prepares the outputs, makes the library
//! call of each command and prints its result. Everything a test or the Python package would
//! want to call lives in the library (`hydronet::...`), never here.

mod cli;

fn main() -> std::process::ExitCode {
    // Rust ignores SIGPIPE, so that a write to a closed pipe returns an error, which
    // `println!` turns into a panic: `hydronet schema | head -c 10` ended with exit 101 and a
    // backtrace. With the default action the process ends quietly, as a shell tool does (the
    // shell reports 141). Outputs are files written through temporaries that are complete or
    // absent, and nothing is printed while one is open, so ending here leaves no debris.
    #[cfg(unix)]
    // SAFETY: called first in `main`, before any other thread exists; `signal` with SIG_DFL
    // installs no handler code.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    cli::main()
}
