//! Errors of the readers and writers.
//!
//! A reader works on bytes and reports a [`FormatError`]: where in the input (a line for text
//! formats, a byte offset for binary ones) and what went wrong. [`read_file`](super::read_file)
//! wraps it into a [`ReadError`] that also names the file, so that every message a user sees says
//! which file, where, and why, on one line.

use std::fmt;
use std::path::PathBuf;

/// Where in an input a problem was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// The input as a whole (an empty file, a missing section).
    Whole,
    /// A 1-based line of a text format.
    Line(usize),
    /// A byte offset into a binary format.
    Byte(u64),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Whole => Ok(()),
            Location::Line(line) => write!(f, "line {line}: "),
            Location::Byte(offset) => write!(f, "byte {offset}: "),
        }
    }
}

/// One way a file's content can be wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FormatErrorKind {
    #[error("the file is empty")]
    Empty,
    #[error("the file ended early: expected {expected}")]
    UnexpectedEnd { expected: String },
    #[error("expected {expected}, found {found:?}")]
    Unexpected { expected: String, found: String },
    #[error("{field}: {text:?} is not a number")]
    BadNumber { field: String, text: String },
    #[error("{field}: {text:?} is not a finite number")]
    NonFinite { field: String, text: String },
    #[error("{what}: the header declares {declared} but the file holds {found}")]
    CountMismatch {
        what: String,
        declared: u64,
        found: u64,
    },
    #[error("{what}: {count} is more than this reader accepts ({limit})")]
    TooMany {
        what: String,
        count: u64,
        limit: u64,
    },
    #[error("{what}: {value} is out of range ({range})")]
    OutOfRange {
        what: String,
        value: String,
        range: String,
    },
    #[error("time goes backwards: {current_s} s after {previous_s} s")]
    TimeNotIncreasing { previous_s: f64, current_s: f64 },
    #[error("{what} is missing")]
    Missing { what: String },
    #[error("unsupported: {what}")]
    Unsupported { what: String },
    #[error("{what}")]
    Invalid { what: String },
    /// What the file holds is no valid motion (the readers check before they build one).
    #[error(transparent)]
    Motion(#[from] crate::motion::MotionError),
}

/// A problem with a file's content, without the file's name.
#[derive(Debug, Clone, PartialEq)]
pub struct FormatError {
    pub location: Location,
    pub kind: FormatErrorKind,
}

impl FormatError {
    pub fn new(location: Location, kind: FormatErrorKind) -> Self {
        Self { location, kind }
    }
    pub fn at_line(line: usize, kind: FormatErrorKind) -> Self {
        Self::new(Location::Line(line), kind)
    }
    pub fn at_byte(offset: u64, kind: FormatErrorKind) -> Self {
        Self::new(Location::Byte(offset), kind)
    }
    pub fn whole(kind: FormatErrorKind) -> Self {
        Self::new(Location::Whole, kind)
    }
}

impl fmt::Display for FormatError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", self.location, self.kind)
    }
}

impl std::error::Error for FormatError {}

impl From<crate::motion::MotionError> for FormatError {
    fn from(e: crate::motion::MotionError) -> Self {
        Self::whole(e.into())
    }
}

/// A file that could not be read, with the reason.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: is a directory, not a motion file", path.display())]
    IsDirectory { path: PathBuf },
    #[error("{}: {size_bytes} bytes is larger than the {limit_bytes}-byte limit for a motion file", path.display())]
    TooLarge {
        path: PathBuf,
        size_bytes: u64,
        limit_bytes: u64,
    },
    #[error("{}: unknown format (expected BVH, C3D, TRC, CSV or UNIPEN; {hint})", path.display())]
    UnknownFormat { path: PathBuf, hint: String },
    #[error("{} ({format}): {error}", path.display())]
    Format {
        path: PathBuf,
        format: super::Format,
        error: FormatError,
    },
}

/// A motion that could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {format}: {reason}")]
    Unsupported {
        format: super::Format,
        reason: String,
    },
    #[error(
        "unknown output format for {} (use .trc, .csv, .bvh, .gltf or .glb)",
        path.display()
    )]
    UnknownExtension { path: PathBuf },
    #[error("cannot write {name:?} as glTF: {reason}")]
    Gltf { name: String, reason: String },
    #[error("refusing to write {name:?}: it has {frames} frame(s), a motion needs at least 2")]
    TooFewFrames { name: String, frames: usize },
}
