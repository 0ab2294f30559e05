//! The adapter's binding limits against a run's buffers, checked before anything is
//! allocated. A buffer past them is the user's choice of image size or scene, not a
//! failure of the run: a [`LimitError`], which the program reports as bad input (exit 2);
//! for the image size it says which size of the same shape would fit.

use crate::GpuContext;
use restir_frame::resources::{Access, Count, Resource, Sizes, RESOURCES, TEXEL_ROW};
use restir_scene::Scene;

/// A buffer or texture of the run larger than the adapter can bind, in one line: the
/// image size (or the scene), the binding, the adapter's limit, and a size that fits.
/// Its own type so that the program can tell it from a failure without this crate
/// knowing the program.
#[derive(Debug)]
pub struct LimitError(pub String);
impl std::fmt::Display for LimitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for LimitError {}

/// What one binding needs of the adapter and what the adapter allows.
struct Need {
    /// In bytes, or in texture rows for texels.
    need: u64,
    allowed: u64,
    /// The most elements it could hold.
    most: u64,
    /// "needs ...; adapter ... allows ...".
    says: String,
}

fn need(ctx: &GpuContext, r: &Resource, s: &Sizes) -> Need {
    let adapter = &ctx.info.name;
    if r.access == Access::Texels {
        let (rows, max_rows) = (r.texel_rows(s), ctx.limits.max_texture_dimension_2d as u64);
        return Need {
            need: rows,
            allowed: max_rows,
            most: max_rows * 16 * TEXEL_ROW / r.elem_bytes,
            says: format!("needs a texture of {rows} rows of {TEXEL_ROW} texels; adapter {adapter} allows {max_rows}"),
        };
    }
    let (binding_max, kind) = match r.access {
        Access::Uniform => (ctx.limits.max_uniform_buffer_binding_size as u64, "uniform"),
        _ => (ctx.limits.max_storage_buffer_binding_size as u64, "storage"),
    };
    let max = binding_max.min(ctx.limits.max_buffer_size);
    let (bytes, mib) = (r.bytes(s), |b: u64| b as f64 / 1048576.0);
    Need {
        need: bytes,
        allowed: max,
        most: max / r.elem_bytes,
        says: format!(
            "needs {:.1} MiB in one {kind} binding; adapter {adapter} allows {:.1} MiB",
            mib(bytes),
            mib(max)
        ),
    }
}

/// Refuses, before anything is allocated, a buffer larger than the adapter can bind.
/// `size`: the image's width and height (`s.pixels` of them).
pub fn check_limits(
    ctx: &GpuContext,
    scene: &Scene,
    size: (u32, u32),
    s: &Sizes,
) -> Result<(), LimitError> {
    for r in &RESOURCES {
        let n = need(ctx, r, s);
        if n.need <= n.allowed {
            continue;
        }
        let what = match r.access {
            Access::Texels => format!("the {} `{}`", r.what, r.name),
            _ => format!("the {} buffer `{}`", r.what, r.name),
        };
        if r.count != Count::Pixels {
            return Err(LimitError(format!(
                "{}: {what} {}: the scene is too large for this adapter (try --backend cpu)",
                scene.path.display(),
                n.says
            )));
        }
        // Every per-pixel binding must fit: the fewest pixels any of them can hold.
        let most = RESOURCES
            .iter()
            .filter(|r| r.count == Count::Pixels)
            .map(|r| need(ctx, r, s).most)
            .min()
            .unwrap_or(n.most);
        let (w, h) = fitting(size, most);
        return Err(LimitError(format!(
            "image size {}x{}: {what} {}: at most {most} pixels fit, as --size {w}x{h} does",
            size.0, size.1, n.says
        )));
    }
    Ok(())
}

/// The largest width x height of the shape of `size` holding at most `most` pixels (at
/// least 1 x 1).
pub(crate) fn fitting(size: (u32, u32), most: u64) -> (u32, u32) {
    let (w, h) = (size.0.max(1) as u64, size.1.max(1) as u64);
    let k = (most as f64 / (w * h) as f64).sqrt().min(1.0);
    let scaled = |side: u64| ((side as f64 * k).floor() as u64).max(1);
    let (mut w2, mut h2) = (scaled(w), scaled(h));
    // Rounding may leave a pixel too many: take from the side longer than the shape's.
    while w2 * h2 > most.max(1) {
        if h2 == 1 || (w2 > 1 && w2 * h >= h2 * w) {
            w2 -= 1;
        } else {
            h2 -= 1;
        }
    }
    (w2 as u32, h2 as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fitting_size_keeps_the_shape_and_fits() {
        let (w, h) = fitting((2000, 1500), 2_796_202);
        assert!(w as u64 * h as u64 <= 2_796_202, "{w}x{h}");
        assert!((w as f64 / h as f64 - 4.0 / 3.0).abs() < 1e-2, "{w}x{h}");
        assert!((w + 1) as u64 * (h + 1) as u64 > 2_796_202, "{w}x{h}");
        assert_eq!(fitting((100, 1), 10), (10, 1));
        assert_eq!(fitting((1, 1), 0), (1, 1));
    }

    /// A scene table taller than the adapter's largest texture is refused before anything
    /// is allocated, by a message that names the table and the scene.
    #[test]
    fn a_texel_table_taller_than_the_adapter_allows_is_refused_by_name() {
        let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e:#}"));
        let path = std::path::Path::new("tall.toml");
        let scene = restir_scene::parse_scene(path, &restir_scene::generate::mesh_scene(2))
            .unwrap_or_else(|e| panic!("{e}"));
        let rows = ctx.limits.max_texture_dimension_2d as u64 + 1;
        let s = Sizes {
            pixels: 1,
            // Four texels a light.
            lights: rows * TEXEL_ROW / 4,
            ..Default::default()
        };
        let err = check_limits(&ctx, &scene, (1, 1), &s)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("light list `lights`")
                && err.contains("tall.toml")
                && err.contains(&format!("{rows} rows"))
                && err.contains(&format!("allows {}", rows - 1)),
            "{err}"
        );
    }
}
