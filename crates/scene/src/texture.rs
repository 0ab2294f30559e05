//! Texture images: decoded once into sRGB-encoded 8-bit RGBA texels as the passes sample
//! them (`TextureImage`, a base-colour texture), or taken as their mean colour (an
//! emissive texture: the passes look no emission up per texel yet, and its mean keeps an
//! emitter's power about right where a texture mostly black with a few bright marks would
//! otherwise emit as its factor, everywhere).

use image::{GenericImageView, ImageReader, Limits};
use std::sync::Arc;

/// Widest and tallest texture decoded.
const MAX_SIDE: u32 = 16384;
/// Most bytes a decoder may allocate for one texture.
const MAX_DECODE_BYTES: u64 = 512 << 20;

/// The sRGB transfer function undone, for each 8-bit code.
fn srgb_to_linear() -> [f64; 256] {
    std::array::from_fn(|k| {
        let c = k as f64 / 255.0;
        if c <= 0.04045 {
            c / 12.92
        } else {
            ((c + 0.055) / 1.055).powf(2.4)
        }
    })
}

/// A decoded base-colour texture: `texels` row after row from the top, each RGBA8 with
/// R in the low byte and the colour sRGB-encoded (as glTF's base colour and `map_Kd`
/// are); `wrap` as `TextureInfo::wrap`. Shared by every material that uses it.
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

/// The image file `bytes` as a base-colour texture that repeats on both axes.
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

/// The mean colour of the encoded image `bytes` (PNG or JPEG), in linear RGB: its texels
/// decoded from sRGB (`srgb`, as glTF's emissive textures are) or taken as they are,
/// then averaged. Alpha is left out.
pub(crate) fn mean_colour(bytes: &[u8], srgb: bool) -> Result<[f32; 3], String> {
    let image = decode_image(bytes)?;
    let lut = srgb_to_linear();
    let decode = |c: u8| {
        if srgb {
            lut[c as usize]
        } else {
            c as f64 / 255.0
        }
    };
    let mut sum = [0.0f64; 3];
    for (_, _, p) in image.pixels() {
        for k in 0..3 {
            sum[k] += decode(p.0[k]);
        }
    }
    let n = (image.width() as f64 * image.height() as f64).max(1.0);
    Ok(sum.map(|s| (s / n) as f32))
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
    fn the_mean_is_taken_of_linear_values() {
        let bytes = png(2, 1, &[[255, 0, 0], [0, 0, 255]]);
        assert_eq!(mean_colour(&bytes, true).unwrap(), [0.5, 0.0, 0.5]);
        // sRGB 188 is about linear 0.5: the mean of a grey texture is its linear value.
        let grey = mean_colour(&png(1, 1, &[[188, 188, 188]]), true).unwrap();
        assert!((grey[0] - 0.5).abs() < 0.01, "{grey:?}");
        let raw = mean_colour(&png(1, 1, &[[51, 51, 51]]), false).unwrap();
        assert!((raw[0] - 0.2).abs() < 1e-6);
        assert!(mean_colour(b"not an image", true).is_err());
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
