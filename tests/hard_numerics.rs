//! Hard cases of floats at their limits (scenes/hard/): exact light and candidate
//! selection, many candidates, weights next to a light touching a surface. Each also
//! passes the checks of tests/hard_cases.rs (common::hard).

mod common;
use common::hard::*;
use common::*;
use restir_frame::*;
use restir_gpu::GpuRenderer;

#[test]
fn light_touching_the_floor_keeps_weights_finite() {
    let file = "scenes/hard/touching_light.toml";
    // Spatial reuse is unbiased here but heavy-tailed (docs/numerics.md: the pixel under
    // the light has a target integral 1e8 times its neighbours'), so verify runs on RIS
    // and temporal reuse; every mode must stay finite and agree between the backends.
    let base = unbiased(4);
    for s in [
        Settings {
            temporal: false,
            spatial: false,
            ..base.clone()
        },
        Settings {
            spatial: false,
            ..base.clone()
        },
    ] {
        hard_case_with(file, &s);
    }
    for mis in [Mis::OneOverZ, Mis::Balance, Mis::Pairwise] {
        finite_and_agree(
            file,
            &Settings {
                mis,
                ..base.clone()
            },
        );
    }
    finite_and_agree(file, &Settings::default());
    let s = scene(file);
    let u = s.frame_uniforms(&Settings::default(), 4, 4, 0);
    let g = restir_cpu::gbuffer_pixel(&s, &u, 2, 1);
    assert_eq!(g.position, [0.5, 0.5, 0.0]);
    let r = restir_cpu::reference::reference_pixel(&s, &u, &g);
    let eps = 1e-4 * 32f64.sqrt();
    let near = 0.5 / std::f64::consts::PI * 1e20 / (eps * eps);
    // The second light: d^2 = 1.5^2 + 1.5^2 + 1, cos = 1 / d.
    let d2: f64 = 1.5 * 1.5 * 2.0 + 1.0;
    let far = 0.5 / std::f64::consts::PI * 1e19 / d2 / d2.sqrt();
    let want = near + far;
    assert!(
        (r.x as f64 - want).abs() <= 1e-5 * want,
        "reference {} against {want}",
        r.x
    );
    // At 1e25 a sum of 2^24 weights could overflow: refused, naming the light.
    let text = std::fs::read_to_string(file)
        .unwrap()
        .replace("intensity = 1e20", "intensity = 1e25");
    let Err(e) = restir_scene::parse_scene(std::path::Path::new(file), &text) else {
        panic!("a light that can overflow the weights was accepted");
    };
    assert_eq!(e.field, "lights[0].intensity");
    assert!(
        e.reason.starts_with("too bright for f32 weights"),
        "{}",
        e.reason
    );
}

/// The alias threshold of 1.3e-8 (its exact sampling probability is checked in
/// `restir_scene::lights`): no NaN or Inf with power and presampled lights, GPU = CPU.
#[test]
fn power_sampling_with_an_alias_threshold_far_below_two_to_the_minus_24() {
    let file = "scenes/hard/alias_small_threshold.toml";
    for light_sampler in [LightSamplerKind::Power, LightSamplerKind::Presampled] {
        let s = Settings {
            light_sampler,
            ..unbiased(scene(file).film.width)
        };
        finite_and_agree(file, &s);
    }
}

/// One pixel, three equal lights: the RIS estimate is the weight sum, so a lost or
/// swallowed candidate shows as missing energy (measured: at most 7.6e-5 from 1; one
/// lost block of 4096 at 2^24 candidates would be 2.4e-4). Before blocked sums and the loop limit:
/// lavapipe 0.656 at 100000 candidates, the CPU twin 0.951 at 2^24.
#[test]
fn very_many_candidates_keep_the_reference_energy_on_both_backends() {
    let file = "scenes/hard/many_candidates.toml";
    let scene = scene(file);
    let reference = mean_luminance(&restir_cpu::reference(
        &scene,
        &scene.frame_uniforms(&Settings::default(), 1, 1, 0),
    ));
    let ris = |candidates| Settings {
        candidates,
        temporal: false,
        spatial: false,
        ..Settings::default()
    };
    for m in [1 << 15, 100_000, 1 << 24] {
        let e = mean_luminance(&cpu_frames(&scene, &ris(m), 1, 1, 1).image) / reference;
        assert!((e - 1.0).abs() < 1.5e-4, "CPU, {m} candidates: energy {e}");
    }
    let ctx = gpu();
    let mut g = GpuRenderer::new(&ctx, &scene, 1, 1).unwrap();
    let m = ctx.max_candidates().min(MAX_CANDIDATES);
    g.render_frame(&scene, &ris(m), 0).unwrap();
    let e = mean_luminance(&g.read_image().unwrap()) / reference;
    assert!((e - 1.0).abs() < 1.5e-4, "GPU, {m} candidates: energy {e}");
    if m < MAX_CANDIDATES {
        let err = g.render_frame(&scene, &ris(m + 1), 1).unwrap_err();
        assert!(format!("{err}").contains("loop iterations"), "{err}");
    }
}
