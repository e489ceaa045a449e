//! The `hstmm` command line (clap). Exit codes: 0 success, 1 usage error, 2 bad input.

/// `println!` that does not panic when stdout is closed (`hstmm info x | head`).
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout().lock(), $($arg)*);
    }};
}

mod convert;
mod demo;
mod features;
mod info;
mod morph;
mod parse;
mod retarget;
mod segment;

use std::ffi::OsString;
use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "hstmm",
    version,
    about = "Hierarchical spatio-temporal morphable models of motion capture"
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Print what a motion file holds: format, frames, rate, duration, points, units, gaps.
    Info(info::InfoArgs),
    /// Write the built-in demos (walking styles, kata skill levels, two writers) as files.
    Demo(demo::DemoArgs),
    /// Convert a motion file to TRC, CSV or BVH.
    Convert(convert::ConvertArgs),
    /// List the key features (zero-velocity points) of a recording's κ (section 2.1).
    Features(features::FeaturesArgs),
    /// Find a template's primitives in a sequence (section 2.2).
    Segment(segment::SegmentArgs),
    /// Morph prototypes, whole or primitive by primitive (sections 2.3-2.4).
    Morph(morph::MorphArgs),
    /// Retarget a pen path onto the PA-10 robot arm (section 5.2).
    Retarget(retarget::RetargetArgs),
}

/// Parses `args` (including the program name) and runs the command.
pub fn run(args: impl IntoIterator<Item = OsString>) -> ExitCode {
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let result = match cli.command {
        Some(Command::Info(args)) => info::run(&args),
        Some(Command::Convert(args)) => convert::run(&args),
        Some(Command::Demo(args)) => demo::run(&args),
        Some(Command::Features(args)) => features::run(&args),
        Some(Command::Segment(args)) => segment::run(&args),
        Some(Command::Morph(args)) => morph::run(&args),
        Some(Command::Retarget(args)) => retarget::run(&args),
        None => {
            // The editor arrives with the `gui` feature's viewer; until then, the help.
            let _ = Cli::command().print_help();
            say!();
            Ok(())
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::from(2)
        }
    }
}
