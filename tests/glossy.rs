//! Glossy materials: glTF 2.0's metallic-roughness BRDF (its Appendix B). The exact
//! reference on a floor under a point light is checked against the BRDF written here from
//! the specification's own form (mixes of a dielectric and a metal); the twin's `brdf`
//! reflects at most what it receives and is reciprocal; bad factors are refused by name;
//! a scene without glossy materials keeps the Lambertian path. GPU = CPU and verify:
//! scenes/glossy.toml and scenes/moving_glossy.toml (tests/gpu_vs_cpu.rs, tests/verify.rs,
//! tests/motion.rs).

mod common;
use common::*;
use glam::{DVec3, Vec3};
use restir_frame::*;

/// A floor (z = 0) of material `m` seen from above by an orthographic camera (the view
/// straight up), 4 x 4 units in 32 x 32 pixels, under a point light 1.5 up and 0.5 aside.
fn floor_scene(m: &str) -> String {
    format!(
        "[film]\nwidth = 32\nheight = 32\nexposure = 1.0
[camera]\nprojection = \"orthographic\"\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]\nview_width = 4.0
[materials.m]\n{m}
[[quads]]\norigin = [-2.0, -2.0, 0.0]\nedge_u = [4.0, 0.0, 0.0]\nedge_v = [0.0, 4.0, 0.0]\nmaterial = \"m\"
[[lights]]\nposition = [0.5, 0.0, 1.5]\ncolor = [1.0, 1.0, 1.0]\nintensity = 2.0\n"
    )
}

/// glTF 2.0's BRDF as its Appendix B composes it: the dielectric mix(diffuse, specular,
/// fresnel(0.04)), the metal specular times fresnel(base), mixed by metallic.
fn gltf_brdf(base: DVec3, metallic: f64, roughness: f64, n: DVec3, l: DVec3, v: DVec3) -> DVec3 {
    let alpha = roughness * roughness;
    let h = (l + v).normalize();
    let (nl, nv, nh, vh) = (n.dot(l), n.dot(v), n.dot(h), v.dot(h));
    let a2 = alpha * alpha;
    let d = a2 / (std::f64::consts::PI * (nh * nh * (a2 - 1.0) + 1.0).powi(2));
    let g1 = |c: f64| 2.0 * c / (c + (a2 + (1.0 - a2) * c * c).sqrt());
    let specular = g1(nl) * g1(nv) / (4.0 * nl * nv) * d;
    let schlick = |f0: DVec3| f0 + (DVec3::ONE - f0) * (1.0 - vh).powi(5);
    let diffuse = base / std::f64::consts::PI;
    let fd = schlick(DVec3::splat(0.04));
    let dielectric = diffuse * (DVec3::ONE - fd) + fd * specular;
    let metal = schlick(base) * specular;
    dielectric * (1.0 - metallic) + metal * metallic
}

/// A value as the G-buffer's 16 bits hold it.
fn q16(x: f64) -> f64 {
    (x * 65535.0 + 0.5).floor() / 65535.0
}

/// The exact reference on the floor, seen straight down and at 45 degrees (the views
/// (0, 0, 1) and (0, -1, 1) / sqrt 2: an oblique view tells n . h from v . h), against
/// `gltf_brdf` at each pixel's G-buffer point: a metal, a dielectric, half of each at the
/// least roughness (0.01 is raised to it).
#[test]
fn the_reference_under_a_point_light_is_the_gltf_brdf_computed_here() {
    for (base, metallic, roughness, used) in [
        ([1.0, 0.78, 0.34], 1.0, 0.3, 0.3),
        ([0.2, 0.5, 0.8], 0.0, 0.6, 0.6),
        ([0.9, 0.9, 0.9], 0.5, 0.01, MIN_ROUGHNESS as f64),
    ] {
        let m = format!("albedo = {base:?}\nmetallic = {metallic}\nroughness = {roughness}");
        let base = DVec3::from(base.map(|x: f32| x as f64));
        for (eye, up, v) in [
            ("[0.0, 0.0, 10.0]", "[0.0, 1.0, 0.0]", DVec3::Z),
            (
                "[0.0, -10.0, 10.0]",
                "[0.0, 0.0, 1.0]",
                DVec3::new(0.0, -1.0, 1.0).normalize(),
            ),
        ] {
            let text = floor_scene(&m)
                .replace("position = [0.0, 0.0, 10.0]", &format!("position = {eye}"))
                .replace("up = [0.0, 1.0, 0.0]", &format!("up = {up}"));
            let s = scene_from(&text);
            assert!(s.glossy);
            let u = s.frame_uniforms(&Settings::default(), 32, 32, 0);
            let img = restir_cpu::reference(&s, &u);
            let mut checked = 0;
            for (i, got) in img.iter().enumerate() {
                let g = restir_cpu::gbuffer_pixel(&s, &u, i as u32 % 32, i as u32 / 32);
                if g.hit == 0 {
                    continue;
                }
                let to = DVec3::new(0.5, 0.0, 1.5) - Vec3::from(g.position).as_dvec3();
                let (d, l) = (to.length(), to.normalize());
                let f = gltf_brdf(base, q16(metallic), q16(used), DVec3::Z, l, v);
                let want = f * 2.0 * l.z / (d * d);
                for c in 0..3 {
                    assert!(
                        (got[c] as f64 - want[c]).abs() <= 1e-4 * want[c] + 1e-7,
                        "{m}, eye {eye}: pixel {i} channel {c}: {} against {}",
                        got[c],
                        want[c]
                    );
                }
                checked += 1;
            }
            assert!(checked >= 700, "{checked} pixels on the floor");
        }
    }
}

/// A G-buffer entry at the origin, normal +z, viewed from `view`, of the given material.
fn surface(albedo: [f32; 3], metallic: f32, roughness: f32, view: Vec3) -> GBufferEntry {
    GBufferEntry {
        normal: [0.0, 0.0, 1.0],
        hit: 1,
        albedo,
        view: view.normalize().into(),
        gloss: restir_cpu::geometry::pack_gloss(roughness, metallic),
        ..Default::default()
    }
}

/// The hemisphere's direction at (cos theta, phi) cell (i, j) of an n x n grid (uniform in
/// solid angle: each cell 2 pi / n^2 sr).
fn direction(i: usize, j: usize, n: usize) -> Vec3 {
    let c = (i as f32 + 0.5) / n as f32;
    let s = (1.0 - c * c).sqrt();
    let phi = (j as f32 + 0.5) / n as f32 * std::f32::consts::TAU;
    Vec3::new(s * phi.cos(), s * phi.sin(), c)
}

/// The integral of f cos over the hemisphere (the directional albedo) from `view`.
fn reflected(g: &GBufferEntry, n: usize) -> f64 {
    let cell = std::f64::consts::TAU / (n * n) as f64;
    let mut sum = 0.0;
    for i in 0..n {
        for j in 0..n {
            let wi = direction(i, j, n);
            let f = restir_cpu::geometry::brdf(g, wi, wi.z);
            sum += f.max_element() as f64 * wi.z as f64 * cell;
        }
    }
    sum
}

/// White furnace: a white metal (Fresnel 1) reflects at most all it receives at every
/// view and roughness (GGX's single scattering loses some, never gains: a distribution
/// missing its 1/pi, or a visibility without its 1/(4 cos cos), reflects more than 1),
/// nearly all when smooth, and at roughness 1 and normal view exactly 1 - ln 2 (there
/// D = 1/pi and V = 1/(2 (1 + cos))). A white dielectric too, up to 45 degrees: at grazing
/// views glTF's model itself reflects more than it receives (its diffuse keeps
/// 1 - F(v.h) of each direction while the specular lobe takes F: 1.22 at roughness 0.3
/// and 80 degrees, from this test's integral and the formula of the first test alike).
#[test]
fn a_white_surface_reflects_at_most_what_it_receives() {
    for (metallic, views) in [(1.0, &[0.0f32, 45.0, 80.0][..]), (0.0, &[0.0, 45.0][..])] {
        for roughness in [0.3, 0.6, 1.0] {
            for &view_deg in views {
                let t = view_deg.to_radians();
                let g = surface(
                    [1.0; 3],
                    metallic,
                    roughness,
                    Vec3::new(t.sin(), 0.0, t.cos()),
                );
                let e = reflected(&g, 600);
                assert!(
                    e <= 1.0 + 2e-3 && e > 0.25,
                    "metallic {metallic}, roughness {roughness}, view {view_deg} deg: {e}"
                );
                match (metallic, roughness, view_deg) {
                    (1.0, 0.3, 0.0) => assert!(e > 0.98, "{e}"),
                    (1.0, 1.0, 0.0) => assert!((e - (1.0 - 2f64.ln())).abs() < 2e-3, "{e}"),
                    _ => {}
                }
            }
        }
    }
}

/// Reciprocity: f(wi -> wo) = f(wo -> wi) for the BRDF with its Fresnel on the half
/// vector, over pairs of directions of the hemisphere.
#[test]
fn the_brdf_is_reciprocal() {
    for (metallic, roughness) in [(0.0, 0.2), (1.0, 0.5), (0.4, 0.9)] {
        for (a, b) in [(3, 50), (10, 200), (17, 333), (25, 401)] {
            let (wa, wb) = (direction(a, b, 29), direction(b % 29, a * 7, 29));
            let albedo = [0.7, 0.4, 0.2];
            let f_ab =
                restir_cpu::geometry::brdf(&surface(albedo, metallic, roughness, wb), wa, wa.z);
            let f_ba =
                restir_cpu::geometry::brdf(&surface(albedo, metallic, roughness, wa), wb, wb.z);
            assert!(
                (f_ab - f_ba).abs().max_element() <= 1e-5 * f_ab.max_element(),
                "{f_ab} against {f_ba}"
            );
        }
    }
}

#[test]
fn bad_factors_are_refused_by_name() {
    for (m, field, value) in [
        ("roughness = 1.5", "materials.m.roughness", "1.5"),
        ("metallic = -0.1", "materials.m.metallic", "-0.1"),
        ("roughness = nan", "materials.m.roughness", "NaN"),
    ] {
        let text = floor_scene(&format!("albedo = [0.5, 0.5, 0.5]\n{m}"));
        let e = restir_scene::parse_scene(std::path::Path::new("x.toml"), &text)
            .err()
            .unwrap_or_else(|| panic!("{m} was taken"))
            .to_string();
        assert!(
            e.contains(field) && e.contains(value) && e.contains("[0, 1]"),
            "{e}"
        );
    }
}

/// A glossy lobe's peak raises the bound on a target (docs/numerics.md, 6.4e7 times a
/// Lambertian's at the least roughness): a light that a Lambertian floor takes is refused
/// over a smooth glossy one, by name, and taken over a rough one.
#[test]
fn a_smooth_highlight_lowers_the_brightest_light_allowed() {
    let bright = |m: &str| {
        let text = floor_scene(m).replace("intensity = 2.0", "intensity = 1e20");
        restir_scene::parse_scene(std::path::Path::new("x.toml"), &text)
    };
    assert!(bright("albedo = [0.5, 0.5, 0.5]").is_ok());
    assert!(bright("albedo = [0.5, 0.5, 0.5]\nroughness = 1.0").is_ok());
    let e = bright("albedo = [0.5, 0.5, 0.5]\nroughness = 0.05")
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("lights[0].intensity") && e.contains("too bright"),
        "{e}"
    );
}

/// A scene without `roughness` or `metallic` is Lambertian: no glossy pipeline, `gloss` 0
/// in every G-buffer entry; one factor alone makes a material glossy with the other's
/// default.
#[test]
fn a_material_without_factors_is_lambertian() {
    let s = scene_from(&floor_scene("albedo = [0.5, 0.5, 0.5]"));
    assert!(!s.glossy);
    assert_eq!(s.frame_uniforms(&Settings::default(), 32, 32, 0).glossy, 0);
    let u = s.frame_uniforms(&Settings::default(), 32, 32, 0);
    let g = restir_cpu::gbuffer_pixel(&s, &u, 16, 16);
    assert_eq!((g.hit != 0, g.gloss), (true, 0));
    let s = scene_from(&floor_scene("albedo = [0.5, 0.5, 0.5]\nmetallic = 1.0"));
    assert_eq!(
        (s.materials[0].roughness, s.materials[0].metallic),
        (1.0, 1.0)
    );
    let u = s.frame_uniforms(&Settings::default(), 32, 32, 0);
    assert_eq!(u.glossy, 1);
    let g = restir_cpu::gbuffer_pixel(&s, &u, 16, 16);
    assert_eq!(g.gloss, 0xffff_ffff);
    assert_eq!(g.view, [0.0, 0.0, 1.0]);
}

/// glTF's metallicRoughnessTexture: at each texel's centre the G-buffer holds the
/// factors times its green (roughness, held at the least) and blue (metallic) as the
/// bytes are, linear, not decoded from sRGB; with or without a base colour texture.
#[test]
fn a_metallic_roughness_texture_scales_the_factors_per_texel() {
    // With the base colour texture and alone (its texture coordinates read for it).
    for alone in [false, true] {
        gloss_texture_per_texel(alone);
    }
}

fn gloss_texture_per_texel(alone: bool) {
    let dir = tmp(&format!("gloss-texture-{alone}"));
    common::textures::gltf_square(&dir);
    let mut gltf = std::fs::read_to_string(dir.join("sq.gltf")).unwrap().replace(
        "\"metallicFactor\": 0.0}",
        "\"metallicFactor\": 0.8, \"roughnessFactor\": 0.9, \"metallicRoughnessTexture\": {\"index\": 0}}",
    );
    if alone {
        gltf = gltf.replace("\"baseColorTexture\": {\"index\": 0}, ", "");
    }
    std::fs::write(dir.join("sq.gltf"), gltf).unwrap();
    let s = common::textures::load(&dir, "[[meshes]]\nfile = \"sq.gltf\"\n")
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        !s.notes.iter().any(|n| n.contains("metallicRoughness")),
        "{:?}",
        s.notes
    );
    let u = s.frame_uniforms(&Settings::default(), 4, 4, 0);
    let t = common::textures::texels();
    for y in 0..4 {
        for x in 0..4 {
            let g = restir_cpu::gbuffer_pixel(&s, &u, x, y);
            let (r, m) = restir_cpu::geometry::unpack_gloss(g.gloss);
            let texel = t[(y * 4 + x) as usize];
            let want_r = (0.9 * texel[1] as f32 / 255.0).max(MIN_ROUGHNESS);
            let want_m = 0.8 * texel[2] as f32 / 255.0;
            assert!(
                (r - want_r).abs() < 2e-5 && (m - want_m).abs() < 2e-5,
                "pixel ({x}, {y}): ({r}, {m}) against ({want_r}, {want_m})"
            );
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
