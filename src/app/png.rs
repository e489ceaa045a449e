//! PNG for viewport screenshots, the README's pictures and the icon: 8-bit RGBA, compressed
//! with the PNG encoder of the `image` crate that eframe already builds (for the window icon).

/// Encodes `rgba` (`width * height * 4` bytes, rows top to bottom) as PNG; `None` when the
/// sizes do not fit or the encoder fails.
pub fn encode_rgba(width: u32, height: u32, rgba: &[u8]) -> Option<Vec<u8>> {
    use image::ImageEncoder as _;
    let row = width as usize * 4;
    if width == 0 || height == 0 || rgba.len() != row * height as usize {
        return None;
    }
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new_with_quality(
        &mut out,
        image::codecs::png::CompressionType::Best,
        image::codecs::png::FilterType::Adaptive,
    )
    .write_image(rgba, width, height, image::ExtendedColorType::Rgba8)
    .ok()?;
    Some(out)
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_png_that_a_decoder_reads_back() {
        let (w, h) = (300u32, 250u32);
        let rgba: Vec<u8> = (0..w * h)
            .flat_map(|i| [(i % 251) as u8, (i / 7 % 256) as u8, 40, 255])
            .collect();
        let png = super::encode_rgba(w, h, &rgba).unwrap();
        let img = image::load_from_memory_with_format(&png, image::ImageFormat::Png)
            .unwrap()
            .to_rgba8();
        assert_eq!((img.width(), img.height()), (w, h));
        assert_eq!(img.into_raw(), rgba);
        assert!(super::encode_rgba(2, 2, &[0; 15]).is_none());
    }
}
