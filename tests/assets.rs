//! Mesh assets: Wavefront OBJ and glTF 2.0 files placed by the mesh's fields or their
//! node transforms, glTF materials (albedo, emission), and broken files refused with a
//! message naming the field and the fault.

mod common;
use common::*;
use restir_frame::PRIM_TRIANGLE;
use restir_scene::*;

/// A scene file in a fresh folder beside its asset files, loaded.
fn with_assets(mesh: &str, files: &[(&str, &[u8])]) -> Result<Scene, String> {
    assets_scene(&format!("material = \"m\"\n{mesh}"), files)
}

/// `with_assets` without the mesh's material.
fn assets_scene(mesh: &str, files: &[(&str, &[u8])]) -> Result<Scene, String> {
    // A folder of its own per call: tests run in parallel threads.
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("restir-assets-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    let text = format!(
        "[film]\nwidth = 8\nheight = 8\nexposure = 1.0\n[camera]\nprojection = \"orthographic\"\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nview_width = 4.0\n[materials.m]\nalbedo = [0.5, 0.5, 0.5]\n[[meshes]]\n{mesh}\n"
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

/// A glTF file read without a mesh material brings its own: base colour as albedo, the
/// emissive factor times KHR_materials_emissive_strength as emission (so its triangle is
/// a light); with a mesh material, that one wins; an OBJ needs one.
#[test]
fn gltf_materials_give_albedo_and_emission() {
    let (json, bin) = gltf_triangle();
    let json = json
        .replace(r#""indices": 1}"#, r#""indices": 1, "material": 0}"#)
        .replace(
            r#""buffers""#,
            r#""extensionsUsed": ["KHR_materials_emissive_strength"],
      "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.2, 0.4, 0.6, 1.0]},
        "emissiveFactor": [1.0, 0.5, 0.25],
        "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4.0}}}],
      "buffers""#,
        );
    let files: &[(&str, &[u8])] = &[("tri.gltf", json.as_bytes()), ("tri.bin", &bin)];
    let own = assets_scene("file = \"tri.gltf\"", files).unwrap();
    let m = &own.materials[own.primitives[0].material as usize];
    assert_eq!(m.albedo, [0.2, 0.4, 0.6]);
    assert_eq!(m.emission, [4.0, 2.0, 1.0]);
    assert_eq!(own.lights.len(), 1, "its triangle is a light");
    assert_eq!(own.lights[0].emission, [4.0, 2.0, 1.0]);
    assert!(
        (own.lights[0].area - 2.0).abs() < 1e-6,
        "area {}",
        own.lights[0].area
    );
    let given = with_assets("file = \"tri.gltf\"", files).unwrap();
    assert!(
        given.lights.is_empty(),
        "the mesh's own material replaces the file's"
    );
    let Err(e) = assets_scene(
        "file = \"tri.obj\"",
        &[("tri.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")],
    ) else {
        panic!("an OBJ mesh without a material loaded");
    };
    assert!(e.contains("meshes[0].material") && e.contains("OBJ"), "{e}");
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
