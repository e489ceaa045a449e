//! The two containers: a `.gltf` JSON naming its `.bin`, and a binary `.glb` holding both.

use super::Document;

/// The GLB container (glTF 2.0 section 4.4): a 12-byte header, the JSON chunk padded with
/// spaces and the binary chunk padded with zeros, each to 4 bytes.
pub fn glb(document: &Document) -> Result<Vec<u8>, String> {
    let mut json = document.root.to_vec().map_err(|e| e.to_string())?;
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let mut bin = document.bin.clone();
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let total_u32 = u32::try_from(total)
        .map_err(|_| format!("{total} bytes is more than a GLB file can hold (4 GiB)"))?;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&total_u32.to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    Ok(out)
}

/// A file name as a relative URI: every byte but unreserved ones percent-encoded (RFC 3986).
pub fn percent_encode(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for b in name.bytes() {
        if b.is_ascii_alphanumeric() || matches!(b, b'-' | b'.' | b'_' | b'~') {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uris_escape_what_is_not_unreserved() {
        assert_eq!(
            percent_encode("walk 1 (ä).bin"),
            "walk%201%20%28%C3%A4%29.bin"
        );
        assert_eq!(percent_encode("a-b_c.d~e"), "a-b_c.d~e");
    }
}
