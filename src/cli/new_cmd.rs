//! `hydronet new circuit|vehicle NAME [-o DIR]`: printing over [`crate::templates`].

use clap::Subcommand;
use std::path::PathBuf;

#[derive(Subcommand, Debug)]
pub enum NewCommand {
    /// A suspension corner circuit: cylinder, accumulator, orifice/check-valve damper.
    Circuit {
        /// Circuit name (also the file name, NAME.yaml).
        name: String,
        /// Output folder.
        #[arg(short = 'o', long = "output", default_value = ".")]
        output: PathBuf,
    },
    /// A vehicle: NAME.yaml and NAME/ with the chassis, both axles (McPherson front, double
    /// wishbones rear), the fuel and two corner circuits.
    Vehicle {
        /// Vehicle name (also the file name, NAME.yaml).
        name: String,
        /// Output folder.
        #[arg(short = 'o', long = "output", default_value = ".")]
        output: PathBuf,
    },
}

pub fn run(cmd: NewCommand) -> Result<(), String> {
    let (what, name, dir, files) = match cmd {
        NewCommand::Circuit { name, output } => ("circuit", name.clone(), output, crate::templates::circuit_files(&name)?),
        NewCommand::Vehicle { name, output } => ("vehicle", name.clone(), output, crate::templates::vehicle_files(&name)?),
    };
    let written = crate::templates::write_new(&dir, &files)?;
    println!("new {what} `{name}`: wrote {} file(s)", written.len());
    for p in &written {
        println!("  {}", p.display());
    }
    println!("next: hydronet validate {}", written[0].display());
    Ok(())
}
