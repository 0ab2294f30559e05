//! Hostile glTF files through the binary: node cycles, instancing past the triangle
//! cap (2^30 instances; a 100k-triangle mesh under 3,000 nodes), buffers past the
//! 512 MiB cap or missing, accessors outside their views or of the wrong type (float
//! indices made the gltf crate panic; types are named as the file writes them, not as
//! the crate's enums), glTF 1.0 files. Each ends at once with exit 2 and one line naming
//! the file and the node, buffer or accessor at fault (`hostile/mod.rs` bounds time and
//! memory).

mod hostile;
use hostile::*;

/// The fixtures are sound: unchanged, they load (so each refusal below is its fault's).
#[test]
fn the_unbroken_fixtures_load() {
    let dir = folder(
        "fixtures",
        "file = \"t.gltf\"",
        gltf_files(gltf(ONE_NODE, "[0]"), Content::Bytes(tri_bin())),
    );
    let s = restir_scene::load_scene(&dir.join("scene.toml")).unwrap();
    assert_eq!(s.primitives.len(), 1);
    std::fs::write(dir.join("t.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let text = std::fs::read_to_string(dir.join("scene.toml")).unwrap();
    std::fs::write(dir.join("scene.toml"), text.replace("t.gltf", "t.obj")).unwrap();
    let s = restir_scene::load_scene(&dir.join("scene.toml")).unwrap();
    assert_eq!(s.primitives.len(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn gltf_node_cycles_are_refused_naming_the_node() {
    for (k, (nodes, names)) in [
        (
            r#"[{"children": [1]}, {"children": [0]}]"#,
            ["node 0", "cycle"],
        ),
        (
            r#"[{"children": [1], "mesh": 0}, {"children": [0]}]"#,
            ["node 0", "cycle"],
        ),
        (r#"[{"children": [0], "mesh": 0}]"#, ["node 0", "cycle"]),
        (
            r#"[{"mesh": 0}, {"children": [2]}, {"children": [1]}]"#,
            ["node 1", "cycle"],
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let roots = if k == 3 { "[0, 1]" } else { "[0]" };
        let files = gltf_files(gltf(nodes, roots), Content::Bytes(tri_bin()));
        let dir = folder(&format!("cycle{k}"), "file = \"t.gltf\"", files);
        refused(
            &format!("cycle {nodes}"),
            &dir,
            &[&names[..], &["t.gltf"]].concat(),
        );
    }
}

#[test]
fn gltf_instancing_past_the_triangle_cap_is_refused_before_allocating() {
    // 31 nodes, each listing the next twice: 2^30 placements of the last one's mesh.
    let mut nodes: Vec<String> = (0..30)
        .map(|i| format!("{{\"children\": [{}, {}]}}", i + 1, i + 1))
        .collect();
    nodes.push(r#"{"mesh": 0}"#.into());
    let json = gltf(&format!("[{}]", nodes.join(", ")), "[0]");
    let dir = folder(
        "dag",
        "file = \"t.gltf\"",
        gltf_files(json, Content::Bytes(tri_bin())),
    );
    refused("2^30 instances", &dir, &["t.gltf", "node 30", "16777216"]);
    // One mesh of 100,000 triangles (zero indices past the first, a sparse file) under
    // 3,000 nodes: 3e8 triangles, aborting at 4 GB when placed.
    let json = gltf(
        &format!(
            "[{}]",
            vec![ONE_NODE.trim_matches(['[', ']']); 3000].join(", ")
        ),
        &format!("{:?}", (0..3000).collect::<Vec<_>>()),
    )
    .replace(
        "\"count\": 3, \"type\": \"SCALAR\"",
        "\"count\": 300000, \"type\": \"SCALAR\"",
    )
    .replace(
        "\"byteOffset\": 36, \"byteLength\": 6",
        "\"byteOffset\": 36, \"byteLength\": 600000",
    )
    .replace("\"byteLength\": 44", "\"byteLength\": 600036");
    let bin = Content::Sparse(tri_bin(), 600036);
    let dir = folder("wide", "file = \"t.gltf\"", gltf_files(json, bin));
    refused(
        "100k triangles x 3000 nodes",
        &dir,
        &["t.gltf", "300000000 triangles", "16777216"],
    );
}

#[test]
fn buffers_past_the_asset_cap_are_refused_before_reading() {
    // A 2 GiB buffer file (sparse), its byteLength honest or not.
    for (k, declared) in [44u64, 2 << 30].into_iter().enumerate() {
        let json = gltf(ONE_NODE, "[0]")
            .replace("\"byteLength\": 44", &format!("\"byteLength\": {declared}"));
        let dir = folder(
            &format!("big{k}"),
            "file = \"t.gltf\"",
            gltf_files(json, Content::Sparse(tri_bin(), 2 << 30)),
        );
        refused(
            &format!("2 GiB buffer, byteLength {declared}"),
            &dir,
            &["t.gltf", "buffer 0", "536870912"],
        );
    }
}

#[test]
fn accessors_outside_their_views_and_float_indices_are_refused() {
    let json = gltf(ONE_NODE, "[0]");
    let idx = "\"componentType\": 5123, \"count\": 3, \"type\": \"SCALAR\"";
    let cases = [
        // Float indices: the gltf crate's reader hits `unreachable!` on them.
        (
            json.replace(
                idx,
                "\"componentType\": 5126, \"count\": 3, \"type\": \"SCALAR\"",
            )
            .replace(
                "\"byteOffset\": 36, \"byteLength\": 6",
                "\"byteOffset\": 32, \"byteLength\": 12",
            ),
            vec!["indices accessor 1", "componentType 5126 (FLOAT)", "5125"],
        ),
        // 30 indices in a view of 6 bytes (the reader gave none, and every vertex in order).
        (
            json.replace(
                idx,
                "\"componentType\": 5123, \"count\": 30, \"type\": \"SCALAR\"",
            ),
            vec!["indices accessor 1", "past buffer view 1"],
        ),
        // A view past its buffer's byteLength (though within the file).
        (
            json.replace("\"byteLength\": 44", "\"byteLength\": 40"),
            vec!["indices accessor 1", "past buffer 0"],
        ),
        // Positions of u16, read as f32.
        (
            json.replace(
                "\"componentType\": 5126, \"count\": 3, \"type\": \"VEC3\"",
                "\"componentType\": 5123, \"count\": 3, \"type\": \"VEC3\"",
            ),
            vec!["POSITION accessor 0", "componentType 5123"],
        ),
    ];
    for (k, (json, names)) in cases.into_iter().enumerate() {
        let dir = folder(
            &format!("accessor{k}"),
            "file = \"t.gltf\"",
            gltf_files(json, Content::Bytes(tri_bin())),
        );
        refused(
            &format!("accessor case {k}"),
            &dir,
            &[&names[..], &["t.gltf"]].concat(),
        );
    }
}

/// glTF 1.0, declared (`asset.version`), in 1.0's form (dictionaries by id) or as a
/// version-1 binary, in a scene file or by itself, is named as such (it was serde's
/// "invalid type: map, expected a sequence", or "could not completely read the object").
#[test]
fn gltf_1_files_are_refused_as_gltf_1() {
    let says = "glTF 1.0 is not supported (glTF 2.0 only)";
    let declared = gltf(ONE_NODE, "[0]").replace("\"2.0\"", "\"1.0\"");
    let dictionaries = r#"{"scene": "s", "scenes": {"s": {"nodes": ["n"]}},
  "nodes": {"n": {"meshes": ["m"]}}, "meshes": {"m": {"primitives": []}}}"#;
    let mut glb = b"glTF".to_vec();
    for word in [1u32, 40, 20, 0] {
        glb.extend(word.to_le_bytes());
    }
    glb.extend(b"{\"asset\": {}}      ");
    for (k, (name, bytes)) in [
        ("t.gltf", declared.into_bytes()),
        ("t.gltf", dictionaries.as_bytes().to_vec()),
        ("t.glb", glb),
    ]
    .into_iter()
    .enumerate()
    {
        let files = vec![
            (name, Content::Bytes(bytes)),
            ("tri.bin", Content::Bytes(tri_bin())),
        ];
        let dir = folder(&format!("v1-{k}"), &format!("file = \"{name}\""), files);
        let (file, out) = (dir.join(name), dir.join("out"));
        let direct = [
            "--scene",
            file.to_str().unwrap(),
            "--backend",
            "cpu",
            "--out",
            out.to_str().unwrap(),
        ];
        let line = refused_args(
            &format!("glTF 1.0 case {k} by itself"),
            &direct,
            &[name, says],
        );
        assert!(!line.contains("invalid type"), "{line}");
        refused(
            &format!("glTF 1.0 case {k}"),
            &dir,
            &[name, says, "meshes[0].file"],
        );
    }
}

/// A buffer's file that is not there is named as resolved (beside the glTF file,
/// percent-decoded, absolute), with its index and uri; it was the io error's
/// "No such file or directory (os error 2)".
#[test]
fn a_missing_buffer_file_is_named_with_its_buffer() {
    let json = gltf(ONE_NODE, "[0]").replace("tri.bin", "gone%20tri.bin");
    let files = vec![("t.gltf", Content::Bytes(json.into_bytes()))];
    let dir = folder("missing-buffer", "file = \"t.gltf\"", files);
    let resolved = format!("`{}`", dir.join("gone tri.bin").display());
    let names = [
        "t.gltf",
        "buffer 0",
        resolved.as_str(),
        "uri \"gone%20tri.bin\"",
        "does not exist",
    ];
    let line = refused("a missing buffer file", &dir, &names);
    assert!(!line.contains("os error"), "{line}");
}
