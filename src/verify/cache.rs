//! The Monte Carlo reference of a scene with emissive triangles costs about a thousand
//! shadow rays per emitter and pixel: it is kept, by a hash of everything it depends on,
//! in the system's temporary folder, so that repeated checks (and tests) compute it once.

use restir_cpu::reference::{reference_with_error, Reference, ReferenceSamples};
use restir_frame::FrameUniforms;
use restir_scene::Scene;
use std::path::PathBuf;

fn fnv(h: &mut u64, bytes: &[u8]) {
    for &b in bytes {
        *h = (*h ^ b as u64).wrapping_mul(0x100_0000_01b3);
    }
}

/// The file a reference is kept in: a hash of the code that computes it (the source of
/// restir-cpu, restir-scene and restir-frame), the geometry, materials, lights, frame
/// uniforms and sample counts.
pub fn cache_path(scene: &Scene, u: &FrameUniforms, n: ReferenceSamples) -> PathBuf {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    fnv(&mut h, &restir_cpu::SOURCE_HASH.to_le_bytes());
    fnv(&mut h, bytemuck::cast_slice(&scene.primitives));
    fnv(&mut h, bytemuck::cast_slice(&scene.bvh.nodes));
    fnv(&mut h, bytemuck::cast_slice(&scene.materials));
    fnv(&mut h, bytemuck::cast_slice(&scene.lights));
    fnv(&mut h, bytemuck::bytes_of(u));
    fnv(
        &mut h,
        &[n.batches.to_le_bytes(), n.rays.to_le_bytes()].concat(),
    );
    std::env::temp_dir().join(format!("restir-reference-{h:016x}.bin"))
}

/// The reference, read from the cache where it holds one of the right size, else computed
/// (and kept: written under a temporary name and renamed, so that no reader sees half a
/// file). Scenes of point lights alone are exact and cheap: never cached.
pub fn reference_cached(scene: &Scene, u: &FrameUniforms, n: ReferenceSamples) -> Reference {
    if !scene.lights.iter().any(|l| l.area > 0.0) {
        return reference_with_error(scene, u, n);
    }
    let path = cache_path(scene, u, n);
    let pixels = (u.width * u.height) as usize;
    if let Ok(bytes) = std::fs::read(&path) {
        if bytes.len() == 2 * pixels * 16 {
            let v: Vec<[f32; 4]> = bytemuck::pod_collect_to_vec(&bytes);
            let (image, std_error) = v.split_at(pixels);
            return Reference {
                image: image.to_vec(),
                std_error: std_error.to_vec(),
            };
        }
    }
    let r = reference_with_error(scene, u, n);
    let tmp = path.with_extension(format!("tmp{}", std::process::id()));
    let bytes = [
        bytemuck::cast_slice::<_, u8>(&r.image),
        bytemuck::cast_slice(&r.std_error),
    ]
    .concat();
    // A cache that cannot be written costs time, not correctness.
    if std::fs::write(&tmp, bytes).is_ok() && std::fs::rename(&tmp, &path).is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    r
}
