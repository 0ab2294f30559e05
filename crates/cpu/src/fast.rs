//! The twin's CPU-only speed paths, and the one switch that turns them off.
//!
//! The twin is the reference: each pass a plain port of its shader, in the shader's
//! order. Where that port was too slow to test with (the statistical tests render
//! thousands of frames), a few paths compute the same bits another way; each is kept only
//! where it gained more than about 10% of its pass, and each gives every bit of the plain
//! port's result (`tests/fast_paths.rs` renders whole frames of every mode both ways and
//! compares the images bit for bit; each path's own test is named below). The gains are
//! those measured when each landed (CHANGELOG.md); `scripts/fast_paths.sh` measures them
//! again, every path against the plain twin, on this machine.
//!
//! | path | where | gain when it landed | its own test |
//! |---|---|---|---|
//! | `point-lights`: up to 16 point lights' targets at once in AVX2 lanes | `point_lights.rs` | `initial_ris` 0.82x, reuse 0.85-0.94x | `wide_targets_are_target_fn` |
//! | `light-counts`: the candidates' lights counted in lanes | `lights.rs`, `LightDraw::counts` | `initial_ris` 0.57-0.66x | `light_counts_are_the_draws_counted` |
//! | `ris-select`: selection among the counted lights in lanes | `initial_ris/select.rs` | `initial_ris` 0.56-0.62x | `wide_selection_is_the_scalar_one` |
//! | `spatial-offsets`: a pixel's first eight neighbour offsets at once | `spatial_reuse/offsets.rs` | `spatial_reuse` 0.88x (with `prefetch`) | `wide_offsets_are_the_scalar_ones`, `wide_sin_cos_is_libms_for_every_angle` |
//! | `traversal-avx2`: the traversal compiled for AVX2, eight child boxes a test | `traversal/avx2.rs` | traversal 0.64-0.90x | `avx2_traversal_is_the_baseline_one` |
//! | `prefetch`: the next nodes of large trees, the next pixel's neighbours | `traversal.rs`, `spatial_reuse.rs` | 1M-triangle shadow rays 0.8x | (changes no value) |
//!
//! `RESTIR_TWIN_PLAIN=all` (or a comma-separated list of the names above) runs the plain
//! port instead, for measuring and for the whole-frame comparison. Removed by that
//! measure: a memo of reuse's targets by sample (0-3% of the reuse passes on 2026-12-23).

use std::sync::OnceLock;

/// One of the speed paths (their names in `RESTIR_TWIN_PLAIN`), numbered as in `PATHS`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Path {
    PointLights = 0,
    LightCounts = 1,
    RisSelect = 2,
    SpatialOffsets = 3,
    TraversalAvx2 = 4,
    Prefetch = 5,
}

pub const PATHS: [(Path, &str); 6] = [
    (Path::PointLights, "point-lights"),
    (Path::LightCounts, "light-counts"),
    (Path::RisSelect, "ris-select"),
    (Path::SpatialOffsets, "spatial-offsets"),
    (Path::TraversalAvx2, "traversal-avx2"),
    (Path::Prefetch, "prefetch"),
];

/// Whether the CPU has what the lane paths are compiled for (std caches the answer).
pub fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    return std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// The paths `RESTIR_TWIN_PLAIN` turns off, as a bit set over `PATHS`.
fn plain() -> u32 {
    let Ok(v) = std::env::var("RESTIR_TWIN_PLAIN") else {
        return 0;
    };
    let mut bits = 0;
    for name in v.split(',').map(str::trim).filter(|n| !n.is_empty()) {
        match PATHS.iter().position(|(_, n)| *n == name) {
            Some(k) => bits |= 1 << k,
            None if name == "all" => bits = u32::MAX,
            None => eprintln!("warning: RESTIR_TWIN_PLAIN: no speed path '{name}'"),
        }
    }
    bits
}

/// Whether the twin takes speed path `p` here: one bit of a set made once (the traversal
/// asks for every ray).
#[inline]
pub fn on(p: Path) -> bool {
    static ON: OnceLock<u32> = OnceLock::new();
    let on = ON.get_or_init(|| {
        let (off, lanes) = (plain(), has_avx2());
        PATHS.iter().enumerate().fold(0, |bits, (k, (q, _))| {
            let here = (lanes || *q == Path::Prefetch) && off & (1 << k) == 0;
            bits | (here as u32) << k
        })
    });
    on & (1 << p as u32) != 0
}

/// The names of the paths the twin takes here.
pub fn enabled() -> Vec<&'static str> {
    PATHS
        .iter()
        .filter(|(p, _)| on(*p))
        .map(|(_, n)| *n)
        .collect()
}
