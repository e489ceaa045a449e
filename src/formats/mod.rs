//! Motion file formats: BVH, C3D, TRC, CSV and UNIPEN readers; TRC, CSV, BVH and glTF 2.0
//! (`.gltf` + `.bin`, `.glb`) writers.
//!
//! Every reader takes bytes and never panics: a malformed input gives a [`FormatError`] that says
//! where (line or byte) and what. Counts in headers are checked against what the file holds
//! before anything is allocated for them, so a header that claims 4 billion frames in a 1 kB
//! file costs nothing. [`read_file`] adds the file name and detects the format from the content
//! (the extension only breaks ties).

pub mod bvh;
pub mod c3d;
pub mod csv;
pub mod csv_columns;
mod error;
pub mod gltf;
mod text;
pub mod trc;
pub mod unipen;

pub use error::{FormatError, FormatErrorKind, Location, ReadError, WriteError};

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::motion::Motion;

/// The largest file the readers accept.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// A motion file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    Bvh,
    C3d,
    Trc,
    Csv,
    Unipen,
}

impl Format {
    pub fn name(self) -> &'static str {
        match self {
            Self::Bvh => "bvh",
            Self::C3d => "c3d",
            Self::Trc => "trc",
            Self::Csv => "csv",
            Self::Unipen => "unipen",
        }
    }
    /// The format a file extension stands for.
    pub fn from_extension(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "bvh" => Self::Bvh,
            "c3d" => Self::C3d,
            "trc" => Self::Trc,
            "csv" => Self::Csv,
            "dat" | "unp" | "unipen" => Self::Unipen,
            _ => return None,
        })
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name().to_ascii_uppercase())
    }
}

/// A length unit a file may use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum LengthUnit {
    Metre,
    Centimetre,
    Millimetre,
    Inch,
    /// The CMU motion-capture database's BVH unit, 1/0.45 inch (0.05644 m).
    CmuUnit,
}

impl LengthUnit {
    /// Every unit, smallest first.
    pub const ALL: [LengthUnit; 5] = [
        Self::Millimetre,
        Self::Centimetre,
        Self::Inch,
        Self::CmuUnit,
        Self::Metre,
    ];
    pub fn metres(self) -> f64 {
        match self {
            Self::Metre => 1.0,
            Self::Centimetre => 0.01,
            Self::Millimetre => 0.001,
            Self::Inch => 0.0254,
            Self::CmuUnit => 0.0254 / 0.45,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Self::Metre => "m",
            Self::Centimetre => "cm",
            Self::Millimetre => "mm",
            Self::Inch => "in",
            Self::CmuUnit => "cmu",
        }
    }
    /// Parses "mm", "cm", "m", "in", "meters", ... (case-insensitive).
    pub fn parse(text: &str) -> Option<Self> {
        Some(match text.trim().to_ascii_lowercase().as_str() {
            "m" | "meter" | "meters" | "metre" | "metres" => Self::Metre,
            "cm" | "centimeter" | "centimeters" | "centimetre" | "centimetres" => Self::Centimetre,
            "mm" | "millimeter" | "millimeters" | "millimetre" | "millimetres" => Self::Millimetre,
            "in" | "inch" | "inches" => Self::Inch,
            "cmu" | "1/0.45in" | "1/0.45 in" => Self::CmuUnit,
            _ => return None,
        })
    }
}

/// Choices a reader cannot make from the file alone.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadOptions {
    /// BVH length unit (BVH files do not state it); `None` guesses from the figure's size.
    pub bvh_units: Option<LengthUnit>,
    /// Folders to look in for UNIPEN `.INCLUDE` files besides the including file's ancestors.
    pub unipen_include_dirs: Vec<PathBuf>,
    /// The column layout of CSV files that do not follow the documented one.
    pub csv_columns: Option<csv_columns::ColumnMapping>,
    /// The up axis, instead of BVH's convention and the one C3D, TRC and CSV data decide
    /// ([`crate::motion::up`]).
    pub up: Option<crate::motion::UpAxis>,
}

/// Guesses the format from the first bytes, then from the extension.
pub fn detect(bytes: &[u8], path: &Path) -> Option<Format> {
    let by_ext = Format::from_extension(path);
    // C3D: byte 1 is 0x50 and byte 0 points to the parameter block.
    if bytes.len() >= 512 && bytes[1] == 0x50 && bytes[0] >= 1 {
        return Some(Format::C3d);
    }
    if by_ext == Some(Format::C3d) {
        return Some(Format::C3d);
    }
    let head = text::decode(&bytes[..bytes.len().min(4096)]);
    let first = head
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty())
        .unwrap_or("");
    let first_upper = first.to_ascii_uppercase();
    if first_upper.starts_with("HIERARCHY") {
        return Some(Format::Bvh);
    }
    if first_upper.starts_with("PATHFILETYPE") {
        return Some(Format::Trc);
    }
    if first.starts_with('.') && unipen::looks_like_unipen(&head) {
        return Some(Format::Unipen);
    }
    if by_ext.is_some() {
        return by_ext;
    }
    if first.contains(',') && first_upper.starts_with("TIME") {
        return Some(Format::Csv);
    }
    None
}

/// Reads bytes in a known format. `name` becomes the motion's name; `path` (where known) lets
/// UNIPEN follow `.INCLUDE`.
pub fn read_bytes(
    bytes: &[u8],
    format: Format,
    name: &str,
    path: Option<&Path>,
    options: &ReadOptions,
) -> Result<Motion, FormatError> {
    if bytes.is_empty() {
        return Err(FormatError::whole(FormatErrorKind::Empty));
    }
    let mut motion = match format {
        Format::Bvh => bvh::read(bytes, name, options),
        Format::C3d => c3d::read(bytes, name),
        Format::Trc => trc::read(bytes, name),
        Format::Csv => match &options.csv_columns {
            Some(mapping) => csv_columns::read(bytes, name, mapping),
            None => csv::read(bytes, name),
        },
        Format::Unipen => unipen::read(bytes, name, path, options),
    }?;
    motion.up_axis = up_axis(format, &motion, options.up);
    Ok(motion)
}

/// The up axis of a motion read from `format`: `asked`, else Y for BVH (convention) and pen
/// data (the page's y), else what the data decides, else what the reader took.
pub fn up_axis(
    format: Format,
    motion: &Motion,
    asked: Option<crate::motion::UpAxis>,
) -> crate::motion::UpAxis {
    if let Some(up) = asked {
        return up;
    }
    if format == Format::Bvh || format == Format::Unipen || motion.pen_down().is_some() {
        return motion.up_axis;
    }
    crate::motion::up::from_data(motion)
        .axis
        .unwrap_or(motion.up_axis)
}

/// Reads the whole file (bounded by [`MAX_FILE_BYTES`]).
pub(crate) fn read_bounded(path: &Path) -> Result<Vec<u8>, ReadError> {
    read_bounded_counting(path, &mut |_| {})
}

/// Reads the whole file (bounded by [`MAX_FILE_BYTES`]) in chunks, telling `bytes_in` how
/// many bytes are in so far.
fn read_bounded_counting(path: &Path, bytes_in: &mut dyn FnMut(u64)) -> Result<Vec<u8>, ReadError> {
    let io = |source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.is_dir() {
        return Err(ReadError::IsDirectory {
            path: path.to_path_buf(),
        });
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(ReadError::TooLarge {
            path: path.to_path_buf(),
            size_bytes: meta.len(),
            limit_bytes: MAX_FILE_BYTES,
        });
    }
    use std::io::Read;
    const CHUNK: usize = 4 << 20;
    let mut file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    loop {
        let before = bytes.len();
        let got = (&mut file)
            .take(CHUNK as u64)
            .read_to_end(&mut bytes)
            .map_err(io)?;
        if bytes.len() as u64 > MAX_FILE_BYTES {
            return Err(ReadError::TooLarge {
                path: path.to_path_buf(),
                size_bytes: bytes.len() as u64,
                limit_bytes: MAX_FILE_BYTES,
            });
        }
        bytes_in(bytes.len() as u64);
        if got == 0 || bytes.len() == before {
            break;
        }
    }
    Ok(bytes)
}

/// Reads a motion file of any supported format, with default options.
pub fn read_file(path: &Path) -> Result<(Format, Motion), ReadError> {
    read_file_with(path, &ReadOptions::default())
}

/// Reads a motion file of any supported format.
pub fn read_file_with(path: &Path, options: &ReadOptions) -> Result<(Format, Motion), ReadError> {
    read_file_counting(path, options, &mut |_| {})
}

/// [`read_file_with`] that tells `bytes_in` how many bytes of the file are in so far (a
/// progress bar); parsing follows the last call.
pub fn read_file_counting(
    path: &Path,
    options: &ReadOptions,
    bytes_in: &mut dyn FnMut(u64),
) -> Result<(Format, Motion), ReadError> {
    let bytes = read_bounded_counting(path, bytes_in)?;
    let format = if bytes.is_empty() {
        Format::from_extension(path)
    } else if options.csv_columns.is_some() {
        // A column mapping says what the file is.
        Some(Format::Csv)
    } else {
        detect(&bytes, path)
    };
    let Some(format) = format else {
        return Err(ReadError::UnknownFormat {
            path: path.to_path_buf(),
            hint: if bytes.is_empty() {
                "the file is empty".into()
            } else {
                "the content matches none of them and the extension is not known".into()
            },
        });
    };
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "motion".into());
    let motion = read_bytes(&bytes, format, &name, Some(path), options).map_err(|error| {
        ReadError::Format {
            path: path.to_path_buf(),
            format,
            error,
        }
    })?;
    Ok((format, motion))
}

/// Serialises a motion in `format` (TRC and CSV: any motion; BVH: motions with a hierarchy).
pub fn write_string(motion: &Motion, format: Format) -> Result<String, WriteError> {
    check_frames(motion)?;
    match format {
        Format::Trc => Ok(trc::write(motion)),
        Format::Csv => Ok(csv::write(motion)),
        Format::Bvh => {
            bvh::write(motion).map_err(|reason| WriteError::Unsupported { format, reason })
        }
        Format::C3d | Format::Unipen => Err(WriteError::Unsupported {
            format,
            reason: "only TRC, CSV and BVH can be written".into(),
        }),
    }
}

/// A format results can be written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum OutputFormat {
    Trc,
    Csv,
    Bvh,
    /// glTF 2.0 JSON with its buffer in a `.bin` file beside it.
    Gltf,
    /// glTF 2.0 binary: JSON and buffer in one file.
    Glb,
}

impl OutputFormat {
    /// The extensions [`write_file`] knows, one per format.
    pub const EXTENSIONS: [&'static str; 5] = ["trc", "csv", "bvh", "gltf", "glb"];

    /// The format an output file's extension names.
    pub fn from_extension(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Some(match ext.as_str() {
            "trc" => Self::Trc,
            "csv" => Self::Csv,
            "bvh" => Self::Bvh,
            "gltf" => Self::Gltf,
            "glb" => Self::Glb,
            _ => return None,
        })
    }
}

impl fmt::Display for OutputFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Trc => "TRC",
            Self::Csv => "CSV",
            Self::Bvh => "BVH",
            Self::Gltf => "glTF",
            Self::Glb => "GLB",
        })
    }
}

/// Writes a motion to `path` in the format its extension names (`.trc`, `.csv`, `.bvh`,
/// `.gltf`, `.glb`), through a temporary file in the same folder and a rename, so that a crash
/// never leaves a half-written file. A `.gltf` file's buffer goes to the `.bin` file of the same
/// stem beside it (written first, replacing one that is there).
pub fn write_file(motion: &Motion, path: &Path) -> Result<OutputFormat, WriteError> {
    let Some(format) = OutputFormat::from_extension(path) else {
        return Err(WriteError::UnknownExtension {
            path: path.to_path_buf(),
        });
    };
    let write = |to: &Path, bytes: &[u8]| {
        crate::atomic_write::write_atomically(to, bytes).map_err(|source| WriteError::Io {
            path: to.to_path_buf(),
            source,
        })
    };
    let text_format = match format {
        OutputFormat::Trc => Format::Trc,
        OutputFormat::Csv => Format::Csv,
        OutputFormat::Bvh => Format::Bvh,
        OutputFormat::Gltf | OutputFormat::Glb => {
            check_frames(motion)?;
            let gltf_error = |reason| WriteError::Gltf {
                name: motion.name.clone(),
                reason,
            };
            let mut document = gltf::document(motion).map_err(gltf_error)?;
            if format == OutputFormat::Glb {
                write(path, &gltf::glb(&document).map_err(gltf_error)?)?;
            } else {
                let bin_path = path.with_extension("bin");
                let bin_name = bin_path
                    .file_name()
                    .map(|n| n.to_string_lossy().into_owned())
                    .unwrap_or_else(|| "buffer.bin".into());
                if let Some(buffer) = document.root.buffers.first_mut() {
                    buffer.uri = Some(gltf::percent_encode(&bin_name));
                }
                let json = document
                    .root
                    .to_vec_pretty()
                    .map_err(|e| gltf_error(e.to_string()))?;
                write(&bin_path, &document.bin)?;
                write(path, &json)?;
            }
            return Ok(format);
        }
    };
    let text = write_string(motion, text_format)?;
    write(path, text.as_bytes())?;
    Ok(format)
}

/// A single pose has no rate or duration a reader could trust: no writer writes one.
fn check_frames(motion: &Motion) -> Result<(), WriteError> {
    if motion.frame_count() < 2 {
        return Err(WriteError::TooFewFrames {
            name: motion.name.clone(),
            frames: motion.frame_count(),
        });
    }
    Ok(())
}
