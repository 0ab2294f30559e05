//! Emissive triangles (area lights). Lambert's closed form for the irradiance from an
//! unoccluded polygon checks the area-light mathematics: the Monte Carlo reference and
//! the estimator's mean must match it, and a triangle sampler with the wrong density must
//! not (the check has power). The hard cases (docs/numerics.md) each have an answer.

mod common;
use common::*;
use glam::{DVec3, Vec3};
use restir_cpu::geometry::{light_point, luminance, unshadowed_at};
use restir_cpu::lights::triangle_uv;
use restir_cpu::reference::{reference_with_error, REFERENCE_SAMPLES};
use restir_frame::rng::{rng_key, rng_u32};
use restir_frame::*;
use restir_scene::Scene;

const SIZE: u32 = 24;
const LE: f64 = 2.0;
const ALBEDO: f64 = 0.5;

/// A grey floor (z = 0, x and y in -2..2) seen from above by an orthographic camera over
/// x in -1.9..0.9, and one emissive quad `emitter` (origin, edge_u, edge_v) out of view.
fn floor_with(emitter: &str) -> String {
    format!(
        r#"
[film]
width = {SIZE}
height = {SIZE}
exposure = 1.0

[camera]
projection = "orthographic"
position = [-0.5, 0.0, 5.0]
look_at = [-0.5, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
view_width = 2.8

[materials.grey]
albedo = [{ALBEDO}, {ALBEDO}, {ALBEDO}]

[materials.light]
albedo = [0.5, 0.5, 0.5]
emission = [{LE}, {LE}, {LE}]

[[quads]]
origin = [-2.0, -2.0, 0.0]
edge_u = [4.0, 0.0, 0.0]
edge_v = [0.0, 4.0, 0.0]
material = "grey"

[[quads]]
{emitter}
material = "light"
"#
    )
}

/// A 1 x 1 emitter at height 1 beside the view, facing down.
const ABOVE: &str = "origin = [1.0, -0.5, 1.0]\nedge_u = [0.0, 1.0, 0.0]\nedge_v = [1.0, 0.0, 0.0]";

/// The quad's corners as a polygon.
fn corners(s: &Scene) -> Vec<DVec3> {
    let q = s
        .primitives
        .iter()
        .find(|p| s.materials[p.material as usize].emission != [0.0; 3])
        .unwrap();
    let (p, u, v) = (
        Vec3::from(q.p).as_dvec3(),
        Vec3::from(q.u).as_dvec3(),
        Vec3::from(q.v).as_dvec3(),
    );
    vec![p, p + u, p + u + v, p + v]
}

/// Lambert's formula: the irradiance at x (normal n) from a polygon of radiance le wholly
/// above x's horizon, E = le / 2 sum over edges of the angle the edge subtends times n .
/// the unit normal of the plane through x and the edge.
fn lambert(x: DVec3, n: DVec3, poly: &[DVec3], le: f64) -> f64 {
    let mut s = 0.0;
    for i in 0..poly.len() {
        let a = (poly[i] - x).normalize();
        let b = (poly[(i + 1) % poly.len()] - x).normalize();
        let c = a.cross(b);
        if c.length() > 0.0 {
            s += a.dot(b).clamp(-1.0, 1.0).acos() * n.dot(c.normalize());
        }
    }
    (0.5 * le * s).abs()
}

/// The exact radiance of every pixel (albedo / pi times Lambert's irradiance; 0 for sky).
fn exact(s: &Scene) -> Vec<f64> {
    let u = s.frame_uniforms(&Settings::default(), SIZE, SIZE, 0);
    let poly = corners(s);
    (0..SIZE * SIZE)
        .map(|i| {
            let g = restir_cpu::gbuffer_pixel(s, &u, i % SIZE, i / SIZE);
            assert!(g.hit != 0, "every pixel sees the floor");
            let (x, n) = (
                Vec3::from(g.position).as_dvec3(),
                Vec3::from(g.normal).as_dvec3(),
            );
            ALBEDO / std::f64::consts::PI * lambert(x, n, &poly, LE)
        })
        .collect()
}

/// RIS alone (32 candidates, unbiased: its visibility pass), with seed `seed`.
fn ris_alone(seed: u32) -> Settings {
    Settings {
        seed,
        temporal: false,
        spatial: false,
        unbiased: true,
        ..Settings::default()
    }
}

/// Mean and standard error of the image means of `runs` images, over the exact one's mean.
fn ratio(runs: &[Vec<f64>], exact: &[f64]) -> (f64, f64) {
    let e: f64 = exact.iter().sum::<f64>() / exact.len() as f64;
    let m: Vec<f64> = runs
        .iter()
        .map(|r| r.iter().sum::<f64>() / r.len() as f64 / e)
        .collect();
    let k = m.len() as f64;
    let mean = m.iter().sum::<f64>() / k;
    let var = m.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (k - 1.0);
    (mean, (var / k).sqrt())
}

/// Per pixel, `n` samples of each emitter triangle through `point` (from two random
/// numbers to barycentrics), each weighted area / n: batch `b` of an estimate.
fn sampled(s: &Scene, b: u32, n: u32, point: impl Fn(u32, u32) -> (f32, f32)) -> Vec<f64> {
    let u = s.frame_uniforms(&Settings::default(), SIZE, SIZE, 0);
    (0..SIZE * SIZE)
        .map(|i| {
            let g = restir_cpu::gbuffer_pixel(s, &u, i % SIZE, i / SIZE);
            let key = rng_key(i, b, 0, 99, 1);
            let mut sum = 0.0;
            for (t, l) in s.lights.iter().enumerate() {
                for j in 0..n {
                    let (a, c) = point(
                        rng_u32(key, 2 * (t as u32 * n + j)),
                        rng_u32(key, 2 * (t as u32 * n + j) + 1),
                    );
                    sum +=
                        luminance(unshadowed_at(s, &g, l, a, c)) as f64 * l.area as f64 / n as f64;
                }
            }
            sum
        })
        .collect()
}

#[test]
fn lambert_formula_matches_the_reference_and_the_estimator() {
    let s = scene_from(&floor_with(ABOVE));
    assert_eq!(s.lights.len(), 2, "the quad is two triangle lights");
    let want = exact(&s);
    // The Monte Carlo reference, pixel by pixel within its own standard errors.
    let u = s.frame_uniforms(&Settings::default(), SIZE, SIZE, 0);
    let r = reference_with_error(&s, &u, REFERENCE_SAMPLES);
    let mut z_max = 0.0f64;
    for (i, w) in want.iter().enumerate() {
        let got = restir_eval::luminance(&r.image[i]);
        let se = r.std_error[i][3] as f64;
        assert!(
            se > 0.0 && se < 0.01 * w,
            "pixel {i}: standard error {se} of {w}"
        );
        z_max = z_max.max(((got - w) / se).abs());
    }
    assert!(
        z_max < 5.0,
        "the reference is {z_max:.1} standard errors from Lambert"
    );
    // The renderer's mean (CPU twin, RIS alone, 16 seeds) within 4 standard errors.
    let runs: Vec<Vec<f64>> = (0..16)
        .map(|seed| {
            let st = cpu_frames(&s, &ris_alone(seed), SIZE, SIZE, 1);
            st.image.iter().map(restir_eval::luminance).collect()
        })
        .collect();
    let (m, se) = ratio(&runs, &want);
    eprintln!("reference max |z| {z_max:.2}; RIS mean / Lambert {m:.5} +- {se:.5}");
    assert!(
        se < 0.01 && (m - 1.0).abs() < 4.0 * se,
        "RIS mean / Lambert = {m:.5} +- {se:.5}"
    );
}

#[test]
fn a_triangle_sampler_of_the_wrong_density_fails_the_lambert_check() {
    let s = scene_from(&floor_with(ABOVE));
    let want = exact(&s);
    let lattice = |r: u32, _: u32| {
        let uv = triangle_uv(r);
        let l = Light {
            area: 1.0,
            edge1: [1.0, 0.0, 0.0],
            edge2: [0.0, 1.0, 0.0],
            ..Light::default()
        };
        let p = light_point(&l, uv);
        (p.x, p.y)
    };
    // The classic mistake: b uniform on (0, 1 - a) crowds points toward the far corner.
    let crowded = |r1: u32, r2: u32| {
        let a = (r1 >> 8) as f32 / 16777216.0;
        (a, (r2 >> 8) as f32 / 16777216.0 * (1.0 - a))
    };
    let good: Vec<Vec<f64>> = (0..64).map(|b| sampled(&s, b, 4, lattice)).collect();
    let bad: Vec<Vec<f64>> = (0..64).map(|b| sampled(&s, b, 4, crowded)).collect();
    let (m, se) = ratio(&good, &want);
    assert!((m - 1.0).abs() < 4.0 * se, "the lattice: {m:.5} +- {se:.5}");
    let (mb, seb) = ratio(&bad, &want);
    eprintln!("lattice {m:.5} +- {se:.5}; crowded {mb:.5} +- {seb:.5}");
    assert!(
        (mb - 1.0).abs() > 10.0 * seb,
        "the crowded sampler passed: {mb:.5} +- {seb:.5}"
    );
}

/// A scene of one emissive quad (radiance LE, facing `edge_u x edge_v`) and nothing else
/// but a far floor (which changes nothing: offsets are local to each ray).
fn emitter_alone(quad: &str) -> Scene {
    scene_from(
        &floor_with(quad).replace("origin = [-2.0, -2.0, 0.0]", "origin = [-2.0, -2.0, -50.0]"),
    )
}

/// A receiver at x with normal n (albedo ALBEDO), as the G-buffer would hold it.
fn receiver(x: [f32; 3], n: [f32; 3]) -> GBufferEntry {
    GBufferEntry {
        position: x,
        depth: 1.0,
        normal: Vec3::from(n).normalize().into(),
        // Set to the floor by `estimate_at` (not an emitter: it adds no radiance of its own).
        hit: 0,
        albedo: [ALBEDO as f32; 3],
        ..Default::default()
    }
}

/// RIS alone (32 candidates) at hand-made receivers, `runs` seeds on the CPU twin: each
/// receiver's (mean, standard error) of luminance, and whether every value was finite.
fn estimate_at(s: &Scene, at: &[GBufferEntry], runs: u32) -> (Vec<(f64, f64)>, bool) {
    let w = at.len() as u32;
    let floor = s
        .primitives
        .iter()
        .position(|p| s.materials[p.material as usize].emission == [0.0; 3]);
    let at: Vec<GBufferEntry> = at
        .iter()
        .map(|g| GBufferEntry {
            hit: floor.unwrap() as u32 + 1,
            ..*g
        })
        .collect();
    let mut st = FrameState::new(w, 1);
    let (mut sum, mut sq, mut finite) = (vec![0.0f64; at.len()], vec![0.0f64; at.len()], true);
    for seed in 0..runs {
        let set = ris_alone(seed);
        let u = s.frame_uniforms(&set, w, 1, 0);
        st.begin_frame();
        st.gbuffer_current = at.clone();
        for d in set.schedule().iter().filter(|d| d.pass != Pass::Gbuffer) {
            restir_cpu::run_dispatch(s, &u, d, &mut st);
        }
        for (i, p) in st.image.iter().enumerate() {
            let v = restir_eval::luminance(p);
            finite &= v.is_finite();
            sum[i] += v;
            sq[i] += v * v;
        }
    }
    let k = runs as f64;
    let stats = sum
        .iter()
        .zip(&sq)
        .map(|(&s1, &s2)| {
            let m = s1 / k;
            (m, ((s2 / k - m * m).max(0.0) / (k - 1.0)).sqrt())
        })
        .collect();
    (stats, finite)
}

/// Each hard case's answer: 0 exactly where no point of the emitter can light the receiver
/// (behind it, edge-on, in the receiver's plane), else Lambert's formula, which the mean
/// must match within 4 standard errors (and the estimate stay finite).
#[test]
fn hard_area_light_cases_have_their_answers() {
    let cases: [(&str, &str, Vec<GBufferEntry>); 5] = [
        // The scene is about 51 across: an emitter of area 1e-8 of its square, at distance 1.
        (
            "tiny emitter",
            "origin = [0.0, 0.0, 1.0]\nedge_u = [0.0, 5e-3, 0.0]\nedge_v = [5e-3, 0.0, 0.0]",
            vec![
                receiver([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
                receiver([0.7, -0.3, 0.2], [0.2, 0.1, 1.0]),
            ],
        ),
        // A 2 x 2 emitter 0.1 and 0.05 above the receiver (500 and 1000 shadow-ray offsets:
        // RAY_EPS times the receivers' view depth 1).
        (
            "large emitter almost touching",
            "origin = [-1.0, -1.0, 0.1]\nedge_u = [0.0, 2.0, 0.0]\nedge_v = [2.0, 0.0, 0.0]",
            vec![
                receiver([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
                receiver([0.3, 0.2, 0.05], [0.0, 0.0, 1.0]),
            ],
        ),
        // A wall standing on the receivers' plane, facing them: 0.5 and 0.1 from its foot.
        (
            "emitter touching the receiver plane",
            "origin = [1.0, -1.0, 0.0]\nedge_u = [0.0, 0.0, 1.0]\nedge_v = [0.0, 2.0, 0.0]",
            vec![
                receiver([0.5, 0.0, 0.0], [0.0, 0.0, 1.0]),
                receiver([0.9, 0.3, 0.0], [0.0, 0.0, 1.0]),
            ],
        ),
        // Seen from its back, from its own plane (facing it, and lying in it), and from a
        // hair below its plane (nearly edge-on: Lambert's small answer).
        (
            "back, edge-on, coplanar",
            ABOVE,
            vec![
                receiver([1.5, 0.0, 2.0], [0.0, 0.0, -1.0]),
                receiver([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
                receiver([0.0, 0.0, 1.0], [0.0, 0.0, -1.0]),
                receiver([0.0, 0.0, 0.999], [1.0, 0.0, 0.0]),
            ],
        ),
        (
            "far and grazing",
            ABOVE,
            vec![
                receiver([-40.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
                receiver([0.5, 0.0, 0.0], [0.0, 0.0, 1.0]),
            ],
        ),
    ];
    for (name, quad, at) in cases {
        let s = emitter_alone(quad);
        let poly = corners(&s);
        let (est, finite) = estimate_at(&s, &at, 16384);
        assert!(finite, "{name}: a value is not finite");
        for (g, (m, se)) in at.iter().zip(est) {
            let x = Vec3::from(g.position).as_dvec3();
            let n = Vec3::from(g.normal).as_dvec3();
            // Lambert needs the polygon on or above the horizon and x in front of it.
            let above = poly.iter().all(|p| n.dot(*p - x) >= 0.0)
                && poly.iter().any(|p| n.dot(*p - x) > 0.0);
            let e = s.lights[0];
            let front = Vec3::from(e.edge1)
                .cross(Vec3::from(e.edge2))
                .as_dvec3()
                .dot(x - poly[0])
                > 0.0;
            let lit = above && front;
            let want = if lit {
                ALBEDO / std::f64::consts::PI * lambert(x, n, &poly, LE)
            } else {
                0.0
            };
            eprintln!(
                "{name} at {:?}: {m:.6e} +- {se:.2e}, answer {want:.6e}",
                g.position
            );
            if want == 0.0 {
                assert_eq!(m, 0.0, "{name} at {:?}: no light can arrive", g.position);
            } else {
                assert!(
                    se < 0.05 * want,
                    "{name} at {:?}: standard error {se:.2e} of {want:.2e}",
                    g.position
                );
                assert!(
                    (m - want).abs() < 4.0 * se,
                    "{name} at {:?}: {m:.6e} +- {se:.2e}, answer {want:.6e}",
                    g.position
                );
            }
        }
    }
}
