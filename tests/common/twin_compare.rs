//! Comparisons of a GPU pass's output with its CPU twin's (tests/gpu_vs_cpu.rs).

use super::*;
use restir_frame::*;

/// Same light in at least 99.9% of pixels; where it is the same, W and M within 1e-4 and
/// the same visibility flag.
pub fn compare_reservoirs(what: &str, gpu: &[Reservoir], cpu: &[Reservoir]) {
    let n = gpu.len();
    let mut differ = 0;
    let mut worst = 0.0f32;
    for (g, c) in gpu.iter().zip(cpu) {
        if g.light != c.light {
            differ += 1;
            continue;
        }
        assert_eq!(g.visible, c.visible, "{what}: visibility flags differ");
        worst = worst.max(rel_diff(g.w, c.w)).max(rel_diff(g.m, c.m));
    }
    assert!(
        differ as f64 <= 1e-3 * n as f64,
        "{what}: selected light differs in {differ} of {n} pixels"
    );
    assert!(
        worst <= 1e-4,
        "{what}: W or M differs by {worst} (relative)"
    );
    let selected = cpu
        .iter()
        .filter(|r| r.light != NO_LIGHT && r.w > 0.0)
        .count();
    assert!(
        selected * 4 > n,
        "{what}: only {selected} of {n} pixels hold a sample: the comparison is too weak"
    );
}

pub fn compare_gbuffers(gpu: &[GBufferEntry], cpu: &[GBufferEntry]) {
    let n = gpu.len();
    let mut differ = 0;
    let mut worst = 0.0f32;
    for (g, c) in gpu.iter().zip(cpu) {
        if g.hit != c.hit || g.gloss != c.gloss {
            differ += 1;
            continue;
        }
        for k in 0..3 {
            worst = worst.max((g.view[k] - c.view[k]).abs());
            worst = worst.max((g.position[k] - c.position[k]).abs() / (1.0 + c.position[k].abs()));
            worst = worst.max((g.normal[k] - c.normal[k]).abs());
            worst = worst.max((g.albedo[k] - c.albedo[k]).abs());
        }
        worst = worst.max(rel_diff(g.depth, c.depth));
    }
    assert!(
        differ as f64 <= 1e-3 * n as f64,
        "gbuffer: hit or gloss differs in {differ} of {n} pixels"
    );
    assert!(worst <= 1e-4, "gbuffer: attributes differ by {worst}");
}

pub fn compare_images(what: &str, gpu: &[[f32; 4]], cpu: &[[f32; 4]], frac_exact: f64, rel: f32) {
    let n = gpu.len();
    let close = gpu
        .iter()
        .zip(cpu)
        .filter(|(g, c)| {
            (0..3).all(|k| (g[k] - c[k]).abs() <= rel * c[k].abs().max(g[k].abs()) + 1e-12)
        })
        .count();
    assert!(
        close as f64 >= frac_exact * n as f64,
        "{what}: only {close} of {n} pixels agree within {rel}"
    );
    let (mg, mc) = (mean_luminance(gpu), mean_luminance(cpu));
    assert!(
        (mg - mc).abs() <= 1e-3 * mc,
        "{what}: mean luminance GPU {mg} vs CPU {mc}"
    );
}
