//! Line-numbered access to text formats: decoding, line splitting (LF, CRLF, CR), and number
//! parsing that rejects NaN and infinities with the field's name.

use super::error::{FormatError, FormatErrorKind};

/// Decodes bytes as UTF-8 (lossily: Latin-1 comments in old files must not stop a reader),
/// without a byte-order mark.
pub fn decode(bytes: &[u8]) -> std::borrow::Cow<'_, str> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    String::from_utf8_lossy(bytes)
}

/// Lines with their 1-based numbers; handles LF, CRLF and lone CR line ends.
pub fn numbered_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    let has_lf = text.contains('\n');
    text.split(move |c| c == '\n' || (!has_lf && c == '\r'))
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .enumerate()
        .map(|(i, l)| (i + 1, l))
}

/// Parses a finite number; `field` names it in the error.
pub fn parse_f64(text: &str, field: &str, line: usize) -> Result<f64, FormatError> {
    let t = text.trim();
    match t.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(FormatError::at_line(
            line,
            FormatErrorKind::NonFinite {
                field: field.into(),
                text: t.into(),
            },
        )),
        Err(_) => Err(FormatError::at_line(
            line,
            FormatErrorKind::BadNumber {
                field: field.into(),
                text: t.into(),
            },
        )),
    }
}

/// Parses a non-negative integer count no larger than `limit`.
pub fn parse_count(text: &str, field: &str, line: usize, limit: u64) -> Result<usize, FormatError> {
    let t = text.trim();
    let v: u64 = t.parse().map_err(|_| {
        FormatError::at_line(
            line,
            FormatErrorKind::BadNumber {
                field: field.into(),
                text: t.into(),
            },
        )
    })?;
    if v > limit {
        return Err(FormatError::at_line(
            line,
            FormatErrorKind::TooMany {
                what: field.into(),
                count: v,
                limit,
            },
        ));
    }
    Ok(v as usize)
}

/// Whether a field is an explicit "no value" marker of a table format (empty or NaN).
pub fn is_missing_value(text: &str) -> bool {
    let t = text.trim();
    t.is_empty() || t.eq_ignore_ascii_case("nan") || t.eq_ignore_ascii_case("-nan")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_endings() {
        let lf: Vec<_> = numbered_lines("a\nb\n").collect();
        let crlf: Vec<_> = numbered_lines("a\r\nb\r\n").collect();
        let cr: Vec<_> = numbered_lines("a\rb\r").collect();
        assert_eq!(lf, crlf);
        assert_eq!(lf, cr);
        assert_eq!(lf[1], (2, "b"));
    }

    #[test]
    fn numbers() {
        assert_eq!(parse_f64(" 1.5e2 ", "x", 1).unwrap(), 150.0);
        assert!(matches!(
            parse_f64("nan", "x", 3).unwrap_err().kind,
            FormatErrorKind::NonFinite { .. }
        ));
        assert!(matches!(
            parse_f64("1,5", "x", 3).unwrap_err().kind,
            FormatErrorKind::BadNumber { .. }
        ));
        assert!(parse_count("4000000000", "frames", 1, 1000).is_err());
    }
}
