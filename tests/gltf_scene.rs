//! A glTF file rendered by itself (`restir --scene model.glb`): its camera and its
//! KHR_lights_punctual point, spot and directional lights arrive with the file's numbers,
//! strips and fans become the triangles glTF defines, the
//! summary line counts what the file holds, and `--camera` out of range is one line.
//! Small files are written here; the last test reads assimp-testmodels' 2CylinderEngine.

mod common;
use common::gltf::*;
use common::*;
use glam::Vec3;
use restir_scene::*;
use std::path::Path;

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).length() < 1e-5
}

/// Two cameras: 0 perspective on a node moved to (1, 2, 10) and turned 90 degrees about
/// y (so it looks down -x), 1 orthographic at (0, 0, 5).
const CAMERAS: &str = r#""cameras": [
    {"type": "perspective", "name": "persp", "perspective": {"yfov": 0.5, "aspectRatio": 1.5, "znear": 0.1}},
    {"type": "orthographic", "orthographic": {"xmag": 3.0, "ymag": 2.0, "znear": 0.1, "zfar": 100.0}}],"#;
const CAMERA_NODES: &str = r#"[{"mesh": 0},
    {"translation": [1.0, 2.0, 10.0], "rotation": [0.0, 0.70710678, 0.0, 0.70710678], "camera": 0},
    {"translation": [0.0, 0.0, 5.0], "camera": 1}]"#;

/// `cam.gltf` in `dir`: one triangle and the two cameras of `CAMERAS` on their nodes.
fn with_cameras(dir: &std::path::Path) -> std::path::PathBuf {
    gltf(
        dir,
        "cam.gltf",
        &[triangle()],
        CAMERA_NODES,
        "[0, 1, 2]",
        CAMERAS,
    )
}

#[test]
fn the_files_camera_arrives_with_the_files_numbers() {
    let dir = tmp("gltf-camera");
    let path = with_cameras(&dir);
    let s = load_scene(&path).unwrap_or_else(|e| panic!("{e}"));
    let c = s.camera;
    assert_eq!(c.projection, Projection::Perspective);
    assert!(close(c.position, Vec3::new(1.0, 2.0, 10.0)), "{c:?}");
    let forward = (c.look_at - c.position).normalize();
    assert!(close(forward, Vec3::NEG_X), "looks down -x: {forward}");
    assert!(close(c.up.normalize(), Vec3::Y), "{}", c.up);
    assert!((c.fov_y - 0.5f32.to_degrees()).abs() < 1e-4, "{}", c.fov_y);
    assert_eq!((s.film.width, s.film.height), (900, 600), "aspect 1.5");
    assert!(s.notes[0].contains("2 cameras"), "{}", s.notes[0]);
    assert!(s.notes[0].contains("camera 0 'persp'"), "{}", s.notes[0]);
    let o = load_scene_with(&path, LoadOptions { camera: Some(1) }).unwrap();
    assert_eq!(o.camera.projection, Projection::Orthographic);
    assert!(close(o.camera.position, Vec3::new(0.0, 0.0, 5.0)));
    assert!(close(
        (o.camera.look_at - o.camera.position).normalize(),
        Vec3::NEG_Z
    ));
    assert_eq!(o.camera.view_width, 6.0, "twice xmag");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_punctual_point_light_arrives_with_its_position_and_intensity() {
    let dir = tmp("gltf-point");
    // The light's node, at (1, 3, 0) scaled 2x, under one at (0, 0, 2): it is at (1, 3, 2).
    let nodes = r#"[{"mesh": 0}, {"translation": [0.0, 0.0, 2.0], "children": [2]},
        {"translation": [1.0, 3.0, 0.0], "scale": [2.0, 2.0, 2.0], "extensions": {"KHR_lights_punctual": {"light": 0}}}]"#;
    let lights = r#""extensionsUsed": ["KHR_lights_punctual"], "extensions": {"KHR_lights_punctual": {"lights": [
        {"type": "point", "name": "bulb", "color": [1.0, 0.5, 0.25], "intensity": 40.0}]}},"#;
    let path = gltf(&dir, "point.gltf", &[triangle()], nodes, "[0, 1]", lights);
    let s = load_scene(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.lights.len(), 1, "the file's light, no default one");
    let l = s.lights[0];
    assert!(
        close(Vec3::from(l.position), Vec3::new(1.0, 3.0, 2.0)),
        "{l:?}"
    );
    assert_eq!(
        l.emission,
        [40.0, 20.0, 10.0],
        "colour x intensity (cd as W/sr)"
    );
    assert_eq!(l.area, 0.0, "a point light");
    assert!(s.notes[0].contains("1 light;"), "{}", s.notes[0]);
    assert!(
        !s.notes.iter().any(|n| n.starts_with("warning")),
        "{:?}",
        s.notes
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A spot and a directional light (both along their nodes' -z, here the default), read
/// without a warning (KHR_lights_punctual, restir_scene's directional.rs).
#[test]
fn a_spot_and_a_directional_light_are_read() {
    let dir = tmp("gltf-spot");
    let nodes = r#"[{"mesh": 0}, {"extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"extensions": {"KHR_lights_punctual": {"light": 1}}}]"#;
    let lights = r#""extensionsUsed": ["KHR_lights_punctual"], "extensions": {"KHR_lights_punctual": {"lights": [
        {"type": "spot", "name": "torch", "intensity": 5.0, "spot": {"outerConeAngle": 0.5}},
        {"type": "directional", "name": "sun", "intensity": 2.0}]}},"#;
    let path = gltf(&dir, "spot.gltf", &[triangle()], nodes, "[0, 1, 2]", lights);
    let s = load_scene(&path).unwrap_or_else(|e| panic!("{e}"));
    let warned = |name: &str| s.notes.iter().any(|n| n.contains(name));
    assert!(!warned("torch") && !warned("sun"), "{:?}", s.notes);
    // The spot at its node (the origin), along its -z axis; the sun shining down, its
    // point far up; no default light.
    assert_eq!(s.lights.len(), 2);
    let (sun, spot) = match s.lights[0].area < 0.0 {
        true => (s.lights[0], s.lights[1]),
        false => (s.lights[1], s.lights[0]),
    };
    assert_eq!(spot.position, [0.0; 3]);
    assert_eq!(spot.edge1, [0.0, 0.0, -1.0]);
    assert!(sun.area < 0.0, "{sun:?}");
    assert_eq!(sun.position.map(|x| x + 0.0), [0.0, 0.0, 1e18]);
    assert_eq!(sun.emission, [2.0; 3]);
    assert!(
        s.notes[0].contains("the file's 2 point, spot and directional lights"),
        "{}",
        s.notes[0]
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Each triangle's corners in order (its winding), to 1e-4, the triangles sorted.
fn triangles(s: &Scene) -> Vec<[[i64; 3]; 3]> {
    let mut v: Vec<[[i64; 3]; 3]> = s
        .primitives
        .iter()
        .map(|p| {
            let (o, u, w) = (Vec3::from(p.p), Vec3::from(p.u), Vec3::from(p.v));
            [o, o + u, o + w].map(|c| (c * 1e4).round().as_i64vec3().to_array())
        })
        .collect();
    v.sort();
    v
}

#[test]
fn strips_and_fans_give_the_triangles_gltf_defines() {
    let dir = tmp("gltf-strip");
    let q = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    // The triangles of one primitive of `mode` over `positions`, as loaded.
    let loaded = |name: &str, positions: &[[f32; 3]], mode: u32| {
        let prim = Prim {
            positions,
            mode,
            material: None,
        };
        let path = gltf(&dir, name, &[prim], r#"[{"mesh": 0}]"#, "[0]", "");
        triangles(&load_scene(&path).unwrap_or_else(|e| panic!("{e}")))
    };
    let k = |v: [f32; 3]| v.map(|x| (x * 1e4).round() as i64);
    // (v0, v1, v2) and, the second turned to face the same way, (v1, v3, v2).
    let mut want = vec![[k(q[0]), k(q[1]), k(q[2])], [k(q[1]), k(q[3]), k(q[2])]];
    want.sort();
    assert_eq!(loaded("strip.gltf", &q, 5), want);
    let f = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let mut want = vec![[k(f[1]), k(f[2]), k(f[0])], [k(f[2]), k(f[3]), k(f[0])]];
    want.sort();
    assert_eq!(loaded("fan.gltf", &f, 6), want);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_summary_line_counts_what_the_file_holds() {
    let dir = tmp("gltf-summary");
    let png = image::RgbImage::from_pixel(2, 2, image::Rgb([188, 188, 188]));
    png.save(dir.join("grey.png")).unwrap();
    let q = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    let lamp = [[0.0, 0.0, 1.0], [0.0, 1.0, 1.0], [1.0, 0.0, 1.0]];
    let prims = [
        Prim {
            positions: &q,
            mode: 5,
            material: Some(0),
        },
        Prim {
            positions: &lamp,
            mode: 4,
            material: Some(1),
        },
    ];
    let extra = format!(
        r#"{CAMERAS} "materials": [{{"pbrMetallicRoughness": {{"baseColorTexture": {{"index": 0}}, "metallicFactor": 0.0}}}},
        {{"emissiveFactor": [1.0, 1.0, 1.0], "pbrMetallicRoughness": {{"metallicFactor": 0.0}}}}],
      "textures": [{{"source": 0}}], "images": [{{"uri": "grey.png"}}],
      "extensionsUsed": ["KHR_lights_punctual"], "extensions": {{"KHR_lights_punctual": {{"lights": [
        {{"type": "point", "intensity": 5.0}}, {{"type": "spot", "name": "torch", "spot": {{}}}}]}}}},"#
    );
    let nodes = CAMERA_NODES.trim_end_matches(']').to_string()
        + r#", {"translation": [0.5, 0.5, 3.0], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"extensions": {"KHR_lights_punctual": {"light": 1}}}]"#;
    let path = gltf(&dir, "all.gltf", &prims, &nodes, "[0, 1, 2, 3, 4]", &extra);
    let s = load_scene(&path).unwrap_or_else(|e| panic!("{e}"));
    let grey = s.materials.iter().find(|m| m.emission == [0.0; 3]).unwrap();
    assert_eq!(
        (grey.albedo, grey.texture),
        ([1.0; 3], 1),
        "the texture: {grey:?}"
    );
    let out = dir.join("out");
    let args = [
        "--scene",
        path.to_str().unwrap(),
        "--backend",
        "cpu",
        "--frames",
        "1",
    ];
    let o = restir(
        &[
            &args[..],
            &["--size", "16x12", "--out", out.to_str().unwrap()],
        ]
        .concat(),
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let first = err.lines().next().unwrap_or("");
    assert!(first.starts_with("all.gltf: "), "{err}");
    let counts = "3 triangles, 1 emitter, 2 materials, 1 texture, 2 cameras, 2 lights";
    assert!(first.contains(counts), "{first}");
    assert!(first.contains("light sampler: power"), "{first}");
    // The triangles give no texture coordinates: the texture is read at (0, 0), and said.
    // The spot light is read: no warning of it.
    assert!(!err.contains("spot light 1"), "{err}");
    for w in ["baseColorTexture without TEXCOORD ("] {
        let n = err
            .lines()
            .filter(|l| l.starts_with("warning: ") && l.contains(w));
        assert_eq!(n.count(), 1, "{w}: {err}");
    }
    let report = std::fs::read_to_string(out.join("report.json")).unwrap();
    assert!(report.contains(r#""light_sampler": "power""#), "{report}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_camera_out_of_range_is_one_line_naming_the_file_and_its_cameras() {
    let dir = tmp("gltf-camera99");
    let path = with_cameras(&dir);
    let scene = path.to_str().unwrap();
    let out = dir.join("out");
    let o = restir(&[
        "--scene",
        scene,
        "--camera",
        "99",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "{err}");
    for want in ["cam.gltf", "--camera 99", "2 cameras"] {
        assert!(lines[0].contains(want), "{want}: {err}");
    }
    assert!(!out.exists(), "nothing written");
    // A TOML scene has no cameras to pick.
    let toml = repo().join("scenes/seed_checker.toml");
    let o = restir(&["--scene", toml.to_str().unwrap(), "--camera", "0"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        (o.status.code(), err.lines().count()),
        (Some(2), 1),
        "{err}"
    );
    assert!(
        err.contains("seed_checker.toml") && err.contains("--camera 0"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// assimp-testmodels' 2CylinderEngine (scripts/test.sh installs it), rendered by itself.
pub const ENGINE: &str =
    "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";

/// The engine by itself: its one camera with the file's numbers (node 81's matrix, yfov
/// 0.3143), every triangle, a light at the camera, and a first image that shows it.
#[test]
fn the_2cylinder_engine_renders_through_its_own_camera() {
    assert!(
        Path::new(ENGINE).exists(),
        "{ENGINE} is missing: apt-get install assimp-testmodels (scripts/test.sh does)"
    );
    let s = load_scene(Path::new(ENGINE)).unwrap_or_else(|e| panic!("{e}"));
    let c = s.camera;
    assert!(
        close(c.position, Vec3::new(1005.9874, 766.31708, 953.34558)),
        "{c:?}"
    );
    let forward = (c.look_at - c.position).normalize();
    assert!(
        close(forward, -Vec3::new(0.6246952, 0.46852115, 0.624695)),
        "{forward}"
    );
    assert!(close(
        c.up.normalize(),
        Vec3::new(-0.33129436, 0.8834523, -0.3312946)
    ));
    assert!(
        (c.fov_y - 0.31434637f32.to_degrees()).abs() < 1e-4,
        "{}",
        c.fov_y
    );
    assert_eq!((s.film.width, s.film.height), (600, 600), "aspect ratio 1");
    assert_eq!(s.primitives.len(), 121_496);
    assert_eq!(s.lights.len(), 1, "no lights in the file: the default one");
    assert!(s.notes[0].contains("121496 triangles, 0 emitters, 34 materials"));
    // Its NORMAL is read: every triangle has vertex normals, and no warning says otherwise.
    assert!(
        !s.notes.iter().any(|n| n.contains("NORMAL")),
        "{:?}",
        s.notes
    );
    assert_eq!(s.prim_normals.len(), s.primitives.len());
    let u = s.frame_uniforms(&restir_frame::Settings::default(), 48, 48, 0);
    let img = restir_cpu::reference(&s, &u);
    let lit = img
        .iter()
        .filter(|p| restir_eval::luminance(p) > 0.01)
        .count();
    let share = lit as f64 / img.len() as f64;
    // The engine fills most of its camera's view, black sky around it.
    assert!((0.5..0.97).contains(&share), "{share} of the pixels lit");
    assert!(mean_luminance(&img) > 0.05, "{}", mean_luminance(&img));
}
