//! The command line's one error type, and the exit code each kind maps to: 2 when the input is
//! wrong (arguments, files, values), 1 when something failed that does not depend on the input
//! (writing output to a full disk, a worker thread that died, JSON that could not be printed).

use crate::formats::{ReadError, WriteError};

/// Why a command failed.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// An argument or value that cannot be used (exit 2).
    #[error("{0}")]
    BadInput(String),
    /// A file that could not be read as a motion (exit 2).
    #[error(transparent)]
    Read(#[from] ReadError),
    /// An output that could not be written: an unknown extension or a motion the format cannot
    /// hold is bad input (exit 2); an I/O failure is not (exit 1).
    #[error(transparent)]
    Write(#[from] WriteError),
    /// Something failed that does not depend on the input (exit 1).
    #[error("{0}")]
    Internal(String),
}

impl CliError {
    /// The process's exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::BadInput(_) | Self::Read(_) => 2,
            Self::Write(WriteError::Io { .. }) | Self::Internal(_) => 1,
            Self::Write(_) => 2,
        }
    }
}

/// Messages about the input: most of what a command checks.
impl From<String> for CliError {
    fn from(message: String) -> Self {
        Self::BadInput(message)
    }
}

impl From<&str> for CliError {
    fn from(message: &str) -> Self {
        Self::BadInput(message.to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn input_errors_exit_2_and_internal_ones_1() {
        assert_eq!(CliError::from("bad --cuts".to_string()).exit_code(), 2);
        assert_eq!(CliError::Internal("worker died".into()).exit_code(), 1);
        let io = WriteError::Io {
            path: "/full/disk.trc".into(),
            source: std::io::Error::other("no space left"),
        };
        assert_eq!(CliError::from(io).exit_code(), 1);
        let ext = WriteError::UnknownExtension {
            path: "out.xyz".into(),
        };
        assert_eq!(CliError::from(ext).exit_code(), 2);
        let read = ReadError::IsDirectory { path: "/".into() };
        assert_eq!(CliError::from(read).exit_code(), 2);
    }
}
