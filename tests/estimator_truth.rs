//! Small exact checks of the estimator's parts: RIS alone on one pixel averages to that
//! pixel's radiance computed by hand, presampled light tiles hold lights distributed by
//! power, biased shading skips only rays whose answer is known. Each check is also run on
//! a deliberately wrong variant, to show that it can fail. (The light samplers' own
//! chi-square tests are beside them, in `restir_scene::lights`.)

mod common;
use common::*;
use restir_frame::*;
use restir_scene::*;

/// The chi-square quantile at 1 - 1e-3 (Wilson-Hilferty).
fn chi_square_critical(dof: f64) -> f64 {
    let z = 3.090;
    dof * (1.0 - 2.0 / (9.0 * dof) + z * (2.0 / (9.0 * dof)).sqrt()).powi(3)
}

/// Three lights over TINY: one overhead that the sphere hides from the chosen floor
/// point, two that light it.
const LIGHTS: [([f64; 3], [f64; 3]); 3] = [
    ([0.0, 0.0, 5.0], [10.0, 10.0, 10.0]),
    ([-3.0, 2.0, 3.0], [4.0, 1.0, 0.0]),
    ([3.0, -1.0, 2.0], [0.0, 2.0, 6.0]),
];

fn three_light_scene() -> Scene {
    let mut text = TINY.split("[[lights]]").next().unwrap().to_string();
    for (p, i) in LIGHTS {
        text += &format!(
            "[[lights]]\nposition = [{:?}, {:?}, {:?}]\ncolor = [{:?}, {:?}, {:?}]\nintensity = 1.0\n",
            p[0], p[1], p[2], i[0], i[1], i[2]
        );
    }
    scene_from(&text)
}

/// RIS alone with `m` candidates, its point lights weighed as `point_ris` says.
fn ris_alone(m: u32, point_ris: PointRis, seed: u32) -> Settings {
    Settings {
        candidates: m,
        point_ris,
        temporal: false,
        spatial: false,
        seed,
        ..Settings::default()
    }
}

/// RIS with `m` candidates (with 3 lights and m >= 3 grouped by light, `point_ris`,
/// counted or exact) and the visibility pass, on one pixel, over many seeds:
/// (mean luminance of f(y) W, its standard error, and the mean of p_hat(y) W taken
/// before the visibility pass: an estimator that forgets visibility).
fn ris_pixel(scene: &Scene, (px, py): (u32, u32), m: u32, point_ris: PointRis) -> (f64, f64, f64) {
    let seeds = 3000;
    let (mut sum, mut sum2, mut sum_unshadowed) = (0.0, 0.0, 0.0);
    let i = (py * 16 + px) as usize;
    for seed in 0..seeds {
        let s = ris_alone(m, point_ris, seed);
        let u = scene.frame_uniforms(&s, 16, 16, 0);
        let mut st = FrameState::new(16, 16);
        for d in s.schedule() {
            restir_cpu::run_dispatch(scene, &u, &d, &mut st);
            if d.pass == Pass::InitialRis && st.a[i].light != NO_LIGHT {
                let p_hat = restir_cpu::geometry::target_fn(
                    scene,
                    &st.gbuffer_current[i],
                    st.a[i].sample(),
                );
                sum_unshadowed += p_hat as f64 * st.a[i].w as f64;
            }
        }
        let v = restir_eval::luminance(&st.image[i]);
        sum += v;
        sum2 += v * v;
    }
    let n = seeds as f64;
    let mean = sum / n;
    let var = (sum2 / n - mean * mean).max(0.0) * n / (n - 1.0);
    (mean, (var / n).sqrt(), sum_unshadowed / n)
}

#[test]
fn ris_on_one_pixel_averages_to_its_radiance_by_hand() {
    let scene = three_light_scene();
    // Pixel (7, 5) looks at world (-0.25, 1.25): floor, just outside the sphere.
    let (px, py) = (7, 5);
    let (x, y) = (
        -4.0 + (px as f64 + 0.5) * 0.5,
        4.0 - (py as f64 + 0.5) * 0.5,
    );
    let lum = |c: [f64; 3]| 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
    let exact = lum(hand_radiance(x, y, &LIGHTS));
    // Some light is hidden from this pixel, so visibility matters here.
    let each: Vec<f64> = LIGHTS
        .iter()
        .map(|l| lum(hand_radiance(x, y, &[*l])))
        .collect();
    assert!(
        each.iter().any(|&v| v == 0.0) && each.iter().filter(|&&v| v > 0.0).count() >= 2,
        "{each:?}"
    );
    for (m, point_ris) in [
        (1, PointRis::Counted),
        (4, PointRis::Counted),
        (4, PointRis::Exact),
    ] {
        let (mean, se, unshadowed) = ris_pixel(&scene, (px, py), m, point_ris);
        assert!(se > 0.0, "no variance: the check would be vacuous");
        let z = (mean - exact) / se;
        assert!(
            z.abs() < 4.0,
            "M = {m}, {point_ris:?}: mean {mean:.6} vs exact {exact:.6} (z = {z:.1})"
        );
        // Power: the estimator that forgets visibility is rejected by the same rule.
        let zb = (unshadowed - exact) / se;
        assert!(
            zb.abs() >= 4.0,
            "M = {m}, {point_ris:?}: the visibility-free estimate {unshadowed:.6} passed (z = {zb:.1})"
        );
    }
}

/// Selected exactly (`PointRis::Exact`), light l with probability p_hat_l / sum p_hat, a
/// reservoir's W is the inverse: p_hat(y) W = sum p_hat at every pixel and seed, before
/// visibility. The counted draw's W depends on its draw: the check fails it.
#[test]
fn exact_point_ris_weighs_by_the_inverse_of_its_probability() {
    let scene = three_light_scene();
    let deviation = |point_ris| {
        let mut worst = 0.0f64;
        for seed in 0..50 {
            let s = ris_alone(4, point_ris, seed);
            let u = scene.frame_uniforms(&s, 16, 16, 0);
            let mut st = FrameState::new(16, 16);
            for d in s
                .schedule()
                .into_iter()
                .take_while(|d| d.pass != Pass::Visibility)
            {
                restir_cpu::run_dispatch(&scene, &u, &d, &mut st);
            }
            for (g, r) in st.gbuffer_current.iter().zip(&st.a) {
                let target =
                    |light| restir_cpu::geometry::target_fn(&scene, g, Sample { light, uv: 0 });
                let sum: f64 = (0..3).map(|l| target(l) as f64).sum();
                if g.hit != 0 && r.light != NO_LIGHT {
                    let got = target(r.light) as f64 * r.w as f64;
                    worst = worst.max((got - sum).abs() / sum);
                }
            }
        }
        worst
    };
    let exact = deviation(PointRis::Exact);
    assert!(exact < 1e-5, "exact: p_hat(y) W off sum p_hat by {exact:e}");
    let counted = deviation(PointRis::Counted);
    assert!(
        counted > 1e-2,
        "counted: p_hat(y) W within {counted:e} of sum p_hat"
    );
}

/// Pearson's chi-square of the lights held by light tiles against their claimed pmf.
fn tiles_chi_square(scene: &Scene, tiles: &[Light]) -> f64 {
    let mut counts = vec![0u64; scene.lights.len()];
    for e in tiles {
        counts[e.index as usize] += 1;
    }
    let n = tiles.len() as f64;
    counts
        .iter()
        .zip(&scene.lights)
        .map(|(&c, l)| {
            let e = n * l.pmf as f64;
            (c as f64 - e).powi(2) / e
        })
        .sum()
}

/// `presample_lights` fills its tiles with copies of the scene's lights (data, pmf and
/// index intact) distributed by power: what makes every RIS candidate drawn from a tile
/// distributed by power too. A tile filled uniformly instead fails the same check.
#[test]
fn presampled_tiles_hold_lights_distributed_by_power() {
    let scene = scene("scenes/many_lights.toml");
    let settings = Settings {
        light_sampler: LightSamplerKind::Presampled,
        ..Settings::default()
    };
    let mut all = Vec::new();
    let mut tiles = vec![Light::default(); (LIGHT_TILE_COUNT * LIGHT_TILE_SIZE) as usize];
    for frame in 0..8 {
        let u = scene.frame_uniforms(&settings, 8, 8, frame);
        restir_cpu::presample_lights(&scene, &u, &[], &mut tiles);
        for e in &tiles {
            // The copy adds the light's index and, on a triangle, the drawn point.
            let l = Light {
                index: e.index,
                uv: e.uv,
                ..scene.lights[e.index as usize]
            };
            assert_eq!(*e, l, "a tile entry is not a copy of light {}", e.index);
        }
        all.extend_from_slice(&tiles);
    }
    let dof = scene.lights.len() as f64 - 1.0;
    let chi2 = tiles_chi_square(&scene, &all);
    assert!(
        chi2 <= chi_square_critical(dof),
        "tiles: chi-square {chi2:.1} above {:.1}",
        chi_square_critical(dof)
    );
    let n = scene.lights.len();
    let uniform: Vec<Light> = (0..all.len()).map(|k| scene.lights[k % n]).collect();
    let chi2 = tiles_chi_square(&scene, &uniform);
    assert!(
        chi2 > chi_square_critical(dof),
        "uniformly filled tiles passed ({chi2:.1})"
    );
}

/// Biased shading skips its shadow ray where the reservoir is known to see its sample
/// (`Reservoir::visible`). The skip must be exact: the same frames with every flag
/// cleared before shading (a ray everywhere) give bit-identical images and stored
/// reservoirs. With spatial reuse some rays remain, and flags set everywhere (no ray at
/// all) change the image; on a still camera temporal reuse alone needs none. Run on the
/// CPU twin; `tests/gpu_vs_cpu.rs` holds the GPU to it.
#[test]
fn biased_shading_skips_only_rays_whose_answer_is_known() {
    let scene = scene("scenes/bias_edges.toml");
    let (w, h) = (64, 48);
    // The final state, and how many shaded reservoirs (W > 0) were flagged and not.
    let run = |settings: &Settings, force: Option<u32>| {
        let mut s = FrameState::new(w, h);
        let (mut known, mut unknown) = (0usize, 0usize);
        for f in 0..4 {
            let u = scene.frame_uniforms(&settings, w, h, f);
            s.begin_frame();
            for d in settings.schedule() {
                if d.pass == Pass::Shade {
                    let input = s.slot_mut(d.input);
                    for r in input.iter_mut().filter(|r| r.w > 0.0) {
                        if r.visible == 1 {
                            known += 1;
                        } else {
                            unknown += 1;
                        }
                        if let Some(v) = force {
                            r.visible = v;
                        }
                    }
                }
                restir_cpu::run_dispatch(&scene, &u, &d, &mut s);
            }
        }
        (s, known, unknown)
    };
    for (name, spatial) in [("temporal only", false), ("temporal + spatial", true)] {
        let settings = Settings {
            spatial,
            spatial_radius: 4.0,
            ..Settings::default()
        };
        let (skipping, known, unknown) = run(&settings, None);
        let (tracing, _, _) = run(&settings, Some(0));
        assert!(
            skipping.image == tracing.image && skipping.stored == tracing.stored,
            "{name}: skipping known rays changed the result"
        );
        assert!(
            known * 2 > 4 * (w * h) as usize,
            "{name}: only {known} rays skipped in 4 frames of {} pixels: the check is weak",
            w * h
        );
        let (blind, _, _) = run(&settings, Some(1));
        if spatial {
            assert!(unknown > 0, "{name}: no ray left to trace");
            assert!(
                blind.image != tracing.image,
                "{name}: shading without any ray gave the same image: nothing was tested"
            );
        } else {
            assert_eq!(unknown, 0, "{name}: a still camera needs no shading ray");
        }
    }
}
