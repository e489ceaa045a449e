//! The `hstmm` command: the editor (with no arguments) and the scripting CLI.

use std::process::ExitCode;

fn main() -> ExitCode {
    hstmm::cli::run(std::env::args_os())
}
