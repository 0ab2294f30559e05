//! Vertex normals and colours. The G-buffer's normal is the triangle's corners' normals
//! interpolated at the hit, on the side of the triangle that faces the camera and within
//! MIN_SHADING_COS of its own normal; its albedo is the material's times the corners'
//! colours interpolated. glTF's NORMAL (through its node's inverse transpose) and
//! COLOR_0, OBJ's `vn` and colours arrive (under motion: tests/moving_attributes.rs).
//! Expected values are computed here, not by the renderer's code. GPU = CPU:
//! tests/gpu_vs_cpu.rs.

mod common;
use common::*;
use glam::{DVec2, DVec3};
use restir_frame::*;
use restir_scene::*;

/// An orthographic camera looking down -z at the square [-2, 2]^2, 8 x 8 pixels.
const HEAD: &str = "[film]\nwidth = 8\nheight = 8\nexposure = 1.0
[camera]\nprojection = \"orthographic\"\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]\nview_width = 4.0
[materials.m]\nalbedo = [0.5, 0.5, 0.5]
[[lights]]\nposition = [0.0, 0.0, 5.0]\ncolor = [1.0, 1.0, 1.0]\nintensity = 1.0
";

/// A triangle larger than the view, corners a, b, c (z = 0), with `normals`.
const CORNERS: [[f64; 2]; 3] = [[-3.0, -3.0], [9.0, -3.0], [-3.0, 9.0]];

fn triangle_scene(normals: [[f64; 3]; 3]) -> Scene {
    triangle_with("normals", normals)
}

/// The triangle with the per-vertex `field` (normals or colors) `values`.
fn triangle_with(field: &str, values: [[f64; 3]; 3]) -> Scene {
    let p = CORNERS.map(|c| format!("[{:?}, {:?}, 0.0]", c[0], c[1]));
    let n = values.map(|v| format!("[{:?}, {:?}, {:?}]", v[0], v[1], v[2]));
    scene_from(&format!(
        "{HEAD}[[meshes]]\npositions = [{}]\ntriangles = [[0, 1, 2]]\n{field} = [{}]\nmaterial = \"m\"\n",
        p.join(", "),
        n.join(", ")
    ))
}

/// The CPU twin's G-buffer normals of an n x n image.
fn normals(scene: &Scene, n: u32) -> Vec<DVec3> {
    let u = scene.frame_uniforms(&Settings::default(), n, n, 0);
    let mut g = vec![GBufferEntry::default(); (n * n) as usize];
    restir_cpu::gbuffer::gbuffer(scene, &u, &mut g);
    g.iter()
        .map(|e| DVec3::from(e.normal.map(f64::from)))
        .collect()
}

/// Pixel (x, y)'s barycentric coordinates in the triangle: its centre is at
/// (-2 + (x + 0.5) / 2, 2 - (y + 0.5) / 2).
fn barycentric(x: u32, y: u32) -> [f64; 3] {
    let p = DVec2::new(-2.0 + (x as f64 + 0.5) * 0.5, 2.0 - (y as f64 + 0.5) * 0.5);
    let [a, b, c] = CORNERS.map(DVec2::from);
    let (e1, e2, q) = (b - a, c - a, p - a);
    let det = e1.perp_dot(e2);
    let (u, v) = (q.perp_dot(e2) / det, e1.perp_dot(q) / det);
    [1.0 - u - v, u, v]
}

#[test]
fn the_normal_is_the_corners_normals_interpolated_at_the_hit() {
    let given = [[0.3, 0.0, 1.0], [0.0, -0.4, 1.0], [-0.2, 0.5, 1.0]];
    let s = triangle_scene(given);
    let got = normals(&s, 8);
    let unit = given.map(|v| DVec3::from(v).normalize());
    for y in 0..8 {
        for x in 0..8 {
            let w = barycentric(x, y);
            let want = (unit[0] * w[0] + unit[1] * w[1] + unit[2] * w[2]).normalize();
            let g = got[(y * 8 + x) as usize];
            assert!(
                (g - want).length() < 1e-5,
                "pixel ({x}, {y}): {g} against {want}"
            );
        }
    }
    // Without normals the same triangle is flat: its own normal, toward the camera.
    let flat = scene_from(&format!(
        "{HEAD}[[meshes]]\npositions = [[-3.0, -3.0, 0.0], [9.0, -3.0, 0.0], [-3.0, 9.0, 0.0]]\ntriangles = [[0, 1, 2]]\nmaterial = \"m\"\n"
    ));
    assert!(flat.prim_normals.is_empty());
    assert!(normals(&flat, 8).iter().all(|n| *n == DVec3::Z));
}

/// Normals that point away from the camera are taken from the side it sees; one that
/// leans past MIN_SHADING_COS from the triangle's normal is turned back to it, in the
/// plane of the two.
#[test]
fn normals_keep_to_the_seen_side_and_within_the_least_cosine() {
    let away = triangle_scene([[0.2, 0.1, -1.0]; 3]);
    let want = DVec3::new(-0.2, -0.1, 1.0).normalize();
    assert!(normals(&away, 8)
        .iter()
        .all(|n| (*n - want).length() < 1e-6));

    let grazing = triangle_scene([[1.0, 0.0, 0.01]; 3]);
    let c = MIN_SHADING_COS as f64;
    let want = DVec3::new((1.0 - c * c).sqrt(), 0.0, c);
    for n in normals(&grazing, 8) {
        assert!((n - want).length() < 1e-6, "{n} against {want}");
    }
}

/// A sphere of 1,280 triangles with its vertices' true normals: they interpolate, at
/// every hit, to the hit's direction from the centre (the barycentric blend of the
/// corners, as the position is), which is what the G-buffer holds; without them each
/// facet's normal (0.04 off on average).
#[test]
fn a_tessellated_sphere_with_vertex_normals_has_the_spheres_normals() {
    let (positions, triangles) = icosphere(3);
    let fmt = |v: &DVec3| format!("[{:?}, {:?}, {:?}]", v.x, v.y, v.z);
    let p: Vec<String> = positions.iter().map(|v| fmt(&(*v * 1.8))).collect();
    let n: Vec<String> = positions.iter().map(fmt).collect();
    let t: Vec<String> = triangles.iter().map(|t| format!("{t:?}")).collect();
    let mesh = format!(
        "[[meshes]]\npositions = [{}]\ntriangles = [{}]\nmaterial = \"m\"\n",
        p.join(", "),
        t.join(", ")
    );
    let smooth_mesh = mesh.replace(
        "material",
        &format!("normals = [{}]\nmaterial", n.join(", ")),
    );
    let err = |text: String| {
        let s = scene_from(&format!("{HEAD}{text}"));
        let u = s.frame_uniforms(&Settings::default(), 64, 64, 0);
        let mut g = vec![GBufferEntry::default(); 64 * 64];
        restir_cpu::gbuffer::gbuffer(&s, &u, &mut g);
        let hits: Vec<f64> = g
            .iter()
            .filter(|e| e.hit != 0)
            .map(|e| {
                let exact = DVec3::from(e.position.map(f64::from)).normalize();
                (DVec3::from(e.normal.map(f64::from)) - exact).length()
            })
            .collect();
        assert!(hits.len() > 2000, "{} pixels see the sphere", hits.len());
        hits.iter().sum::<f64>() / hits.len() as f64
    };
    let (flat, smooth) = (err(mesh), err(smooth_mesh));
    assert!(flat > 0.03 && smooth < 1e-5, "flat {flat}, smooth {smooth}");
}

/// An icosahedron subdivided `levels` times, on the unit sphere.
fn icosphere(levels: u32) -> (Vec<DVec3>, Vec<[usize; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<DVec3> = [
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ]
    .iter()
    .map(|p| DVec3::from(*p).normalize())
    .collect();
    let mut f: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut half = |a: usize, b: usize, v: &mut Vec<DVec3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push(((v[a] + v[b]) / 2.0).normalize());
                v.len() - 1
            })
        };
        let mut next = Vec::new();
        for [a, b, c] in f {
            let (ab, bc, ca) = (half(a, b, &mut v), half(b, c, &mut v), half(c, a, &mut v));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = next;
    }
    (v, f)
}

/// glTF's NORMAL is moved by its node's inverse transpose (a scale of 2 along y halves
/// a normal's y against x); OBJ's `vn` arrives as given; a mesh's `normals` of the
/// wrong count is refused by name.
#[test]
fn gltf_and_obj_normals_arrive_moved_as_normals_are() {
    let dir = tmp("vertex-normals");
    let n = std::f32::consts::FRAC_1_SQRT_2;
    let bin: Vec<u8> = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        .iter()
        .chain(&[[n, n, 0.0]; 3])
        .flatten()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    std::fs::write(dir.join("t.bin"), &bin).unwrap();
    let json = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
  "nodes": [{"mesh": 0, "scale": [1.0, 2.0, 1.0]}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}}]}],
  "buffers": [{"uri": "t.bin", "byteLength": 72}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 36}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
    {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"}]}"#;
    std::fs::write(dir.join("t.gltf"), json).unwrap();
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0.6 0.8\nf 1//1 2//1 3//1\n";
    std::fs::write(dir.join("t.obj"), obj).unwrap();
    let load = |mesh: &str| {
        let path = dir.join("s.toml");
        std::fs::write(&path, format!("{HEAD}[[meshes]]\n{mesh}material = \"m\"\n")).unwrap();
        load_scene(&path)
    };
    let s = load("file = \"t.gltf\"\n").unwrap_or_else(|e| panic!("{e}"));
    let want = DVec3::new(1.0, 0.5, 0.0).normalize();
    let got = DVec3::from(s.prim_normals[0].n1.map(f64::from));
    assert!((got - want).length() < 1e-6, "{got} against {want}");
    assert!(
        !s.notes.iter().any(|n| n.contains("NORMAL")),
        "{:?}",
        s.notes
    );
    let s = load("file = \"t.obj\"\n").unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(s.prim_normals[0].n2, [0.0, 0.6, 0.8]);
    assert!(!s.notes.iter().any(|n| n.contains("vn")), "{:?}", s.notes);
    let short = "positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]\ntriangles = [[0, 1, 2]]\nnormals = [[0.0, 0.0, 1.0]]\n";
    let e = load(short).err().expect("two normals short").to_string();
    assert!(
        e.contains("meshes[0].normals") && e.contains("one normal per position"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The albedo is the material's (0.5) times the corners' colours interpolated.
#[test]
fn the_albedo_is_the_corners_colours_interpolated_times_the_materials() {
    let given = [[1.0, 0.2, 0.0], [0.0, 1.0, 0.4], [0.3, 0.0, 1.0]];
    let s = triangle_with("colors", given);
    let u = s.frame_uniforms(&Settings::default(), 8, 8, 0);
    let mut g = vec![GBufferEntry::default(); 64];
    restir_cpu::gbuffer::gbuffer(&s, &u, &mut g);
    let c = given.map(DVec3::from);
    for y in 0..8 {
        for x in 0..8 {
            let w = barycentric(x, y);
            let want = (c[0] * w[0] + c[1] * w[1] + c[2] * w[2]) * 0.5;
            let got = DVec3::from(g[(y * 8 + x) as usize].albedo.map(f64::from));
            assert!(
                (got - want).length() < 1e-6,
                "pixel ({x}, {y}): {got} against {want}"
            );
        }
    }
    let e = scene_text_err(&format!(
        "{HEAD}[[meshes]]\npositions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
triangles = [[0, 1, 2]]\ncolors = [[1.0, 1.0, 1.0], [1.0, 1.5, 1.0], [1.0, 1.0, 1.0]]\nmaterial = \"m\"\n"
    ));
    assert!(
        e.contains("meshes[0].colors[1][1]") && e.contains("[0, 1]"),
        "{e}"
    );
}

fn scene_text_err(text: &str) -> String {
    match parse_scene(std::path::Path::new("inline.toml"), text) {
        Ok(_) => panic!("loaded: {text}"),
        Err(e) => e.to_string(),
    }
}

/// glTF's COLOR_0 as normalised bytes with alpha (RGBA, alpha left out) and an OBJ's
/// colours after `v` arrive as the triangle's corners' colours.
#[test]
fn gltf_color_0_and_obj_vertex_colours_arrive() {
    let dir = tmp("vertex-colours");
    let mut bin: Vec<u8> = [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        .iter()
        .flatten()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    bin.extend([255u8, 0, 0, 255, 0, 51, 0, 255, 0, 0, 255, 128]);
    std::fs::write(dir.join("c.bin"), &bin).unwrap();
    let json = r#"{"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "COLOR_0": 1}}]}],
  "buffers": [{"uri": "c.bin", "byteLength": 48}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 12}],
  "accessors": [
    {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 0.0]},
    {"bufferView": 1, "componentType": 5121, "normalized": true, "count": 3, "type": "VEC4"}]}"#;
    std::fs::write(dir.join("c.gltf"), json).unwrap();
    std::fs::write(
        dir.join("c.obj"),
        "v 0 0 0 1 0.5 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n",
    )
    .unwrap();
    let load = |file: &str| {
        let path = dir.join("s.toml");
        std::fs::write(
            &path,
            format!("{HEAD}[[meshes]]\nfile = \"{file}\"\nmaterial = \"m\"\n"),
        )
        .unwrap();
        load_scene(&path).unwrap_or_else(|e| panic!("{e}"))
    };
    let s = load("c.gltf");
    let c = s.prim_colors[0];
    let near = |a: [f32; 3], b: [f32; 3]| (0..3).all(|k| (a[k] - b[k]).abs() < 1e-6);
    assert!(
        near(c.c0, [1.0, 0.0, 0.0]) && near(c.c1, [0.0, 0.2, 0.0]) && near(c.c2, [0.0, 0.0, 1.0]),
        "{c:?}"
    );
    assert!(
        !s.notes.iter().any(|n| n.contains("COLOR")),
        "{:?}",
        s.notes
    );
    let s = load("c.obj");
    let c = s.prim_colors[0];
    assert_eq!(
        (c.c0, c.c1, c.c2),
        ([1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0])
    );
    assert!(scene("scenes/cornell_box.toml").prim_colors.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}
