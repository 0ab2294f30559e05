"""glTF 2.0's metallic-roughness BRDF as a Mitsuba 3 BSDF plugin, `gltf_pbr`: the model
restir's glossy materials shade with (`brdf` in shaders/shared/geometry.wgsl), written
from the specification's Appendix B, since Mitsuba's `principled` is another model
(Disney's diffuse, its own specular parameterisation).

    f = (1 - metallic) (1 - F(0.04)) base / pi + F(f0) D V,
    f0 = 0.04 (1 - metallic) + base metallic, F(x) = x + (1 - x) (1 - v.h)^5,
    D = a^2 / (pi (a^2 cos_h^2 + sin_h^2)^2), a = roughness^2,
    V = 1 / ((cos_l + sqrt(a^2 + (1 - a^2) cos_l^2)) (cos_v + sqrt(a^2 + (1 - a^2) cos_v^2)))

Properties: `base_color` (a texture or rgb), `roughness` and `metallic` (floats; convert.py
raises roughness to restir's MIN_ROUGHNESS), optional `gloss` (a texture: roughness in
green, metallic in blue, per texel, for glTF's metallicRoughnessTexture). One-sided (upper hemisphere of the shading
frame): convert.py wraps it in `twosided` as it does `diffuse`. Sampling is
cosine-weighted (unbiased at any roughness; `direct` weights it against light sampling by
MIS), so smooth surfaces under area lights converge from the light samples.

register(mi, dr) after mi.set_variant (compare.load_mitsuba calls it).
"""


MIN_ROUGHNESS = 0.05  # restir_frame::MIN_ROUGHNESS


def register(mi, dr):
    class GltfPbr(mi.BSDF):
        def __init__(self, props):
            mi.BSDF.__init__(self, props)
            b = props["base_color"]
            # An rgb arrives as a colour, a texture as a texture.
            self.base = b if isinstance(b, mi.Texture) else None
            self.base_rgb = None if self.base is not None else mi.Color3f(b[0], b[1], b[2])
            self.roughness = float(props["roughness"])
            self.metallic = float(props["metallic"])
            # Per texel, roughness in green and metallic in blue (convert.py's
            # _gloss_texture: the factors applied; the floor after filtering, here).
            self.gloss = props["gloss"] if props.has_property("gloss") else None
            flags = mi.BSDFFlags.DiffuseReflection | mi.BSDFFlags.GlossyReflection | mi.BSDFFlags.FrontSide
            self.m_components = [flags]
            self.m_flags = flags

        def _f(self, si, wo, active):
            """The BRDF (without the cosine) from si.wi (toward the camera) to wo."""
            if self.gloss is not None:
                rm = self.gloss.eval(si, active)
                r, m = dr.maximum(rm.y, MIN_ROUGHNESS), rm.z
            else:
                r, m = self.roughness, self.metallic
            a2 = r * r * r * r
            cos_l = mi.Frame3f.cos_theta(wo)
            cos_v = dr.maximum(mi.Frame3f.cos_theta(si.wi), 0.0)
            h = dr.normalize(wo + si.wi)
            cos_h = h.z
            q = a2 * cos_h * cos_h + h.x * h.x + h.y * h.y
            dist = dr.select(cos_h > 0.0, a2 / (dr.pi * q * q), 0.0)
            vis = 1.0 / ((cos_l + dr.sqrt(a2 + (1.0 - a2) * cos_l * cos_l))
                         * (cos_v + dr.sqrt(a2 + (1.0 - a2) * cos_v * cos_v)))
            s = 1.0 - dr.maximum(dr.dot(si.wi, h), 0.0)
            s5 = s * s * s * s * s
            base = self.base.eval(si, active) if self.base is not None else self.base_rgb
            f0 = 0.04 * (1.0 - m) + base * m
            fresnel = f0 + (1.0 - f0) * s5
            diffuse = (1.0 - m) * (1.0 - (0.04 + 0.96 * s5)) / dr.pi
            f = base * diffuse + fresnel * (dist * vis)
            return dr.select(active & (cos_l > 0.0), f, 0.0)

        def eval(self, ctx, si, wo, active=True):
            return self._f(si, wo, active) * dr.maximum(mi.Frame3f.cos_theta(wo), 0.0)

        def pdf(self, ctx, si, wo, active=True):
            return dr.select(active, mi.warp.square_to_cosine_hemisphere_pdf(wo), 0.0)

        def eval_pdf(self, ctx, si, wo, active=True):
            return self.eval(ctx, si, wo, active), self.pdf(ctx, si, wo, active)

        def sample(self, ctx, si, sample1, sample2, active=True):
            wo = mi.warp.square_to_cosine_hemisphere(sample2)
            pdf = mi.warp.square_to_cosine_hemisphere_pdf(wo)
            bs = mi.BSDFSample3f()
            bs.wo = wo
            bs.pdf = pdf
            bs.eta = 1.0
            bs.sampled_type = mi.UInt32(+mi.BSDFFlags.DiffuseReflection)
            bs.sampled_component = mi.UInt32(0)
            ok = active & (pdf > 0.0) & (mi.Frame3f.cos_theta(si.wi) > 0.0)
            value = self._f(si, wo, ok) * mi.Frame3f.cos_theta(wo) / dr.maximum(pdf, 1e-20)
            return bs, dr.select(ok, value, 0.0)

        def traverse(self, callback):
            pass

        def to_string(self):
            return f"GltfPbr[roughness={self.roughness}, metallic={self.metallic}]"

    mi.register_bsdf("gltf_pbr", lambda props: GltfPbr(props))
