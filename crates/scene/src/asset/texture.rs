//! A texture's mean colour: the passes have no texture lookup yet, so a base-colour or
//! emissive texture enters as its mean (linear) colour times its factor, which keeps a
//! surface's overall reflectance or an emitter's power about right where a texture
//! mostly black with a few bright marks would otherwise emit as its factor, everywhere.

use image::{GenericImageView, ImageReader, Limits};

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

/// The mean colour of the encoded image `bytes` (PNG or JPEG), in linear RGB: its texels
/// decoded from sRGB (`srgb`, as glTF's base colour and emissive textures are) or taken
/// as they are, then averaged. Alpha is left out.
pub(crate) fn mean_colour(bytes: &[u8], srgb: bool) -> Result<[f32; 3], String> {
    let mut limits = Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    let mut reader = ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| format!("cannot be read: {e}"))?;
    reader.limits(limits);
    let image = reader
        .decode()
        .map_err(|e| format!("cannot be decoded: {e}"))?;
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
}
