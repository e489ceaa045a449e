//! The `hstmm` command line (clap). Exit codes: 0 success, 2 bad input (arguments, files,
//! values; see [`error::CliError`]), 1 a failure that does not depend on the input.

/// `println!` that does not panic when stdout is closed (`hstmm info x | head`); a command run
/// in-process ([`embedded`]) keeps the line instead.
macro_rules! say {
    () => {
        say!("")
    };
    ($($arg:tt)*) => {{
        let line = format!($($arg)*);
        if !$crate::cli::embedded::captured_line(&line) {
            use std::io::Write as _;
            let _ = writeln!(std::io::stdout().lock(), "{line}");
        }
    }};
}

/// Prints `value` as one line of JSON.
fn print_json(value: &impl serde::Serialize) -> Result<(), error::CliError> {
    let text =
        serde_json::to_string(value).map_err(|e| error::CliError::Internal(e.to_string()))?;
    say!("{text}");
    Ok(())
}

mod convert;
mod demo;
pub mod embedded;
pub mod error;
mod estimate;
mod features;
mod info;
mod morph;
mod parse;
mod quality;
mod retarget;
mod segment;
mod spot;

use std::ffi::OsString;
use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "hstmm",
    version,
    about = "Hierarchical spatio-temporal morphable models of motion capture",
    override_usage = "hstmm [FILE | demo:NAME | PROJECT.json]...   (the editor)\n       hstmm --present FILE... | demo:NAME | PROJECT.json   (presentation mode)\n       hstmm <COMMAND> [ARGS]...",
    after_help = "Without a command, hstmm opens the editor: on its built-in demo, or on the motion \
                  files, project (.json) or built-in demos (demo:walking, demo:kata, \
                  demo:handwriting, demo:large) given."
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
    /// Convert a motion file to TRC, CSV, BVH or glTF.
    Convert(convert::ConvertArgs),
    /// List the key features (zero-velocity points) of a recording's κ (section 2.1).
    Features(features::FeaturesArgs),
    /// Find a template's primitives in a sequence (section 2.2).
    Segment(segment::SegmentArgs),
    /// Morph prototypes, whole or primitive by primitive (sections 2.3-2.4).
    Morph(morph::MorphArgs),
    /// Retarget a pen path onto the PA-10 robot arm (section 5.2).
    Retarget(retarget::RetargetArgs),
    /// Estimate where performances lie between the prototypes, primitive by primitive
    /// (analysis by synthesis: style or skill).
    Estimate(estimate::EstimateArgs),
    /// Measure what makes a motion usable: foot skate, floor penetration, bone lengths, path.
    Quality(quality::QualityArgs),
}

/// Parses `args` (including the program name) and runs the command: no arguments, or files
/// that are not a command, open the editor (feature `gui`).
pub fn run(args: impl IntoIterator<Item = OsString>) -> ExitCode {
    let mut args: Vec<OsString> = args.into_iter().collect();
    // `hstmm --present FILE | demo:NAME | PROJECT.json`: the editor in presentation mode.
    let present = args.get(1).is_some_and(|a| a == "--present");
    if present {
        args.remove(1);
        if args.len() <= 1 {
            eprintln!(
                "error: --present needs a project, files or demo:NAME (hstmm --present demo:kata)"
            );
            return ExitCode::from(2);
        }
    }
    let first = args.get(1).and_then(|a| a.to_str()).unwrap_or("");
    let is_command = Cli::command()
        .get_subcommands()
        .any(|c| c.get_name() == first)
        || first.starts_with('-');
    if args.len() <= 1 || !is_command {
        // Every word must be a file or a demo before the editor (and the display) is touched.
        if let Some(word) = args.iter().skip(1).find(|a| !opens_in_editor(a)) {
            let word = word.to_string_lossy();
            let hint = nearest_command(&word)
                .map(|c| format!("; did you mean `hstmm {c}`?"))
                .unwrap_or_default();
            eprintln!(
                "error: {word:?} is neither a command nor an existing file or demo:NAME{hint} \
                 (hstmm --help lists the commands)"
            );
            return ExitCode::from(2);
        }
        return editor(
            args.iter().skip(1).map(std::path::PathBuf::from).collect(),
            present,
        );
    }
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            // A usage error is bad input; --help and --version are not errors.
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    if cli.command.is_none() {
        return editor(Vec::new(), false);
    }
    match dispatch(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

/// Parses a command line for [`embedded::run`]: usage errors and `--help` are errors there.
fn parse_command(args: Vec<OsString>) -> Result<Cli, error::CliError> {
    Cli::try_parse_from(args).map_err(|e| error::CliError::BadInput(e.render().to_string()))
}

/// Runs the parsed command (the editor is not one).
fn dispatch(cli: Cli) -> Result<(), error::CliError> {
    match cli.command {
        Some(Command::Info(args)) => info::run(&args),
        Some(Command::Convert(args)) => convert::run(&args),
        Some(Command::Demo(args)) => demo::run(&args),
        Some(Command::Features(args)) => features::run(&args),
        Some(Command::Segment(args)) if args.all => spot::run(&args),
        Some(Command::Segment(args)) => segment::run(&args),
        Some(Command::Morph(args)) => morph::run(&args),
        Some(Command::Retarget(args)) => retarget::run(&args),
        Some(Command::Estimate(args)) => estimate::run(&args),
        Some(Command::Quality(args)) => quality::run(&args),
        None => Err("no command: the editor does not run in-process".into()),
    }
}

/// Whether `word` is something the editor opens: an existing file, or `demo:NAME`.
fn opens_in_editor(word: &OsString) -> bool {
    word.to_str().is_some_and(|w| w.starts_with("demo:")) || std::path::Path::new(word).exists()
}

/// The command nearest to `word` by edit distance, when it is close (a typo).
fn nearest_command(word: &str) -> Option<String> {
    let distance = |a: &str, b: &str| -> usize {
        let b: Vec<char> = b.chars().collect();
        let mut row: Vec<usize> = (0..=b.len()).collect();
        for (i, ca) in a.chars().enumerate() {
            let mut previous = row[0];
            row[0] = i + 1;
            for (j, cb) in b.iter().enumerate() {
                let substitution = previous + usize::from(ca != *cb);
                previous = row[j + 1];
                row[j + 1] = substitution.min(row[j] + 1).min(row[j + 1] + 1);
            }
        }
        row[b.len()]
    };
    Cli::command()
        .get_subcommands()
        .map(|c| c.get_name().to_string())
        .filter(|c| c != "help")
        .map(|c| (distance(word, &c), c))
        .filter(|(d, c)| *d <= 2.max(c.len() / 3))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

#[cfg(feature = "gui")]
fn editor(files: Vec<std::path::PathBuf>, present: bool) -> ExitCode {
    match crate::app::run(files, present) {
        Ok(()) => ExitCode::SUCCESS,
        // No display, no GPU: the machine, not the input.
        Err(e) => {
            eprintln!("error: the editor could not start: {e}");
            ExitCode::from(1)
        }
    }
}

/// Without the `gui` feature there is no editor: the help, and files are an error.
#[cfg(not(feature = "gui"))]
fn editor(files: Vec<std::path::PathBuf>, _present: bool) -> ExitCode {
    let _ = Cli::command().print_help();
    say!();
    if files.is_empty() {
        ExitCode::SUCCESS
    } else {
        eprintln!("error: this hstmm was built without the editor (feature gui); use a command");
        ExitCode::from(1)
    }
}
