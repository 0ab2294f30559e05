//! The reader of a [`super::Access::Texels`] table: its texture's declaration and the WGSL
//! function that assembles an element from its texels.

use super::{Resource, TEXEL_ROW};
use crate::shared::{GBufferEntry, GpuShared, Light};

impl Resource {
    /// The texture declaration and `fn <name>_at(i)`, which assembles element i from its
    /// texels: word w of the element is component w % 4 of texel w / 4.
    pub(super) fn texel_reader(&self) -> String {
        assert!(self.elem_bytes % 16 == 0, "`{}`: whole texels", self.name);
        let n = self.elem_bytes / 16;
        let mut s = format!(
            "@group({}) @binding({}) var {}: texture_2d<u32>;\n",
            self.group, self.binding, self.name
        );
        s.push_str(&format!("fn {}_at(i: u32) -> {} {{\n", self.name, self.ty));
        let fetch = |k: u64| {
            format!(
                "textureLoad({0}, vec2<u32>((i * {n}u + {k}u) % {TEXEL_ROW}u, (i * {n}u + {k}u) / {TEXEL_ROW}u), 0)",
                self.name
            )
        };
        // A point light's texels past the first few are zero: fetched only in a pipeline for
        // a frame with triangles (`Light::POINT_TEXELS`; `TRIANGLE_LIGHTS` is an override);
        // a Lambertian G-buffer entry's last texel likewise, in one with glossy materials.
        let (whole, condition) = match self.ty {
            t if t == Light::WGSL_NAME => (Light::POINT_TEXELS as u64, "TRIANGLE_LIGHTS"),
            t if t == GBufferEntry::WGSL_NAME => (GBufferEntry::LAMBERTIAN_TEXELS as u64, "GLOSSY"),
            _ => (n, ""),
        };
        for k in 0..whole {
            s.push_str(&format!("    let t{k} = {};\n", fetch(k)));
        }
        if whole < n {
            for k in whole..n {
                s.push_str(&format!("    var t{k} = vec4<u32>(0u);\n"));
            }
            s.push_str(&format!("    if {condition} {{\n"));
            for k in whole..n {
                s.push_str(&format!("        t{k} = {};\n", fetch(k)));
            }
            s.push_str("    }\n");
        }
        let args: Vec<String> = (self.fields)()
            .iter()
            .zip((self.types)())
            .map(|((_, offset), ty)| {
                let (len, scalar) = match ty.strip_prefix("vec") {
                    Some(v) => (v[..1].parse().unwrap(), &v[2..5]),
                    None => (1, ty),
                };
                let words: Vec<String> = (0..len)
                    .map(|c| {
                        let w = offset / 4 + c;
                        format!("t{}[{}]", w / 4, w % 4)
                    })
                    .collect();
                let u = if len == 1 {
                    words[0].clone()
                } else {
                    format!("vec{len}<u32>({})", words.join(", "))
                };
                if scalar == "u32" {
                    u
                } else {
                    format!("bitcast<{ty}>({u})")
                }
            })
            .collect();
        s.push_str(&format!(
            "    return {}({});\n}}\n",
            self.ty,
            args.join(", ")
        ));
        s
    }
}
