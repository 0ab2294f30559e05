//! Embree's rows of `cargo bench --bench rays`: builds benches/embree/rays.c where Embree 3
//! is installed, hands it the scene and the ray sets, reads its times.

use super::{RaySet, Round, Row, REPO};
use restir_frame::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Builds benches/embree/rays.c where Embree's header is installed; None (and why) else.
pub fn build_embree() -> Option<PathBuf> {
    if !Path::new("/usr/include/embree3/rtcore.h").exists() {
        println!("Embree 3 not installed (apt-get install libembree-dev): its rows are skipped");
        return None;
    }
    let exe = Path::new(REPO).join("target/bench/embree_rays");
    std::fs::create_dir_all(exe.parent().unwrap()).unwrap();
    let src = Path::new(REPO).join("benches/embree/rays.c");
    let ok = Command::new("cc")
        .args(["-O3", "-march=native", "-fopenmp"])
        .arg(&src)
        .args(["-lembree3", "-o"])
        .arg(&exe)
        .status()
        .is_ok_and(|s| s.success());
    if !ok {
        println!("could not build {}: Embree rows skipped", src.display());
        return None;
    }
    Some(exe)
}

/// Writes the scene's primitives and the ray sets for the harness; a round runs it once
/// (a warm-up and one timed run of each set, after its build), for both of its tracers.
pub fn embree_round<'a>(
    exe: &'a Path,
    scene: &restir_scene::Scene,
    sets: &'a [RaySet],
) -> Option<Round<'a>> {
    let v = |a: [f32; 3]| glam::Vec3::from(a);
    let (mut tri, mut quad, mut sph) = (Vec::<f32>::new(), Vec::<f32>::new(), Vec::<f32>::new());
    let (mut nt, mut nq, mut ns) = (0u32, 0u32, 0u32);
    for p in &scene.primitives {
        let (o, a, b) = (v(p.p), v(p.u), v(p.v));
        match p.kind {
            PRIM_SPHERE => {
                sph.extend([p.p[0], p.p[1], p.p[2], p.radius]);
                ns += 1;
            }
            PRIM_TRIANGLE => {
                tri.extend([o, o + a, o + b].iter().flat_map(|x| x.to_array()));
                nt += 1;
            }
            _ => {
                quad.extend(
                    [o, o + a, o + a + b, o + b]
                        .iter()
                        .flat_map(|x| x.to_array()),
                );
                nq += 1;
            }
        }
    }
    let mut bytes: Vec<u8> = Vec::new();
    let put_u32 = |b: &mut Vec<u8>, x: u32| b.extend(x.to_le_bytes());
    for n in [nt, nq, ns] {
        put_u32(&mut bytes, n);
    }
    for f in tri.iter().chain(&quad).chain(&sph) {
        bytes.extend(f.to_le_bytes());
    }
    put_u32(&mut bytes, sets.len() as u32);
    for s in sets {
        put_u32(&mut bytes, s.kind);
        put_u32(&mut bytes, s.rays.len() as u32);
        bytes.extend(s.rays.iter().flatten().flat_map(|f| f.to_le_bytes()));
    }
    let input = exe.with_extension("in");
    std::fs::write(&input, bytes).unwrap();
    let mut first = true;
    Some(Box::new(move || {
        let out = Command::new(exe)
            .arg(&input)
            .arg("1")
            .output()
            .expect("run embree_rays");
        let text = String::from_utf8_lossy(&out.stdout).into_owned();
        if !out.status.success() {
            if first {
                let err = String::from_utf8_lossy(&out.stderr);
                println!("embree_rays failed: {err}: its rows are skipped");
            }
            first = false;
            return Vec::new();
        }
        let mut rows = Vec::new();
        for line in text.lines() {
            let f: Vec<&str> = line.split_whitespace().collect();
            match f.as_slice() {
                ["build_ms", ms, "threads", t] if first => {
                    println!("Embree build {ms} ms, {t} threads")
                }
                ["set", k, "api", api, "rays", n, "hits", hits, "median_ms", ms, ..] => {
                    rows.push(Row {
                        tracer: format!("Embree {api}"),
                        set: sets[k.parse::<usize>().unwrap()].name,
                        rays: n.parse().unwrap(),
                        hits: hits.parse().unwrap(),
                        ms: ms.parse().unwrap(),
                    })
                }
                _ => {}
            }
        }
        first = false;
        rows
    }))
}
