//! `hydronet new circuit|vehicle NAME [-o DIR] [--template corner|interconnected]`: printing over [`hydronet::templates`].

use clap::Subcommand;
use std::path::PathBuf;

#[derive(Subcommand, Debug)]
pub enum NewCommand {
    /// A circuit: by default a suspension corner (cylinder, accumulator, orifice/check-valve
    /// damper); `--template interconnected` an axle of two cross-connected struts.
    Circuit {
        /// Circuit name (also the file name, NAME.yaml).
        name: String,
        /// `corner` (one independent corner) or `interconnected` (two struts, each rod chamber
        /// on the other side's accumulator: heave and roll stiffness differ, docs/format.md).
        #[arg(long = "template", value_enum, default_value_t = Template::Corner)]
        template: Template,
        /// Output folder.
        #[arg(short = 'o', long = "output", default_value = ".")]
        output: PathBuf,
    },
    /// A vehicle: NAME.yaml with its chassis, both axles (McPherson front, double wishbones
    /// rear), the fuel and two corner circuits in NAME/ beside it, or, with `-o DIR`, all in DIR.
    Vehicle {
        /// Vehicle name (also the file name, NAME.yaml).
        name: String,
        /// The vehicle's folder: NAME.yaml and its subsystem files are written into it
        /// [default: NAME.yaml here and the subsystem files in NAME/].
        #[arg(short = 'o', long = "output")]
        output: Option<PathBuf>,
    },
}

/// The `--template` of `new circuit` (clap's view of [`hydronet::templates::CircuitTemplate`]).
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Template {
    /// One independent suspension corner.
    Corner,
    /// Two cross-connected struts (an axle with roll stiffness above its heave stiffness).
    Interconnected,
}

pub fn run(cmd: NewCommand) -> Result<(), String> {
    let (what, name, dir, files) = match cmd {
        NewCommand::Circuit { name, output, template } => {
            let t = match template {
                Template::Corner => hydronet::templates::CircuitTemplate::Corner,
                Template::Interconnected => hydronet::templates::CircuitTemplate::Interconnected,
            };
            ("circuit", name.clone(), output, hydronet::templates::circuit_files_from(&name, t)?)
        }
        NewCommand::Vehicle { name, output: Some(dir) } => {
            ("vehicle", name.clone(), dir, hydronet::templates::vehicle_files_in(&name, false)?)
        }
        NewCommand::Vehicle { name, output: None } => {
            ("vehicle", name.clone(), PathBuf::from("."), hydronet::templates::vehicle_files(&name)?)
        }
    };
    let written = hydronet::templates::write_new(&dir, &files)?;
    println!("new {what} `{name}`: wrote {} file(s)", written.len());
    for p in &written {
        println!("  {}", p.display());
    }
    println!("next: hydronet validate {}", written[0].display());
    Ok(())
}
