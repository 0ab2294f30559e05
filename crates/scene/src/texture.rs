//! Texture images (base-colour and emission textures): decoded once into sRGB-encoded
//! 8-bit RGBA texels as the passes sample them (`TextureImage`).

use image::{ImageReader, Limits};
use std::sync::Arc;

/// Widest and tallest texture decoded.
const MAX_SIDE: u32 = 16384;
/// Most bytes a decoder may allocate for one texture.
const MAX_DECODE_BYTES: u64 = 512 << 20;

/// A decoded texture: `texels` row after row from the top, each RGBA8 with R in the low
/// byte and the colour sRGB-encoded (as glTF's base colour and emissive textures,
/// `map_Kd` and `map_Ke` are); `wrap` as `TextureInfo::wrap`. Shared by every material
/// that uses it.
#[derive(Clone)]
pub struct TextureImage {
    pub width: u32,
    pub height: u32,
    pub texels: Arc<Vec<u32>>,
    pub wrap: u32,
}

impl std::fmt::Debug for TextureImage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "TextureImage({}x{}, wrap {})",
            self.width, self.height, self.wrap
        )
    }
}

/// The image file `bytes` (PNG or JPEG) decoded, within the size and memory bounds.
fn decode_image(bytes: &[u8]) -> Result<image::DynamicImage, String> {
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    let mut reader = ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("cannot be read: {e}"))?;
    reader.limits(limits);
    reader
        .decode()
        .map_err(|e| format!("cannot be decoded: {e}"))
}

/// The image file `bytes` as a texture that repeats on both axes.
pub(crate) fn texture_image(bytes: &[u8]) -> Result<TextureImage, String> {
    let image = decode_image(bytes)?.into_rgba8();
    if image.width() == 0 || image.height() == 0 {
        return Err("an image of no texels".into());
    }
    Ok(TextureImage {
        width: image.width(),
        height: image.height(),
        texels: Arc::new(image.pixels().map(|p| u32::from_le_bytes(p.0)).collect()),
        wrap: 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn png(w: u32, h: u32, texels: &[[u8; 3]]) -> Vec<u8> {
        let img = image::RgbImage::from_fn(w, h, |x, y| image::Rgb(texels[(y * w + x) as usize]));
        let mut out = std::io::Cursor::new(Vec::new());
        img.write_to(&mut out, image::ImageFormat::Png).unwrap();
        out.into_inner()
    }

    #[test]
    fn a_texture_keeps_its_texels_as_the_file_holds_them_row_by_row_from_the_top() {
        let t = texture_image(&png(
            2,
            2,
            &[[255, 0, 0], [0, 255, 0], [0, 0, 255], [1, 2, 3]],
        ))
        .unwrap();
        assert_eq!((t.width, t.height), (2, 2));
        assert_eq!(*t.texels, [0xff0000ff, 0xff00ff00, 0xffff0000, 0xff030201]);
        assert!(texture_image(b"not an image").is_err());
    }
}
