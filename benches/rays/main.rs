//! `cargo bench --bench rays`: million rays per second for primary rays (closest hit),
//! coherent shadow rays (every pixel to light 0) and incoherent shadow rays (every pixel to
//! a light, and a point of an area light, drawn by a hash of its index), on the scenes of
//! `SCENE_FILES` (the seed, the Stanford bunny, the Cornell box, many_emitters, the glTF
//! engine) and a 1M-triangle mesh, for
//! the WGSL traversal on the adapter (pass `gbuffer` and pass `visibility`, GPU timestamps),
//! for the CPU twin's traversal (the same passes on the CPU, wall clock) and, where Embree 3
//! is installed (Debian's libembree-dev), for Embree tracing the same rays over the same
//! triangles, parallelograms and spheres (benches/embree/rays.c, built here with cc; one
//! ray at a time and in packets of 8, OpenMP over every core). Median of `--repeats` runs
//! after one warm-up, the tracers taking turns (round r runs every tracer over every set
//! once), so that the machine's drift over the minute moves all of them alike and their
//! ratios hold. Each row's hits beside the twin's (`- twin's`: 0 where the tracers agree).
//! Writes target/bench/rays.csv and prints the table; then, per pass of
//! a real seed-scene frame in five modes (temporal reuse: the default, unbiased pairwise,
//! and biased; spatiotemporal: biased, unbiased 1/Z and pairwise), rays per pixel and ms per million rays
//! on both backends (target/bench/rays_per_pass.csv). Beside them the obvhs CWBVH row: the
//! same rays through obvhs's 8-wide compressed BVH on the CPU, what a wide layout would give.
//!
//! Options (after `--`): `--size WxH` (800x600), `--triangles N` (1,000,000),
//! `--repeats R` (5), `--scenes A,B` (the scenes whose names start so; `mesh` for the
//! generated one).

mod cwbvh;
mod embree;
mod per_pass;

use restir_frame::*;
use restir_gpu::{GpuContext, GpuRenderer, StateTransfer};
use std::path::Path;
use std::time::Instant;

const REPO: &str = env!("CARGO_MANIFEST_DIR");

/// The scene files traced (scenes/NAME.toml), before the generated mesh: the seed's
/// spheres and parallelograms, a scanned mesh, the Cornell box and the 4,096 emissive
/// triangles of many_emitters (area lights: shadow rays end on a light's surface) and a
/// real glTF asset (assimp-testmodels' 2CylinderEngine, 121,496 triangles, in a scene).
const SCENE_FILES: [&str; 5] = [
    "seed_checker",
    "bunny",
    "cornell_box",
    "many_emitters",
    "engine",
];

/// One set of rays: what our passes trace, written out for Embree.
struct RaySet {
    name: &'static str,
    /// 0: closest hit (primary), 1: any hit (shadow).
    kind: u32,
    /// origin, tnear, direction, tfar.
    rays: Vec<[f32; 8]>,
}

/// One round of a tracer: a timed run over every ray set (Embree's process answers for
/// both of its tracers); a tracer warms up inside its first round, which is not counted.
type Round<'a> = Box<dyn FnMut() -> Vec<Row> + 'a>;

/// A tracer's result for one set.
struct Row {
    tracer: String,
    set: &'static str,
    rays: usize,
    hits: usize,
    ms: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    restir_eval::median(&mut v)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let (w, h) = arg("--size").map_or((800, 600), |s| {
        let (a, b) = s.split_once('x').expect("--size WxH");
        (
            a.parse().expect("--size WxH"),
            b.parse().expect("--size WxH"),
        )
    });
    let triangles: u32 =
        arg("--triangles").map_or(1_000_000, |v| v.parse().expect("--triangles N"));
    let repeats: usize = arg("--repeats").map_or(5, |v| v.parse().expect("--repeats R"));
    let ctx = GpuContext::new().unwrap_or_else(|e| panic!("{e:#}"));
    let embree = embree::build_embree();
    println!(
        "{w}x{h}, median of {repeats} runs; WGSL on {}",
        ctx.adapter_description()
    );
    let mut csv = String::from("scene,tracer,set,rays,hits,median_ms,mrays_per_s\n");
    let only = arg("--scenes");
    let wanted = |name: &str| {
        only.as_deref()
            .is_none_or(|o| o.split(',').any(|w| name.starts_with(w)))
    };
    let mut scenes: Vec<(String, restir_scene::Scene)> = SCENE_FILES
        .iter()
        .filter(|f| wanted(f))
        .filter_map(|f| {
            let path = Path::new(REPO).join("scenes").join(format!("{f}.toml"));
            // The engine's file comes with assimp-testmodels (scripts/test.sh installs it).
            restir_scene::load_scene(&path)
                .inspect_err(|e| println!("scene {f} skipped: {e}"))
                .ok()
                .map(|s| (f.to_string(), s))
        })
        .collect();
    if wanted("mesh") {
        let text = restir_scene::generate::mesh_scene(triangles);
        let s = restir_scene::parse_scene(Path::new("generated.toml"), &text)
            .unwrap_or_else(|e| panic!("{e}"));
        scenes.push((format!("mesh_{}", s.primitives.len()), s));
    }
    for (name, scene) in &scenes {
        println!(
            "\nscene {name}: {} primitives, {} lights",
            scene.primitives.len(),
            scene.lights.len()
        );
        let (sets, mut tracers) = ours(&ctx, scene, w, h);
        tracers.extend(cwbvh::cwbvh_round(scene, &sets));
        if let Some(exe) = &embree {
            tracers.extend(embree::embree_round(exe, scene, &sets));
        }
        let rows = interleaved(&mut tracers, repeats);
        drop(tracers);
        print_rows(name, &sets, &rows, &mut csv);
    }
    let dir = Path::new(REPO).join("target/bench");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("rays.csv");
    std::fs::write(&path, csv).unwrap();
    let per = match scenes.iter().find(|(n, _)| n == "seed_checker") {
        Some((name, seed)) => per_pass::per_pass(&ctx, name, seed, w, h),
        None => String::new(),
    };
    let per_path = dir.join("rays_per_pass.csv");
    std::fs::write(
        &per_path,
        format!("scene,mode,pass,rays_per_pixel,wgsl_ms,cpu_ms\n{per}"),
    )
    .unwrap();
    println!("\nwrote {} and {}", path.display(), per_path.display());
}

/// Rounds of every tracer, round 0 the warm-up; each (tracer, set)'s median time.
fn interleaved(tracers: &mut [Round], repeats: usize) -> Vec<Row> {
    let mut all: Vec<Row> = Vec::new();
    for round in 0..=repeats {
        for t in tracers.iter_mut() {
            let rows = t();
            if round > 0 {
                all.extend(rows);
            }
        }
    }
    let mut out: Vec<Row> = Vec::new();
    for r in &all {
        if !out.iter().any(|o| o.tracer == r.tracer && o.set == r.set) {
            let ms = all
                .iter()
                .filter(|o| o.tracer == r.tracer && o.set == r.set)
                .map(|o| o.ms);
            out.push(Row {
                tracer: r.tracer.clone(),
                set: r.set,
                rays: r.rays,
                hits: r.hits,
                ms: median(ms.collect()),
            });
        }
    }
    out
}

/// Our two tracers on the three ray sets: the sets (primary rays from the CPU twin's
/// G-buffer pass, shadow rays from its surfaces) and a round of each.
fn ours<'a>(
    ctx: &'a GpuContext,
    scene: &'a restir_scene::Scene,
    w: u32,
    h: u32,
) -> (Vec<RaySet>, Vec<Round<'a>>) {
    let settings = Settings::default();
    // Every shadow ray traced: no point-light visibility word answers one from an
    // earlier set (`point_visibility`).
    let u = FrameUniforms {
        point_targets: 0,
        ..scene.frame_uniforms(&settings, w, h, 0)
    };
    let mut st = FrameState::new(w, h);
    let mut gpu = GpuRenderer::new(ctx, scene, w, h).unwrap_or_else(|e| panic!("{e:#}"));
    let dispatch = |pass| Dispatch {
        pass,
        iteration: 0,
        input: Slot::A,
        output: Slot::B,
    };
    restir_cpu::gbuffer::gbuffer(scene, &u, &mut st.gbuffer_current);
    let gbuf = st.gbuffer_current.clone();
    let pixels = (w * h) as usize;
    let primary: Vec<[f32; 8]> = (0..pixels as u32)
        .map(|i| {
            let (o, d) = restir_cpu::geometry::primary_ray(&u.camera, w, h, i % w, i / w);
            [o.x, o.y, o.z, 0.0, d.x, d.y, d.z, f32::INFINITY]
        })
        .collect();
    let mut sets = vec![RaySet {
        name: "primary",
        kind: 0,
        rays: primary,
    }];
    // Shadow rays: pass visibility, from every surface to its reservoir's sample (light,
    // point on it): every surface to light 0's first corner, or to a light and (area
    // lights) a point inside it, both drawn by a hash of the pixel.
    let n = scene.lights.len().max(1) as u64;
    let hash = |i: usize| (i as u64).wrapping_mul(2654435761);
    let shadow: [(&'static str, Box<dyn Fn(usize) -> (u32, u32)>); 2] = [
        ("coherent shadow", Box::new(|_| (0, 0))),
        (
            "incoherent shadow",
            Box::new(move |i| {
                let light = (hash(i) >> 7) as u32 % n as u32;
                // a, b below 1/2: inside a triangle light (a + b < 1).
                let uv = (hash(i ^ 0x5bd1) >> 17) as u32 & 0x7fff_7fff;
                (light, uv)
            }),
        ),
    ];
    let mut reservoirs: Vec<Vec<Reservoir>> = Vec::new();
    for (name, sample_of) in shadow {
        if scene.lights.is_empty() {
            break;
        }
        let res: Vec<Reservoir> = (0..pixels)
            .map(|i| {
                let (light, uv) = sample_of(i);
                Reservoir {
                    light,
                    uv,
                    w: 1.0,
                    m: 1.0,
                    visible: 0,
                }
            })
            .collect();
        let rays = gbuf
            .iter()
            .zip(&res)
            .filter(|(g, _)| g.hit != 0)
            .map(|(g, r)| {
                // As `traversal::occluded_from`: from the surface moved along its normal
                // to the sample's point, stopping short of it.
                let l = &scene.lights[r.light as usize];
                let y = restir_cpu::geometry::light_point(l, r.uv);
                let o = glam::Vec3::from(g.position)
                    + glam::Vec3::from(g.normal) * restir_cpu::geometry::hit_eps(g);
                let to = y - o;
                let dist = to.length();
                let d = to / dist;
                let end = dist - restir_cpu::geometry::ray_eps(g, y);
                [o.x, o.y, o.z, 0.0, d.x, d.y, d.z, end.max(0.0)]
            })
            .collect();
        sets.push(RaySet {
            name,
            kind: 1,
            rays,
        });
        reservoirs.push(res);
    }
    let names: Vec<&'static str> = sets.iter().map(|s| s.name).collect();
    let surfaces = gbuf.iter().filter(|g| g.hit != 0).count();
    let blocked = |r: &[Reservoir], gbuf: &[GBufferEntry]| {
        r.iter()
            .zip(gbuf)
            .filter(|(r, g)| g.hit != 0 && r.w == 0.0)
            .count()
    };
    let row = |tracer: &str, set, rays, hits, ms| Row {
        tracer: tracer.into(),
        set,
        rays,
        hits,
        ms,
    };
    let cpu = {
        let (names, reservoirs, mut st) = (names.clone(), reservoirs.clone(), st.clone());
        Box::new(move || {
            let t = Instant::now();
            restir_cpu::gbuffer::gbuffer(scene, &u, &mut st.gbuffer_current);
            let ms = t.elapsed().as_secs_f64() * 1e3;
            let hits = st.gbuffer_current.iter().filter(|g| g.hit != 0).count();
            let mut rows = vec![row("CPU twin", names[0], pixels, hits, ms)];
            for (k, res) in reservoirs.iter().enumerate() {
                let mut out = res.clone();
                let t = Instant::now();
                let mut words = vec![0; out.len()];
                restir_cpu::visibility::visibility(scene, &u, &gbuf, &mut out, &mut words);
                let ms = t.elapsed().as_secs_f64() * 1e3;
                let hits = blocked(&out, &gbuf);
                rows.push(row("CPU twin", names[k + 1], surfaces, hits, ms));
            }
            rows
        }) as Round<'a>
    };
    let wgsl = Box::new(move || {
        gpu.write_state(&st).unwrap();
        let ms = gpu.run(&u, &[dispatch(Pass::Gbuffer)]).unwrap().dispatches[0].ms;
        let got = gpu.read_state().unwrap();
        let hits = got.gbuffer_current.iter().filter(|g| g.hit != 0).count();
        let mut rows = vec![row("WGSL", names[0], pixels, hits, ms)];
        for (k, res) in reservoirs.iter().enumerate() {
            *st.slot_mut(Slot::B) = res.clone();
            gpu.write_state(&st).unwrap();
            let ms = gpu
                .run(&u, &[dispatch(Pass::Visibility)])
                .unwrap()
                .dispatches[0]
                .ms;
            let got = gpu.read_state().unwrap();
            let hits = blocked(got.slot(Slot::B), &st.gbuffer_current);
            rows.push(row("WGSL", names[k + 1], surfaces, hits, ms));
        }
        rows
    }) as Round<'a>;
    (sets, vec![cpu, wgsl])
}

fn print_rows(scene: &str, sets: &[RaySet], rows: &[Row], csv: &mut String) {
    println!(
        "{:<18} {:<15} {:>9} {:>9} {:>9} {:>10} {:>9} {:>14}",
        "set", "tracer", "rays", "hits", "- twin's", "median ms", "Mrays/s", "Embree single/"
    );
    for s in sets {
        let of = |t: &str| rows.iter().find(|r| r.set == s.name && r.tracer == t);
        let embree = of("Embree single").map(|r| r.rays as f64 / r.ms);
        let twin = of("CPU twin").map_or(0, |r| r.hits as i64);
        for r in rows.iter().filter(|r| r.set == s.name) {
            let rate = r.rays as f64 / r.ms / 1e3;
            let ratio = embree.map_or("-".into(), |e| {
                format!("{:.2}x", e / (r.rays as f64 / r.ms))
            });
            println!(
                "{:<18} {:<15} {:>9} {:>9} {:>9} {:>10.2} {:>9.2} {:>14}",
                s.name,
                r.tracer,
                r.rays,
                r.hits,
                r.hits as i64 - twin,
                r.ms,
                rate,
                ratio
            );
            csv.push_str(&format!(
                "{scene},{},{},{},{},{:.4},{:.4}\n",
                r.tracer, s.name, r.rays, r.hits, r.ms, rate
            ));
        }
    }
}
