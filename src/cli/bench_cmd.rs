//! `hydronet bench fit|replay`: printing over `crate::bench`.
use super::BenchCommand;

pub fn run(cmd: BenchCommand) -> Result<(), String> {
    match cmd {
        BenchCommand::Fit { .. } | BenchCommand::Replay { .. } => Err("bench commands: not wired yet".into()),
    }
}
