//! Rays, intersections, reprojection and shading terms: the twin of
//! `shaders/shared/geometry.wgsl`, line for line.

use glam::Vec3;
use restir_frame::*;
use restir_scene::Scene;

pub const INV_PI: f32 = std::f32::consts::FRAC_1_PI;

#[inline]
pub fn v3(a: [f32; 3]) -> Vec3 {
    Vec3::from(a)
}

#[inline]
pub fn luminance(c: Vec3) -> f32 {
    c.dot(v3(LUMINANCE))
}

/// Distance along a unit direction to a sphere, or infinity; hits at t <= tmin are ignored.
#[inline(always)]
pub fn hit_sphere(c: Vec3, r: f32, o: Vec3, d: Vec3, tmin: f32) -> f32 {
    // Ray Tracing Gems ch. 7: the closest-approach form keeps precision for small spheres.
    let oc = o - c;
    let b = oc.dot(d);
    let qc = oc - d * b;
    let h = r * r - qc.dot(qc);
    if h < 0.0 {
        return f32::INFINITY;
    }
    let s = h.sqrt();
    let t0 = -b - s;
    if t0 > tmin {
        return t0;
    }
    let t1 = -b + s;
    if t1 > tmin {
        return t1;
    }
    f32::INFINITY
}

/// Distance to a parallelogram (or with `triangle` the triangle p, p + u, p + v) and the
/// hit's (a, b) coordinates along its edges. Zero-area shapes are never hit.
#[inline(always)]
pub fn hit_quad(
    p: Vec3,
    u: Vec3,
    v: Vec3,
    o: Vec3,
    d: Vec3,
    tmin: f32,
    triangle: bool,
) -> (f32, f32, f32) {
    let miss = (f32::INFINITY, 0.0, 0.0);
    let n = u.cross(v);
    let denom = n.dot(d);
    if denom == 0.0 {
        return miss;
    }
    let t = n.dot(p - o) / denom;
    if !(t > tmin) {
        return miss;
    }
    let h = o + d * t - p;
    let nn = n.dot(n);
    let a = n.dot(h.cross(v)) / nn;
    let b = n.dot(u.cross(h)) / nn;
    // Edges widened by EDGE_EPS of the shape's own size: shapes that share an edge then
    // overlap instead of letting a ray through the rounding gap (docs/numerics.md).
    let (lo, hi) = (-EDGE_EPS, 1.0 + EDGE_EPS);
    if !(a >= lo && a <= hi && b >= lo && b <= hi) || (triangle && a + b > hi) {
        return miss;
    }
    (t, a, b)
}

#[inline(always)]
pub fn hit_primitive(p: &Primitive, o: Vec3, d: Vec3, tmin: f32) -> f32 {
    if p.kind == PRIM_SPHERE {
        hit_sphere(v3(p.p), p.radius, o, d, tmin)
    } else {
        hit_quad(
            v3(p.p),
            v3(p.u),
            v3(p.v),
            o,
            d,
            tmin,
            p.kind == PRIM_TRIANGLE,
        )
        .0
    }
}

/// The point of sample `uv` on light l: a point light's position, or the lattice point on
/// a triangle (`lights::triangle_uv`).
pub fn light_point(l: &Light, uv: u32) -> Vec3 {
    let p = Vec3::from(l.position);
    if l.area <= 0.0 {
        return p;
    }
    let (a, b) = lattice_ab(uv);
    p + Vec3::from(l.edge1) * a + Vec3::from(l.edge2) * b
}

/// The largest coordinate magnitude of p.
#[inline]
pub fn max_abs(p: Vec3) -> f32 {
    p.x.abs().max(p.y.abs()).max(p.z.abs())
}

/// How far shadow rays from surface g start off it: RAY_EPS of the scale of the hit's
/// rounding error, its largest coordinate and its view depth (the primary ray's length
/// along the view axis, which bounds the camera's coordinates' part). Local to the hit,
/// so that no far object changes it (docs/numerics.md).
#[inline]
pub fn hit_eps(g: &GBufferEntry) -> f32 {
    RAY_EPS * max_abs(v3(g.position)).max(g.depth)
}

/// The offset of a shadow ray from surface g to light point y: the hit's, or RAY_EPS of
/// y's largest coordinate where that is more (the ray stops this short of y).
#[inline]
pub fn ray_eps(g: &GBufferEntry, y: Vec3) -> f32 {
    hit_eps(g).max(RAY_EPS * max_abs(y))
}

/// f_q(y) without visibility, RGB, for sample `uv` of light l: f_r * I * cos / d^2 for a
/// point light, f_r * Le * cos * cos_l / d^2 for a point on an emissive triangle (area
/// measure; zero behind it: one-sided), f_r * E * cos for a directional light (`area` < 0;
/// restir_scene's directional.rs), f_r the surface's `brdf`. Within the ray's offset
/// (`ray_eps`) of a light the falloff is held at 1 / eps^2 (docs/numerics.md), which
/// bounds every weight.
pub fn unshadowed(scene: &Scene, g: &GBufferEntry, l: &Light, uv: u32) -> Vec3 {
    let (a, b) = lattice_ab(uv);
    unshadowed_at(scene, g, l, a, b)
}

/// The barycentrics of sample `uv`'s lattice point on a triangle (`light_point`).
pub fn lattice_ab(uv: u32) -> (f32, f32) {
    let a = ((uv & 0xffff) as f32 + 0.5) * (1.0 / 65536.0);
    let b = ((uv >> 16) as f32 + 0.5) * (1.0 / 65536.0);
    (a, b)
}

/// `unshadowed` at the point (a, b) of light l along its edges (a point light: its
/// position): the reference's continuous points, the passes' lattice points.
pub fn unshadowed_at(scene: &Scene, g: &GBufferEntry, l: &Light, a: f32, b: f32) -> Vec3 {
    let y = match l.area <= 0.0 {
        true => v3(l.position),
        false => v3(l.position) + v3(l.edge1) * a + v3(l.edge2) * b,
    };
    let to = y - v3(g.position);
    let d2 = to.dot(to);
    if !(d2 > 0.0) {
        return Vec3::ZERO;
    }
    let d = d2.sqrt();
    let cos = v3(g.normal).dot(to) / d;
    if !(cos > 0.0) {
        return Vec3::ZERO;
    }
    let mut e = v3(l.emission);
    if l.area > 0.0 {
        // |edge1 x edge2| = 2 area.
        let cos_l = -v3(l.edge1).cross(v3(l.edge2)).dot(to) / (d * (2.0 * l.area));
        if !(cos_l > 0.0) {
            return Vec3::ZERO;
        }
        e *= cos_l;
        if l.uv != 0 {
            e *= crate::textures::emitter_colour(scene, l.uv - 1, a, b);
        }
    } else if l.area == 0.0 && l.edge1 != [0.0; 3] {
        // A spot light: edge1 its axis, edge2 its falloff's scale and offset.
        let ramp = (-v3(l.edge1).dot(to) / d * l.edge2[0] + l.edge2[1]).clamp(0.0, 1.0);
        e *= ramp * ramp;
    }
    // A directional light (area < 0) has no falloff.
    let eps = ray_eps(g, y);
    let falls = if l.area < 0.0 {
        cos
    } else {
        cos / d2.max(eps * eps)
    };
    brdf(g, to / d, cos) * e * falls
}

/// The BRDF at surface g toward unit wi (cos_i = n . wi > 0), to its `view`: albedo / pi,
/// or glTF 2.0's metallic-roughness BRDF for a glossy hit (`brdf` in geometry.wgsl).
pub fn brdf(g: &GBufferEntry, wi: Vec3, cos_i: f32) -> Vec3 {
    if g.gloss == 0 {
        return v3(g.albedo) * INV_PI;
    }
    let (n, view) = (v3(g.normal), v3(g.view));
    let (roughness, metallic) = unpack_gloss(g.gloss);
    let a2 = roughness * roughness * roughness * roughness;
    let cos_o = n.dot(view).max(0.0);
    let mut h = wi + view;
    let hl = h.length();
    h = if hl > 0.0 { h / hl } else { n };
    // cos_h^2 (a2 - 1) + 1 without its cancellation; zero below n (`brdf` in
    // geometry.wgsl).
    let cos_h = n.dot(h);
    let mut dist = 0.0;
    if hl > 0.0 && cos_h > 0.0 {
        let c = n.cross(h);
        let q = a2 * cos_h * cos_h + c.dot(c);
        dist = a2 / (std::f32::consts::PI * q * q);
    }
    let vis = 1.0
        / ((cos_i + (a2 + (1.0 - a2) * cos_i * cos_i).sqrt())
            * (cos_o + (a2 + (1.0 - a2) * cos_o * cos_o).sqrt()));
    let s = 1.0 - view.dot(h).max(0.0);
    let s5 = s * s * s * s * s;
    let f0 = Vec3::splat(DIELECTRIC_F0 * (1.0 - metallic)) + v3(g.albedo) * metallic;
    let fresnel = f0 + (1.0 - f0) * s5;
    let diffuse = (1.0 - metallic) * (1.0 - (DIELECTRIC_F0 + (1.0 - DIELECTRIC_F0) * s5)) * INV_PI;
    v3(g.albedo) * diffuse + fresnel * (dist * vis)
}

/// (roughness, metallic) of a G-buffer's `gloss` (`unpack_gloss` in geometry.wgsl).
pub fn unpack_gloss(gloss: u32) -> (f32, f32) {
    let k = 1.0 / 65535.0;
    ((gloss & 0xffff) as f32 * k, (gloss >> 16) as f32 * k)
}

/// A G-buffer's `gloss` of a glossy material's roughness and metallic (`pack_gloss`).
pub fn pack_gloss(roughness: f32, metallic: f32) -> u32 {
    (roughness * 65535.0 + 0.5) as u32 | (((metallic * 65535.0 + 0.5) as u32) << 16)
}

/// The target function p_hat_q(y): the luminance of the unshadowed integrand.
pub fn target_fn(scene: &Scene, g: &GBufferEntry, y: Sample) -> f32 {
    if y.light == NO_LIGHT || g.hit == 0 {
        return 0.0;
    }
    luminance(unshadowed(scene, g, &scene.lights[y.light as usize], y.uv))
}

pub fn primary_ray(c: &Camera, w: u32, h: u32, x: u32, y: u32) -> (Vec3, Vec3) {
    let sx = ((x as f32 + 0.5) / w as f32) * 2.0 - 1.0;
    let sy = 1.0 - ((y as f32 + 0.5) / h as f32) * 2.0;
    let offset = v3(c.right) * (sx * c.half_w) + v3(c.up) * (sy * c.half_h);
    if c.kind == CAMERA_PERSPECTIVE {
        (v3(c.position), (v3(c.forward) + offset).normalize())
    } else {
        (v3(c.position) + offset, v3(c.forward))
    }
}

/// The pixel that sees `p` through camera `c`, and p's view depth there.
pub fn project(c: &Camera, w: u32, h: u32, p: Vec3) -> Option<(u32, u32, f32)> {
    let l = p - v3(c.position);
    let lx = l.dot(v3(c.right));
    let ly = l.dot(v3(c.up));
    let lz = l.dot(v3(c.forward));
    let (sx, sy) = if c.kind == CAMERA_PERSPECTIVE {
        if !(lz > 0.0) {
            return None;
        }
        (lx / (lz * c.half_w), ly / (lz * c.half_h))
    } else {
        (lx / c.half_w, ly / c.half_h)
    };
    let fx = (sx + 1.0) * 0.5 * w as f32;
    let fy = (1.0 - sy) * 0.5 * h as f32;
    if !(fx >= 0.0 && fx < w as f32 && fy >= 0.0 && fy < h as f32) {
        return None;
    }
    Some((fx as u32, fy as u32, lz))
}

/// Whether `other` is similar enough to `g` to reuse its reservoir; `depth` is g's view
/// depth in the camera `other` was rendered with.
pub fn similar(g: &GBufferEntry, other: &GBufferEntry, depth: f32) -> bool {
    other.hit != 0
        && v3(g.normal).dot(v3(other.normal)) >= COS_NORMAL_THRESHOLD
        && (other.depth - depth).abs() <= DEPTH_THRESHOLD * depth.abs()
}

pub fn checker_albedo(m: &Material, coord: Vec3) -> [f32; 3] {
    if m.checker_size > 0.0 {
        let c = (coord / m.checker_size).floor();
        // i32 with wrapping sums, as WGSL computes it.
        let parity = (c.x as i32)
            .wrapping_add(c.y as i32)
            .wrapping_add(c.z as i32)
            & 1;
        if parity == 0 {
            m.albedo
        } else {
            m.albedo2
        }
    } else {
        m.albedo
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quad_and_triangle_edges_are_widened_by_edge_eps_and_no_more() {
        let (p, u, v) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let down = Vec3::new(0.0, 0.0, -1.0);
        let at =
            |x: f32, y: f32, tri: bool| hit_quad(p, u, v, Vec3::new(x, y, 1.0), down, 0.0, tri).0;
        assert_eq!(at(0.5, 0.5, false), 1.0);
        assert_eq!(at(1.0 + 0.5 * EDGE_EPS, 0.5, false), 1.0);
        assert!(at(1.0 + 3.0 * EDGE_EPS, 0.5, false).is_infinite());
        assert!(at(-3.0 * EDGE_EPS, 0.5, false).is_infinite());
        assert_eq!(at(0.5, 0.5 + 0.4 * EDGE_EPS, true), 1.0);
        assert!(at(0.5, 0.5 + 3.0 * EDGE_EPS, true).is_infinite());
        // A ray in the quad's plane, and one from behind its start, never hit.
        assert!(
            hit_quad(p, u, v, Vec3::new(0.5, 0.5, 0.0), Vec3::X, 0.0, false)
                .0
                .is_infinite()
        );
        assert!(
            hit_quad(p, u, v, Vec3::new(0.5, 0.5, -1.0), down, 0.0, false)
                .0
                .is_infinite()
        );
    }

    #[test]
    fn a_small_far_sphere_keeps_its_precision() {
        // The closest-approach form: a 1e-3 sphere at 1e4 is hit at 1e4 - 1e-3 to f32 precision.
        let t = hit_sphere(
            Vec3::new(0.0, 0.0, -1e4),
            1e-3,
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, -1.0),
            0.0,
        );
        assert!((t - (1e4 - 1e-3)).abs() <= 2e-3, "t = {t}");
        assert!(hit_sphere(
            Vec3::new(0.0, 2e-3, -1e4),
            1e-3,
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, -1.0),
            0.0
        )
        .is_infinite());
    }

    #[test]
    fn every_pixel_centre_projects_back_to_its_pixel() {
        for kind in [CAMERA_ORTHOGRAPHIC, CAMERA_PERSPECTIVE] {
            let c = Camera {
                position: [1.0, 2.0, 3.0],
                kind,
                right: [1.0, 0.0, 0.0],
                half_w: 0.7,
                up: [0.0, 0.0, 1.0],
                half_h: 0.4,
                forward: [0.0, 1.0, 0.0],
                pad0: 0,
            };
            let (w, h) = (37, 21);
            for y in 0..h {
                for x in 0..w {
                    let (o, d) = primary_ray(&c, w, h, x, y);
                    let (px, py, depth) = project(&c, w, h, o + d * 5.0).expect("on screen");
                    assert_eq!((px, py), (x, y), "kind {kind}");
                    assert!(depth > 0.0);
                }
            }
        }
    }
}
