//! C3D reader: Intel, DEC (VAX floats) and SGI/MIPS (big-endian) processor formats, integer and
//! floating-point data, `POINT:SCALE`, `POINT:UNITS`, long files (`TRIAL:ACTUAL_*_FIELD`),
//! invalid samples (negative residual word) as gaps; analog data is skipped.
//!
//! Why our own reader and not the `c3dio` crate: we evaluated c3dio 0.8 on the c3d.org samples
//! in `../shared/data/c3d`. It reads all of them correctly (our test suite cross-checks the two
//! readers on every sample), but it panics on about 1 % of byte-flip and truncation mutations of
//! those same files, keeps the frame range in 16-bit fields (so files longer than 65535 frames
//! cannot be read), and sizes allocations from header counts. A reader for user-supplied files
//! must never panic and must bound what it allocates by the file's size, so this module checks
//! every offset and count against the bytes actually present.

use super::error::{FormatError, FormatErrorKind};
use super::LengthUnit;
use crate::motion::{Motion, UpAxis};

/// Most points a C3D file may declare.
pub const MAX_POINTS: u64 = 65_535;
/// Most parameter records the reader walks.
const MAX_PARAMETERS: usize = 100_000;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Processor {
    Intel,
    Dec,
    Mips,
}

struct Reader<'a> {
    data: &'a [u8],
    processor: Processor,
}

fn truncated(offset: usize, expected: &str) -> FormatError {
    FormatError::at_byte(
        offset as u64,
        FormatErrorKind::UnexpectedEnd {
            expected: expected.into(),
        },
    )
}

impl<'a> Reader<'a> {
    fn bytes<const N: usize>(&self, offset: usize, what: &str) -> Result<[u8; N], FormatError> {
        self.data
            .get(
                offset
                    ..offset
                        .checked_add(N)
                        .ok_or_else(|| truncated(offset, what))?,
            )
            .and_then(|s| s.try_into().ok())
            .ok_or_else(|| truncated(offset, what))
    }
    fn u8(&self, offset: usize, what: &str) -> Result<u8, FormatError> {
        self.data
            .get(offset)
            .copied()
            .ok_or_else(|| truncated(offset, what))
    }
    fn i16(&self, offset: usize, what: &str) -> Result<i16, FormatError> {
        let b = self.bytes::<2>(offset, what)?;
        Ok(match self.processor {
            Processor::Mips => i16::from_be_bytes(b),
            _ => i16::from_le_bytes(b),
        })
    }
    fn u16(&self, offset: usize, what: &str) -> Result<u16, FormatError> {
        Ok(self.i16(offset, what)? as u16)
    }
    fn f32(&self, offset: usize, what: &str) -> Result<f32, FormatError> {
        let b = self.bytes::<4>(offset, what)?;
        Ok(match self.processor {
            Processor::Intel => f32::from_le_bytes(b),
            Processor::Mips => f32::from_be_bytes(b),
            Processor::Dec => dec_f32(b),
        })
    }
}

/// A VAX F_floating number (as DEC processors store C3D floats) to IEEE.
///
/// Layout: two little-endian 16-bit words, the first holding sign, 8-bit exponent (bias 128)
/// and the top 7 fraction bits; value `0.1fff... * 2^(e - 128)`. Exponent 0 is zero.
pub fn dec_f32(b: [u8; 4]) -> f32 {
    let hi = u16::from_le_bytes([b[0], b[1]]) as u32;
    let lo = u16::from_le_bytes([b[2], b[3]]) as u32;
    let sign = if hi & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exponent = ((hi >> 7) & 0xFF) as i32;
    if exponent == 0 {
        return 0.0;
    }
    let fraction = ((hi & 0x7F) << 16) | lo;
    let mantissa = 0.5 + fraction as f64 / (1u64 << 24) as f64;
    (sign * mantissa * 2f64.powi(exponent - 128)) as f32
}

/// Text from the file made safe for one-line messages: control characters become `?`.
fn printable(text: &str) -> String {
    text.trim()
        .chars()
        .map(|c| if c.is_control() { '?' } else { c })
        .collect()
}

#[derive(Debug)]
struct Parameter {
    group_id: u8,
    name: String,
    /// -1 char, 1 byte, 2 int16, 4 float.
    kind: i8,
    dims: Vec<usize>,
    data_offset: usize,
}

struct Parameters<'r, 'a> {
    reader: &'r Reader<'a>,
    groups: Vec<(u8, String)>,
    params: Vec<Parameter>,
}

impl Parameters<'_, '_> {
    fn find(&self, group: &str, name: &str) -> Option<&Parameter> {
        let gid = self
            .groups
            .iter()
            .find(|(_, g)| g.eq_ignore_ascii_case(group))?
            .0;
        self.params
            .iter()
            .find(|p| p.group_id == gid && p.name.eq_ignore_ascii_case(name))
    }
    fn element_count(p: &Parameter) -> usize {
        // Checked against the file size when parsed, so the product does not overflow.
        p.dims.iter().fold(1usize, |acc, &d| acc.saturating_mul(d))
    }
    fn number(&self, group: &str, name: &str) -> Result<Option<f64>, FormatError> {
        let Some(p) = self.find(group, name) else {
            return Ok(None);
        };
        if Self::element_count(p) == 0 {
            return Ok(None);
        }
        let what = format!("{group}:{name}");
        Ok(Some(match p.kind {
            1 => self.reader.u8(p.data_offset, &what)? as f64,
            2 => self.reader.i16(p.data_offset, &what)? as f64,
            4 => self.reader.f32(p.data_offset, &what)? as f64,
            _ => return Ok(None),
        }))
    }
    /// An integer count stored in a signed 16-bit field but meant unsigned.
    fn count(&self, group: &str, name: &str) -> Result<Option<u64>, FormatError> {
        let Some(p) = self.find(group, name) else {
            return Ok(None);
        };
        if Self::element_count(p) == 0 {
            return Ok(None);
        }
        let what = format!("{group}:{name}");
        Ok(Some(match p.kind {
            1 => self.reader.u8(p.data_offset, &what)? as u64,
            2 => self.reader.u16(p.data_offset, &what)? as u64,
            4 => {
                let v = self.reader.f32(p.data_offset, &what)?;
                if !(v.is_finite() && v >= 0.0) {
                    return Ok(None);
                }
                v as u64
            }
            _ => return Ok(None),
        }))
    }
    /// Two 16-bit words forming an unsigned 32-bit number (`TRIAL:ACTUAL_START_FIELD`).
    fn long(&self, group: &str, name: &str) -> Result<Option<u64>, FormatError> {
        let Some(p) = self.find(group, name) else {
            return Ok(None);
        };
        if p.kind != 2 || Self::element_count(p) < 2 {
            return Ok(None);
        }
        let what = format!("{group}:{name}");
        let lo = self.reader.u16(p.data_offset, &what)? as u64;
        let hi = self.reader.u16(p.data_offset + 2, &what)? as u64;
        Ok(Some(lo | (hi << 16)))
    }
    /// Character array parameter as strings (one per column of the first dimension).
    fn strings(&self, group: &str, name: &str) -> Result<Vec<String>, FormatError> {
        let Some(p) = self.find(group, name) else {
            return Ok(Vec::new());
        };
        if p.kind != -1 {
            return Ok(Vec::new());
        }
        let (len, count) = match p.dims.as_slice() {
            [] => (1, 1),
            [len] => (*len, 1),
            [len, count, ..] => (*len, *count),
        };
        let mut out = Vec::with_capacity(count.min(65_536));
        for i in 0..count {
            let start = p.data_offset + i * len;
            let raw = self
                .reader
                .data
                .get(start..start + len)
                .ok_or_else(|| truncated(start, &format!("{group}:{name} text")))?;
            let s = String::from_utf8_lossy(raw);
            out.push(printable(s.trim_end_matches(['\0', ' '])));
        }
        Ok(out)
    }
}

/// Walks the parameter records of the section at `start`.
///
/// Each record states the offset to the next one. Some writers get it wrong (the c3d.org
/// `sample_02/sgi_real.c3d` has one offset with its bytes swapped), so an offset that points
/// outside the parameter section or back into the record itself is replaced by the record's
/// actual end.
fn parse_parameters<'r, 'a>(
    reader: &'r Reader<'a>,
    start: usize,
) -> Result<Parameters<'r, 'a>, FormatError> {
    let mut groups = Vec::new();
    let mut params = Vec::new();
    let blocks = reader.u8(start + 2, "parameter block count")? as usize;
    let section_end = if blocks > 0 {
        (start + blocks * 512).min(reader.data.len())
    } else {
        reader.data.len()
    };
    let mut pos = start + 4;
    for _ in 0..MAX_PARAMETERS {
        if pos + 1 >= section_end {
            break;
        }
        let name_len = (reader.u8(pos, "parameter name length")? as i8).unsigned_abs() as usize;
        if name_len == 0 {
            break;
        }
        let id = reader.u8(pos + 1, "parameter group id")? as i8;
        let name_bytes = reader
            .data
            .get(pos + 2..pos + 2 + name_len)
            .ok_or_else(|| truncated(pos + 2, "parameter name"))?;
        let name = printable(&String::from_utf8_lossy(name_bytes));
        let offset_pos = pos + 2 + name_len;
        let next = reader.u16(offset_pos, "offset to the next parameter")? as usize;
        let body = offset_pos + 2;
        let content_end;
        if id < 0 {
            groups.push((id.unsigned_abs(), name));
            content_end = body + 1 + reader.u8(body, "group description length")? as usize;
        } else if id > 0 {
            let kind = reader.u8(body, "parameter type")? as i8;
            if ![-1, 1, 2, 4].contains(&kind) {
                return Err(FormatError::at_byte(
                    body as u64,
                    FormatErrorKind::Invalid {
                        what: format!("parameter {name}: type {kind} is not -1, 1, 2 or 4"),
                    },
                ));
            }
            let ndims = reader.u8(body + 1, "parameter dimension count")? as usize;
            let mut dims = Vec::with_capacity(ndims);
            for d in 0..ndims {
                dims.push(reader.u8(body + 2 + d, "parameter dimension")? as usize);
            }
            let data_offset = body + 2 + ndims;
            let size = dims
                .iter()
                .try_fold(kind.unsigned_abs() as usize, |acc, &d| acc.checked_mul(d))
                .unwrap_or(usize::MAX);
            if size > reader.data.len() || data_offset + size > reader.data.len() {
                return Err(truncated(
                    data_offset,
                    &format!("{size} bytes of parameter {name}"),
                ));
            }
            let description = data_offset + size;
            content_end =
                description + 1 + reader.u8(description, "parameter description length")? as usize;
            params.push(Parameter {
                group_id: id as u8,
                name,
                kind,
                dims,
                data_offset,
            });
        } else {
            content_end = body;
        }
        if next == 0 {
            break;
        }
        let stated = offset_pos + next;
        pos = if stated <= pos || stated >= section_end {
            content_end
        } else {
            stated
        };
    }
    Ok(Parameters {
        reader,
        groups,
        params,
    })
}

/// Reads a C3D file's bytes.
pub fn read(bytes: &[u8], name: &str) -> Result<Motion, FormatError> {
    if bytes.is_empty() {
        return Err(FormatError::whole(FormatErrorKind::Empty));
    }
    if bytes.len() < 512 {
        return Err(truncated(bytes.len(), "a 512-byte C3D header"));
    }
    if bytes[1] != 0x50 {
        return Err(FormatError::at_byte(
            1,
            FormatErrorKind::Unexpected {
                expected: "0x50 (the C3D signature)".into(),
                found: format!("0x{:02x}", bytes[1]),
            },
        ));
    }
    let param_block = bytes[0] as usize;
    if param_block == 0 {
        return Err(FormatError::at_byte(
            0,
            FormatErrorKind::Invalid {
                what: "parameter block number 0".into(),
            },
        ));
    }
    let param_start = (param_block - 1) * 512;
    let processor_byte = *bytes
        .get(param_start + 3)
        .ok_or_else(|| truncated(param_start + 3, "the parameter section"))?;
    let processor = match processor_byte {
        84 => Processor::Intel,
        85 => Processor::Dec,
        86 => Processor::Mips,
        other => {
            return Err(FormatError::at_byte(
                (param_start + 3) as u64,
                FormatErrorKind::Unsupported {
                    what: format!("processor type {other} (expected 84 Intel, 85 DEC or 86 MIPS)"),
                },
            ))
        }
    };
    let r = Reader {
        data: bytes,
        processor,
    };
    let header_points = r.u16(2, "point count")? as u64;
    let header_analog_words = r.u16(4, "analog samples per frame")? as u64;
    let header_first = r.u16(6, "first frame")? as u64;
    let header_last = r.u16(8, "last frame")? as u64;
    let header_scale = r.f32(12, "scale factor")? as f64;
    let header_data_start = r.u16(16, "data start block")? as u64;
    let header_rate = r.f32(20, "frame rate")? as f64;

    let params = parse_parameters(&r, param_start)?;
    let point_count = params.count("POINT", "USED")?.unwrap_or(header_points);
    if point_count > MAX_POINTS {
        return Err(FormatError::at_byte(
            2,
            FormatErrorKind::TooMany {
                what: "points".into(),
                count: point_count,
                limit: MAX_POINTS,
            },
        ));
    }
    let point_count = point_count as usize;
    let scale = params.number("POINT", "SCALE")?.unwrap_or(header_scale);
    let is_float = scale < 0.0;
    let scale = scale.abs();
    let rate = match params.number("POINT", "RATE")? {
        Some(r) if r.is_finite() && r > 0.0 => r,
        _ => header_rate,
    };
    if !(rate.is_finite() && rate > 0.0 && rate < 1e7) {
        return Err(FormatError::at_byte(
            20,
            FormatErrorKind::OutOfRange {
                what: "frame rate".into(),
                value: rate.to_string(),
                range: "0 < Hz < 1e7".into(),
            },
        ));
    }
    let data_start = match params.count("POINT", "DATA_START")? {
        Some(b) if b > 0 => b,
        _ => header_data_start,
    };
    if data_start == 0 {
        return Err(FormatError::at_byte(
            16,
            FormatErrorKind::Invalid {
                what: "data start block 0".into(),
            },
        ));
    }
    let (first_frame, frame_count) = match (
        params.long("TRIAL", "ACTUAL_START_FIELD")?,
        params.long("TRIAL", "ACTUAL_END_FIELD")?,
    ) {
        (Some(s), Some(e)) if e >= s && s > 0 => (s, e - s + 1),
        _ => {
            let header_frames = if header_last >= header_first {
                header_last - header_first + 1
            } else {
                0
            };
            // The header range is what the data is laid out by; POINT:FRAMES only fills in
            // when the header has none.
            match params.count("POINT", "FRAMES")? {
                Some(f) if header_frames == 0 => (header_first.max(1), f),
                _ => (header_first, header_frames),
            }
        }
    };
    let word_bytes = if is_float { 4usize } else { 2 };
    let analog_words = if header_analog_words > 0 {
        header_analog_words
    } else {
        let used = params.count("ANALOG", "USED")?.unwrap_or(0);
        let analog_rate = params.number("ANALOG", "RATE")?.unwrap_or(0.0);
        if used > 0 && analog_rate > 0.0 {
            used.saturating_mul((analog_rate / rate).round().max(1.0) as u64)
        } else {
            0
        }
    };
    let frame_bytes = (4 * point_count as u64)
        .saturating_add(analog_words)
        .saturating_mul(word_bytes as u64);
    let data_offset = (data_start - 1) * 512;
    let available = (bytes.len() as u64).saturating_sub(data_offset);
    let needed = frame_count.saturating_mul(frame_bytes);
    if frame_bytes > 0 && needed > available {
        return Err(FormatError::at_byte(
            bytes.len() as u64,
            FormatErrorKind::CountMismatch {
                what: format!("frames of {frame_bytes} bytes"),
                declared: frame_count,
                found: available / frame_bytes,
            },
        ));
    }
    if point_count == 0 {
        return Err(FormatError::whole(FormatErrorKind::Missing {
            what: "3-D points (the file holds analog data only)".into(),
        }));
    }
    let frame_count = frame_count as usize;
    let data_offset = data_offset as usize;

    // Labels, from POINT:LABELS, LABELS2, LABELS3, ...
    let mut labels = params.strings("POINT", "LABELS")?;
    for k in 2..=99 {
        let more = params.strings("POINT", &format!("LABELS{k}"))?;
        if more.is_empty() {
            break;
        }
        labels.extend(more);
    }
    let mut names: Vec<String> = Vec::with_capacity(point_count);
    for i in 0..point_count {
        let base = labels
            .get(i)
            .filter(|l| !l.is_empty())
            .cloned()
            .unwrap_or_else(|| format!("P{}", i + 1));
        let mut candidate = base.clone();
        let mut n = 2;
        while names.contains(&candidate) {
            candidate = format!("{base}_{n}");
            n += 1;
        }
        names.push(candidate);
    }
    let units_text = params
        .strings("POINT", "UNITS")?
        .into_iter()
        .next()
        .unwrap_or_default();
    let unit = LengthUnit::parse(&units_text).unwrap_or(LengthUnit::Millimetre);
    let to_m = unit.metres();
    let up_axis = match params
        .strings("POINT", "Y_SCREEN")?
        .into_iter()
        .next()
        .map(|s| s.to_ascii_uppercase())
        .as_deref()
    {
        Some("+Y") | Some("-Y") => UpAxis::Y,
        _ => UpAxis::Z,
    };

    let mut positions = Vec::with_capacity(frame_count * point_count * 3);
    let mut present = Vec::with_capacity(frame_count * point_count);
    for f in 0..frame_count {
        let frame_start = data_offset + f * frame_bytes as usize;
        for p in 0..point_count {
            let at = frame_start + p * 4 * word_bytes;
            let (xyz, residual) = if is_float {
                let x = r.f32(at, "point data")? as f64;
                let y = r.f32(at + 4, "point data")? as f64;
                let z = r.f32(at + 8, "point data")? as f64;
                let res = r.f32(at + 12, "point data")? as f64;
                ([x, y, z], res)
            } else {
                let x = r.i16(at, "point data")? as f64 * scale;
                let y = r.i16(at + 2, "point data")? as f64 * scale;
                let z = r.i16(at + 4, "point data")? as f64 * scale;
                let res = r.i16(at + 6, "point data")? as f64;
                ([x, y, z], res)
            };
            let valid = residual >= 0.0 && xyz.iter().all(|v| v.is_finite());
            if residual >= 0.0 && !valid {
                return Err(FormatError::at_byte(
                    at as u64,
                    FormatErrorKind::NonFinite {
                        field: format!("point {} in frame {f}", names[p]),
                        text: format!("{xyz:?}"),
                    },
                ));
            }
            present.push(valid);
            positions.extend(xyz.map(|v| v * to_m));
        }
    }
    let mut motion =
        Motion::new(name, rate, names, positions, Some(present)).map_err(FormatError::from)?;
    motion.source_units = unit.name().into();
    motion.up_axis = up_axis;
    motion.start_time_s = first_frame.saturating_sub(1) as f64 / rate;
    Ok(motion)
}

#[cfg(test)]
mod tests {
    use super::dec_f32;

    #[test]
    fn dec_floats() {
        // 1.0 in VAX F: exponent 129, fraction 0 -> hi word 0x4080.
        assert_eq!(dec_f32([0x80, 0x40, 0, 0]), 1.0);
        assert_eq!(dec_f32([0x80, 0xC0, 0, 0]), -1.0);
        // 0.28 (the sample_02 scale factor): IEEE 0x3E8F5C29 -> VAX words 0x3F8F, 0x5C29.
        assert!((dec_f32([0x8F, 0x3F, 0x29, 0x5C]) - 0.28).abs() < 1e-7);
        assert_eq!(dec_f32([0, 0, 0x12, 0x34]), 0.0);
    }
}
