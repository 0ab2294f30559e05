//! The seed scene as docs/design.md section 9 describes it, and its exposure.

mod common;
use common::*;
use restir_frame::*;
use restir_scene::*;

#[test]
fn seed_scene_matches_design_section_9() {
    let s = scene("scenes/seed_checker.toml");
    assert_eq!((s.film.width, s.film.height), (800, 600));
    assert_eq!(s.camera.projection, Projection::Orthographic);
    let spheres: Vec<&Primitive> = s
        .primitives
        .iter()
        .filter(|p| p.kind == PRIM_SPHERE)
        .collect();
    assert_eq!(spheres.len(), 96);
    for p in &spheres {
        assert_eq!(p.radius, 22.0);
        let (cx, cy) = (
            (p.p[0] + 400.0 - 25.0) / 50.0,
            (p.p[1] + 300.0 - 25.0) / 50.0,
        );
        assert_eq!(cx.fract(), 0.0);
        assert_eq!(cy.fract(), 0.0);
        assert_eq!((cx as i32 + cy as i32) % 2, 0, "sphere on an odd square");
        assert_eq!(p.p[2], 22.0);
    }
    assert_eq!(
        s.primitives.iter().filter(|p| p.kind == PRIM_QUAD).count(),
        1
    );
    assert_eq!(s.lights.len(), 7);
    let scale = 125.0 * std::f32::consts::PI;
    let l0 = &s.lights[0];
    assert_eq!(l0.position, [-200.0, -200.0, 200.0]);
    for (got, want) in l0
        .intensity
        .iter()
        .zip([600.0 * scale, 120.0 * scale, 120.0 * scale])
    {
        assert!((got - want).abs() <= 1e-4 * want);
    }
    // Pixel (x, y) looks down from (x + 0.5 - 400, 299.5 - y, 100).
    let u = s.frame_uniforms(&Settings::default(), 800, 600, 0);
    let (o, d) = restir_cpu::geometry::primary_ray(&u.camera, 800, 600, 0, 0);
    assert_eq!(o.to_array(), [-399.5, 299.5, 100.0]);
    assert_eq!(d.to_array(), [0.0, 0.0, -1.0]);
}

#[test]
fn seed_exposure_clips_under_one_percent_of_the_reference() {
    let s = scene("scenes/seed_checker.toml");
    let u = s.frame_uniforms(&Settings::default(), 800, 600, 0);
    let r = restir_cpu::reference(&s, &u);
    let clipped = restir_eval::clipped_fraction(&r, s.film.exposure);
    assert!(
        clipped < 0.01,
        "{:.2}% of the reference's pixels clip",
        clipped * 100.0
    );
    // ... and the exposure is not so low that the image is dim: at 1.5x it would clip more.
    assert!(restir_eval::clipped_fraction(&r, s.film.exposure * 1.5) > clipped);
}

#[test]
fn checker_and_shadows_in_the_reference() {
    let s = scene("scenes/seed_checker.toml");
    let u = s.frame_uniforms(&Settings::default(), 800, 600, 0);
    let g = |x, y| restir_cpu::gbuffer_pixel(&s, &u, x, y);
    // (25, 25): world (-374.5, 274.5): square cx = 0, cy = 11 (odd, no sphere): albedo 0.9.
    assert_eq!(g(25, 25).albedo, [0.9; 3]);
    // (75, 25): cx = 1, cy = 11: even, a sphere top.
    assert_eq!(g(75, 25).albedo, [0.95; 3]);
    // (51, 1): the corner of that square, beside the sphere: as in the seed, spheres sit on
    // the dark squares.
    assert_eq!(g(51, 1).albedo, [0.1; 3]);
    assert!((g(75, 25).position[2] - (22.0 + (22.0f32 * 22.0 - 0.5).sqrt())).abs() < 1e-3);
    // Every plane pixel of the reference is lit by at least one light or shadowed by all;
    // somewhere shadows must remove light compared with the unshadowed sum.
    let r = restir_cpu::reference(&s, &u);
    let mut shadowed = 0;
    for i in (0..800 * 600).step_by(97) {
        let e = g(i % 800, i / 800);
        let unshadowed: f32 = s
            .lights
            .iter()
            .map(|l| {
                restir_cpu::geometry::luminance(restir_cpu::geometry::unshadowed(
                    &e,
                    l,
                    u.ray_offset,
                ))
            })
            .sum();
        if restir_eval::luminance(&r[i as usize]) < 0.999 * unshadowed as f64 {
            shadowed += 1;
        }
    }
    assert!(
        shadowed > 100,
        "only {shadowed} sampled pixels lose light to shadows"
    );
}

#[test]
fn perspective_camera_reprojects_every_hit_to_its_pixel() {
    let s = scene("scenes/seed_perspective.toml");
    assert_eq!(s.camera.projection, Projection::Perspective);
    let (w, h) = (s.film.width, s.film.height);
    let u = s.frame_uniforms(&Settings::default(), w, h, 0);
    let (mut hits, mut sky, mut back) = (0, 0, 0);
    for y in 0..h {
        for x in 0..w {
            let g = restir_cpu::gbuffer_pixel(&s, &u, x, y);
            if g.hit == 0 {
                sky += 1;
                continue;
            }
            hits += 1;
            let p = restir_cpu::geometry::project(&u.camera, w, h, glam::Vec3::from(g.position));
            if let Some((px, py, depth)) = p {
                if (px, py) == (x, y) && (depth - g.depth).abs() <= 1e-4 * g.depth {
                    back += 1;
                }
            }
        }
    }
    assert!(
        sky > 0 && hits > 0,
        "the view holds both sky ({sky}) and geometry ({hits})"
    );
    assert!(
        back as f64 >= 0.999 * hits as f64,
        "only {back} of {hits} hits reproject to their pixel"
    );
}

#[test]
fn many_lights_scene_is_the_generator_output() {
    let text = std::fs::read_to_string(repo().join("scenes/many_lights.toml")).unwrap();
    assert_eq!(
        text,
        restir_scene::generate::many_lights(4096),
        "regenerate with `restir gen-many-lights --out scenes/many_lights.toml`"
    );
    let moving = std::fs::read_to_string(repo().join("scenes/many_lights_moving.toml")).unwrap();
    assert_eq!(
        moving,
        restir_scene::generate::many_lights_moving(4096),
        "regenerate with `restir gen-many-lights --moving-camera --out scenes/many_lights_moving.toml`"
    );
    assert_eq!(scene_from(&moving).frames(), Some(16));
    let s = scene_from(&text);
    assert_eq!(s.lights.len(), 4096);
    let lum: Vec<f32> = s
        .lights
        .iter()
        .map(|l| restir_cpu::geometry::luminance(glam::Vec3::from(l.intensity)))
        .collect();
    let (lo, hi) = lum
        .iter()
        .fold((f32::MAX, 0.0f32), |(a, b), &x| (a.min(x), b.max(x)));
    assert!(hi / lo > 300.0, "intensities span only {:.0}x", hi / lo);
    // The same layout at other counts: the first lights sit where they sit in the 4096 scene.
    let small = scene_from(&restir_scene::generate::many_lights(64));
    assert_eq!(small.lights[5].position, s.lights[5].position);
}

/// A scene file in a fresh folder beside its asset files, loaded.
fn with_assets(mesh: &str, files: &[(&str, &[u8])]) -> Result<Scene, String> {
    let dir = std::env::temp_dir().join(format!(
        "restir-assets-{}-{}",
        std::process::id(),
        files.len() + mesh.len()
    ));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    let text = format!(
        "[film]\nwidth = 8\nheight = 8\nexposure = 1.0\n[camera]\nprojection = \"orthographic\"\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nview_width = 4.0\n[materials.m]\nalbedo = [0.5, 0.5, 0.5]\n[[meshes]]\nmaterial = \"m\"\n{mesh}\n"
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, &text).unwrap();
    let r = load_scene(&path).map_err(|e| e.to_string());
    std::fs::remove_dir_all(&dir).unwrap();
    r
}

/// The triangles' corners, sorted, to 1e-4.
fn corners(s: &Scene) -> Vec<[i64; 3]> {
    let mut v: Vec<[i64; 3]> = s
        .primitives
        .iter()
        .flat_map(|p| {
            let (o, u, w) = (
                glam::Vec3::from(p.p),
                glam::Vec3::from(p.u),
                glam::Vec3::from(p.v),
            );
            [o, o + u, o + w]
        })
        .map(|c| (c * 1e4).round().as_i64vec3().to_array())
        .collect();
    v.sort();
    v
}

/// A glTF 2.0 file with one triangle under two nodes (a translation, then a scale), and
/// its buffer.
fn gltf_triangle() -> (String, Vec<u8>) {
    let mut bin: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    bin.extend([0u16, 1, 2, 0].iter().flat_map(|i| i.to_le_bytes()));
    let json = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
      "nodes": [{"translation": [1.0, 0.5, 0.0], "children": [1]}, {"scale": [2.0, 2.0, 2.0], "mesh": 0}],
      "meshes": [{"name": "tri", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
      "buffers": [{"uri": "tri.bin", "byteLength": 44}],
      "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "max": [1.0, 1.0, 0.0], "min": [0.0, 0.0, 0.0]},
                    {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]}"#;
    (json.to_string(), bin)
}

#[test]
fn obj_and_gltf_assets_load_with_their_transforms() {
    // The same triangle three ways: inline, from OBJ placed by the mesh's fields, from glTF
    // placed by its nodes (translate after scale: corners 2 v + (1, 0.5, 0)).
    let inline = with_assets(
        "positions = [[1.0, 0.5, 0.0], [3.0, 0.5, 0.0], [1.0, 2.5, 0.0]]\ntriangles = [[0, 1, 2]]",
        &[],
    )
    .unwrap();
    let obj = with_assets(
        "file = \"tri.obj\"\nscale = 2.0\nrotation = [0.0, 0.0, 90.0]\ntranslation = [1.0, 0.5, 0.0]",
        &[("tri.obj", b"v 0 0 0\nv 0 -1 0\nv 1 0 0\nf 1 2 3\n")],
    )
    .unwrap();
    let (json, bin) = gltf_triangle();
    let gltf = with_assets(
        "file = \"tri.gltf\"",
        &[("tri.gltf", json.as_bytes()), ("tri.bin", &bin)],
    )
    .unwrap();
    assert_eq!(corners(&inline).len(), 3);
    assert_eq!(
        corners(&obj),
        corners(&inline),
        "OBJ, scaled, turned and moved"
    );
    assert_eq!(
        corners(&gltf),
        corners(&inline),
        "glTF through its node transforms"
    );
    // The bunny: a real scanned mesh, all of its triangles, standing on the floor.
    let b = scene("scenes/bunny.toml");
    let tris = b
        .primitives
        .iter()
        .filter(|p| p.kind == PRIM_TRIANGLE)
        .count();
    assert_eq!(tris, 3674);
    let top = b.primitives.iter().map(|p| p.p[2]).fold(0.0f32, f32::max);
    assert!((280.0..300.0).contains(&top), "the bunny is {top} tall");
}

#[test]
fn broken_assets_name_the_file_and_what_is_wrong() {
    let (json, bin) = gltf_triangle();
    let cases: Vec<(&str, Vec<(&str, Vec<u8>)>, &str)> = vec![
        ("file = \"none.obj\"", vec![], "cannot read"),
        (
            "file = \"t.obj\"",
            vec![("t.obj", b"v 0 0 0\nv 1 0 0\nf 1 2 9\n".to_vec())],
            "t.obj",
        ),
        (
            "file = \"t.obj\"",
            vec![("t.obj", b"v 0 0 0\n".to_vec())],
            "no faces",
        ),
        (
            "file = \"t.obj\"",
            vec![("t.obj", b"v 0 nan 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec())],
            "vertex 0",
        ),
        (
            "file = \"t.ply\"",
            vec![("t.ply", b"ply\n".to_vec())],
            "unknown asset type",
        ),
        (
            "file = \"t.gltf\"",
            vec![("t.gltf", b"{\"asset\": ".to_vec())],
            "not a readable glTF",
        ),
        (
            "file = \"t.gltf\"",
            vec![("t.gltf", json.clone().into_bytes())],
            "buffers cannot be read",
        ),
        (
            "file = \"t.gltf\"",
            vec![
                (
                    "t.gltf",
                    json.replace(
                        "\"count\": 3, \"type\": \"SCALAR\"",
                        "\"count\": 2, \"type\": \"SCALAR\"",
                    )
                    .into_bytes(),
                ),
                ("tri.bin", bin.clone()),
            ],
            "not a whole number of triangles",
        ),
        (
            "file = \"t.gltf\"",
            vec![
                (
                    "t.gltf",
                    json.replace("\"byteLength\": 36}", "\"byteLength\": 400}")
                        .into_bytes(),
                ),
                ("tri.bin", bin.clone()),
            ],
            "POSITION",
        ),
        (
            "file = \"t.obj\"\npositions = [[0.0, 0.0, 0.0]]",
            vec![("t.obj", b"v 0 0 0\n".to_vec())],
            "not both",
        ),
        (
            "positions = [[0.0, 0.0, 0.0]]\ntriangles = []\nscale = 2.0",
            vec![],
            "has none",
        ),
        (
            "file = \"t.obj\"\nscale = -1.0",
            vec![("t.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec())],
            "positive",
        ),
    ];
    for (mesh, files, want) in cases {
        let files: Vec<(&str, &[u8])> = files.iter().map(|(n, b)| (*n, &b[..])).collect();
        let Err(e) = with_assets(mesh, &files) else {
            panic!("{mesh}: loaded");
        };
        assert!(e.contains("meshes[0]") && e.contains(want), "{mesh}: {e}");
    }
}
