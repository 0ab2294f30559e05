//! The images `restir verify` writes: the signed error and the z-scores in false colour.

use super::VerifyOutput;

/// Relative error at which [`error_image`] saturates.
pub const ERROR_SCALE: f64 = 0.25;

/// False colour of the signed error mean - reference: red where the mean is above the
/// reference, blue below, brightness |mean - reference| / (0.25 max(reference, mean
/// reference luminance / 10)), so full brightness is a 25% error.
pub fn error_image(out: &VerifyOutput) -> Vec<u8> {
    let n = out.reference.len().max(1) as f64;
    let floor = out.reference.iter().sum::<f64>() / n / 10.0;
    let mut rgb = Vec::with_capacity(out.z.len() * 3);
    for (m, &r) in out.mean.iter().zip(&out.reference) {
        let d = restir_eval::luminance(m) - r;
        let t = (d / (ERROR_SCALE * r.max(floor).max(1e-30))).clamp(-1.0, 1.0);
        rgb.extend_from_slice(&[(t.max(0.0) * 255.0) as u8, 0, ((-t).max(0.0) * 255.0) as u8]);
    }
    rgb
}

/// False colour of the z-scores: red where the mean is above the reference, blue below,
/// brightness |z| / 5 (saturating at 5 standard errors); yellow where a pixel had no
/// variance and still differs from the reference.
pub fn z_image(out: &VerifyOutput) -> Vec<u8> {
    let mut rgb = Vec::with_capacity(out.z.len() * 3);
    for (z, &m) in out.z.iter().zip(&out.zero_variance_mismatch) {
        let px = if m {
            [255, 220, 0]
        } else {
            let t = (z / 5.0).clamp(-1.0, 1.0);
            [(t.max(0.0) * 255.0) as u8, 0, ((-t).max(0.0) * 255.0) as u8]
        };
        rgb.extend_from_slice(&px);
    }
    rgb
}
