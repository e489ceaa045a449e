//! The commands run in-process for a host program (the Python package in `python/`): the same
//! parsing, checks, computation and JSON as `hstmm` in a shell, with inputs that may come from
//! memory (`memory:N` in place of a file name names the N-th motion given), every line the
//! command prints and every motion it writes captured instead of printed, and no progress bar.
//! One path for both, so a host's numbers are the command's numbers.

use std::ffi::OsString;
use std::path::Path;
use std::sync::{Mutex, MutexGuard, PoisonError};

use super::error::CliError;
use crate::formats::{write_file, Format, OutputFormat};
use crate::motion::Motion;

/// The prefix of a file name that names a motion given in memory.
pub const MEMORY_PREFIX: &str = "memory:";

/// What an in-process command produced.
#[derive(Debug, Default)]
pub struct Outcome {
    /// Every line the command printed (with `--json`/`--jsonl`, one JSON document each).
    pub lines: Vec<String>,
    /// What it would have said on stderr (batch summaries).
    pub notes: Vec<String>,
    /// Every motion it wrote, with the name it was written to (`memory:...` ones were not
    /// written anywhere).
    pub results: Vec<(String, Motion)>,
}

struct Capture {
    inputs: Vec<Motion>,
    outcome: Outcome,
}

/// The capture of the command running in-process, if one is.
static ACTIVE: Mutex<Option<Capture>> = Mutex::new(None);
/// In-process commands run one at a time (their capture is process-wide: workers read inputs).
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn active() -> MutexGuard<'static, Option<Capture>> {
    ACTIVE.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Ends the capture however the command ends (an error, or a panic a host catches).
struct EndCapture;

impl Drop for EndCapture {
    fn drop(&mut self) {
        active().take();
    }
}

/// Runs the command line `args` (without the program name, e.g. `["morph", "memory:0",
/// "memory:1", "--weights", "0.5,0.5", "--out", "memory:result", "--json"]`) in-process.
pub fn run(args: Vec<OsString>, inputs: Vec<Motion>) -> Result<Outcome, CliError> {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(PoisonError::into_inner);
    *active() = Some(Capture {
        inputs,
        outcome: Outcome::default(),
    });
    let end = EndCapture;
    let mut argv = vec![OsString::from("hstmm")];
    argv.extend(args);
    let result = super::parse_command(argv).and_then(super::dispatch);
    let outcome = active().take().map(|c| c.outcome).unwrap_or_default();
    drop(end);
    result.map(|()| outcome)
}

/// Whether a command is running in-process.
pub(super) fn is_active() -> bool {
    active().is_some()
}

/// Keeps a printed line when a command runs in-process; `false` (print it) otherwise.
pub(super) fn captured_line(line: &str) -> bool {
    match active().as_mut() {
        Some(c) => {
            c.outcome.lines.push(line.to_string());
            true
        }
        None => false,
    }
}

/// A note for stderr: kept when in-process, else printed there.
pub(super) fn note(text: &str) {
    match active().as_mut() {
        Some(c) => c.outcome.notes.push(text.to_string()),
        None => eprintln!("{text}"),
    }
}

/// The motion a `memory:N` name stands for, when a command runs in-process; `None` for any
/// other name (a file to read).
pub(super) fn input(path: &Path) -> Option<Result<(Format, Motion), CliError>> {
    let text = path.to_str()?;
    let index = text.strip_prefix(MEMORY_PREFIX)?;
    let guard = active();
    let capture = guard.as_ref()?;
    Some(
        index
            .parse::<usize>()
            .ok()
            .and_then(|k| capture.inputs.get(k))
            .map(|m| (Format::Csv, m.clone()))
            .ok_or_else(|| {
                CliError::BadInput(format!(
                    "{text}: no such motion in memory ({} given)",
                    capture.inputs.len()
                ))
            }),
    )
}

/// Writes a command's result to `path` by its extension; in-process the motion is also kept,
/// and a `memory:...` name is only kept (`Ok(None)`: no format, nothing written).
pub(super) fn write_output(motion: &Motion, path: &Path) -> Result<Option<OutputFormat>, CliError> {
    let name = path.to_string_lossy().into_owned();
    let in_memory = name.starts_with(MEMORY_PREFIX);
    let written = if in_memory && is_active() {
        None
    } else {
        Some(write_file(motion, path)?)
    };
    if let Some(c) = active().as_mut() {
        c.outcome.results.push((name, motion.clone()));
    }
    Ok(written)
}
