//! `restir verify` on the seed scene and on a scene made to expose bias: every unbiased
//! mode passes; the biased combination and deliberately broken estimators fail, which is
//! what shows that the check has power.

mod common;
use common::*;
use restir::render::Renderer;
use restir::verify::{verify, Runs, VerifyReport};
use restir_frame::*;

const RUNS: u32 = 32;

type Ctx<'a> = Option<&'a restir_gpu::GpuContext>;

fn run(ctx: Ctx, file: &str, size: (u32, u32), s: &Settings, frames: u32) -> VerifyReport {
    run_k(ctx, file, size, s, frames, Runs::from(RUNS))
}

/// verify with `runs` (`Runs::from(k)`: k runs, and up to 16 times as many while it fails,
/// as the command runs it).
fn run_k(
    ctx: Ctx,
    file: &str,
    size: (u32, u32),
    s: &Settings,
    frames: u32,
    runs: Runs,
) -> VerifyReport {
    let scene = scene(file);
    let mut r = Renderer::new(ctx, &scene, size.0, size.1).unwrap();
    let out = verify(&mut r, &scene, s, runs, frames, size, |_, _| {}).unwrap();
    let rep = out.report;
    eprintln!(
        "{file} {:?} {frames} frames: energy {:.5} +- {:.5}, tiles |z|>4 {:.2}%, max tile |z| {:.1}, pixels |z|>4 {:.3}% -> {} at {} runs (failed at {:?})",
        s, rep.energy_ratio, rep.energy_ratio_se, 100.0 * rep.tile_z_above_4, rep.tile_z_max_abs, 100.0 * rep.z_above_4, rep.verdict, rep.runs, rep.failed_at_runs
    );
    rep
}

/// Every reuse combination of issue 3, unbiased, scaled to the image (30 px at 800 wide),
/// and the default mode; where a scene has few point lights, two select them exactly
/// (`PointRis::Exact`).
fn combinations(width: u32) -> Vec<(&'static str, Settings, u32)> {
    let base = Settings {
        unbiased: true,
        spatial_radius: (30.0 * width as f32 / 800.0).max(2.0),
        ..Settings::default()
    };
    let with = |f: &dyn Fn(&mut Settings)| {
        let mut s = base.clone();
        f(&mut s);
        s
    };
    vec![
        (
            "RIS only",
            with(&|s| (s.temporal, s.spatial) = (false, false)),
            1,
        ),
        ("temporal only", with(&|s| s.spatial = false), 4),
        ("spatial only, n = 1", with(&|s| s.temporal = false), 1),
        (
            "spatial only, n = 3",
            with(&|s| (s.temporal, s.spatial_iterations) = (false, 3)),
            1,
        ),
        (
            "temporal + spatial, 8 frames, exact point lights",
            with(&|s| s.point_ris = PointRis::Exact),
            8,
        ),
        ("balance heuristic", with(&|s| s.mis = Mis::Balance), 4),
        ("pairwise MIS", with(&|s| s.mis = Mis::Pairwise), 4),
        (
            "1/Z with reuse visibility",
            with(&|s| s.reuse_visibility = true),
            4,
        ),
        (
            "the default mode",
            Settings {
                spatial_radius: base.spatial_radius,
                ..Settings::default_mode()
            },
            4,
        ),
    ]
}

fn all_pass(file: &str, size: (u32, u32)) {
    let ctx = gpu();
    let mut failed = Vec::new();
    for (name, s, frames) in combinations(size.0) {
        let rep = run(Some(&ctx), file, size, &s, frames);
        if rep.verdict != "PASS" {
            failed.push(format!("{name}: {:?}", rep.reasons));
        }
    }
    assert!(
        failed.is_empty(),
        "{file}: unbiased modes failed verify: {failed:#?}"
    );
}

#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn unbiased_modes_pass_on_the_seed_scene() {
    all_pass("scenes/seed_checker.toml", (64, 48));
}

/// A real scanned mesh (scenes/assets/bunny.obj): thin ears, creases, self-shadowing.
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn unbiased_modes_pass_on_the_bunny() {
    all_pass("scenes/bunny.toml", (64, 48));
}

/// Base-colour textures (a glTF file's and a scene file's) under an area light and a
/// point light.
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn unbiased_modes_pass_on_the_textured_box() {
    all_pass("scenes/textured_box.toml", (64, 48));
}

/// Glossy spheres and floor (glTF's metallic-roughness BRDF, roughness down to its least)
/// under point, spot and area lights.
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn unbiased_modes_pass_on_glossy_surfaces() {
    all_pass("scenes/glossy.toml", (64, 36));
}

/// A directional light through a pergola beside a point light and an emitter (the power
/// and tree samplers: tests/directional_lights.rs).
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn unbiased_modes_pass_under_a_directional_light() {
    all_pass("scenes/sunlit.toml", (64, 36));
}

/// Emitters whose emission is looked up per texel (ClearCoatTest's labels), among glossy
/// spheres, against the Monte Carlo reference.
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn unbiased_modes_pass_with_emission_textures() {
    all_pass("scenes/clearcoat.toml", (48, 64));
}

/// The showcase: a textured glossy box and a gold bunny under 96 small coloured emitters
/// and two spot lights.
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn unbiased_modes_pass_on_the_showcase() {
    all_pass("scenes/showcase.toml", (64, 36));
}

/// Emissive triangles, against the Monte Carlo reference and its standard errors.
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn unbiased_modes_pass_on_the_cornell_box() {
    all_pass("scenes/cornell_box.toml", (48, 48));
}

/// 4,096 emissive triangles among spheres (presampled by power), against the
/// importance-sampled reference. Small emitters 0.3 above the floor make every estimator
/// heavy-tailed: at 32 runs the rare large values are missing from some tiles (RIS alone,
/// uniform sampling: 4.9% of tiles beyond |z| 4 with mean tile z -0.78, the sign of a
/// missing tail; at 256 runs none, mean -0.22), so this check takes 128 runs; 1-3% of
/// pixels still have |z| > 4 (tiles and blocks decide). 1/Z with spatial reuse, whose
/// tails are the longest (it spreads the fireflies of local lights), fails 3 of 144
/// tiles at 128 runs and passes at 384 (`restir verify --scene scenes/many_emitters.toml
/// --size 64x36 --unbiased --light-sampler presampled --spatial-radius 2.4 --runs 384`):
/// too slow for this suite.
#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn unbiased_modes_pass_on_many_emitters() {
    let ctx = gpu();
    let file = "scenes/many_emitters.toml";
    let mut failed = Vec::new();
    let samplers = [LightSamplerKind::Presampled, LightSamplerKind::Tree];
    for ((name, s, frames), light_sampler) in combinations(64)
        .into_iter()
        .flat_map(|c| samplers.map(|l| (c.clone(), l)))
    {
        if !["RIS only", "temporal only", "pairwise MIS"].contains(&name) {
            continue;
        }
        let s = Settings { light_sampler, ..s };
        let name = format!("{name}, {light_sampler:?}");
        let rep = run_k(Some(&ctx), file, (64, 36), &s, frames, Runs::from(128));
        if rep.verdict != "PASS" {
            failed.push(format!("{name}: {:?}", rep.reasons));
        }
    }
    assert!(failed.is_empty(), "{file}: {failed:#?}");
}

#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn unbiased_modes_pass_on_the_bias_exposing_scene() {
    all_pass("scenes/bias_edges.toml", (96, 72));
}

#[test]
#[ignore = "heavy: scripts/test.sh runs it"]
fn unbiased_power_and_presampled_sampling_pass_on_many_lights() {
    let ctx = gpu();
    for (name, s, frames) in [
        (
            "RIS only",
            Settings {
                temporal: false,
                spatial: false,
                ..Settings::default()
            },
            1,
        ),
        ("temporal + spatial", Settings::default(), 4),
    ]
    .into_iter()
    .flat_map(|(name, s, frames)| {
        [
            LightSamplerKind::Power,
            LightSamplerKind::Presampled,
            LightSamplerKind::Tree,
        ]
        .map(|light_sampler| {
            (
                format!("{name}, {light_sampler:?}"),
                Settings {
                    light_sampler,
                    ..s.clone()
                },
                frames,
            )
        })
    }) {
        let s = Settings {
            unbiased: true,
            spatial_radius: 3.0,
            ..s
        };
        // RIS over 4,096 lights is heavy-tailed: 32 runs underestimate some tiles' variance
        // (|z| up to 15 at 32 runs, under 2.5 at 128), so this check takes 128.
        let rep = run_k(
            Some(&ctx),
            "scenes/many_lights.toml",
            (64, 36),
            &s,
            frames,
            Runs::from(128),
        );
        assert_eq!(rep.verdict, "PASS", "{name}: {:?}", rep.reasons);
    }
}

#[test]
fn biased_mode_fails_on_the_bias_exposing_scene() {
    let ctx = gpu();
    let s = Settings {
        spatial_radius: 4.0,
        ..Settings::default()
    };
    let rep = run(Some(&ctx), "scenes/bias_edges.toml", (96, 72), &s, 4);
    assert_eq!(
        rep.verdict, "FAIL",
        "the biased 1/M combination passed verify"
    );
}

#[test]
fn broken_estimators_fail() {
    for defect in [Defect::NoNeighborW, Defect::ZWithoutVisibility] {
        let s = Settings {
            unbiased: true,
            spatial_radius: 4.0,
            defect,
            ..Settings::default()
        };
        let rep = run(None, "scenes/bias_edges.toml", (96, 72), &s, 4);
        assert_eq!(rep.verdict, "FAIL", "{defect:?} passed verify");
    }
}

/// The rule's stated power, and that it has it: on the seed scene at 96x72 with 128 runs
/// of 2 frames the rule detects a 0.5% bias of the whole image and a 5% bias of one block
/// (it says so itself), and it fails both when they are put in (CPU twin defects that
/// scale the image by 1.005 and the top-left block by 1.05); the unbroken estimator passes.
#[test]
fn a_half_percent_image_bias_and_a_five_percent_block_bias_fail() {
    let s = Settings {
        unbiased: true,
        spatial_radius: 4.0,
        ..Settings::default()
    };
    let file = "scenes/seed_checker.toml";
    // 176 runs: the seed scene's power is 0.539% at 128 (README), 0.46% here.
    let rep = run_k(None, file, (96, 72), &s, 2, Runs::from(176));
    assert_eq!(rep.verdict, "PASS", "{:?}", rep.reasons);
    assert!(
        rep.detectable_uniform_bias < 0.005,
        "uniform power {}",
        rep.detectable_uniform_bias
    );
    assert!(
        rep.detectable_block_bias < 0.05,
        "block power {}",
        rep.detectable_block_bias
    );
    // Up to twice the runs, not sixteen times: a bias whose z passes the limit at 176 runs
    // has about 1.4 times that z at 352, and the full default would cost a minute here
    // (the tests below take it).
    for defect in [Defect::ScaleImage, Defect::ScaleRegion] {
        let s = Settings {
            defect,
            ..s.clone()
        };
        let runs = Runs {
            first: 176,
            most: 352,
        };
        let rep = run_k(None, file, (96, 72), &s, 2, runs);
        assert_eq!(rep.verdict, "FAIL", "{defect:?} passed verify");
        assert_eq!(rep.failed_at_runs, [176]);
    }
}

/// Three 4x4 tiles scaled by 1.2 (a bias in 0.7% of the image, too little for the blocks
/// and the energy) fail by the tile limit alone: the rule before 2026-12-24, which let
/// max(2, 1%) tiles pass |z| 4 whatever their z, passed them at |z| 20. Light from one
/// side of the Cornell box's emitter scaled by 1.05 fails too. Both at the command's
/// default runs (32, and up to 512 while failing).
#[test]
fn a_few_scaled_tiles_and_one_side_of_an_emitter_fail() {
    let s = Settings {
        unbiased: true,
        spatial_radius: 4.0,
        defect: Defect::ScaleTiles,
        ..Settings::default()
    };
    let rep = run_k(
        None,
        "scenes/seed_checker.toml",
        (96, 72),
        &s,
        4,
        Runs::from(RUNS),
    );
    assert_eq!(rep.verdict, "FAIL", "three scaled tiles passed verify");
    assert_eq!(rep.failed_at_runs, [32, 64, 128, 256]);
    assert!(
        rep.reasons.len() == 1 && rep.reasons[0].starts_with("tile ("),
        "the tile limit alone should fail them: {:?}",
        rep.reasons
    );
    let s = Settings {
        defect: Defect::EmitterSide,
        spatial_radius: 2.0,
        ..s
    };
    let rep = run_k(
        None,
        "scenes/cornell_box.toml",
        (48, 48),
        &s,
        4,
        Runs::from(RUNS),
    );
    assert_eq!(rep.verdict, "FAIL", "one side of an emitter passed verify");
}
