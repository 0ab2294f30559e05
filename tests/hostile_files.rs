//! Hostile files and counts through the binary: FIFOs and devices where a scene file,
//! an OBJ file or a glTF buffer belongs (they blocked forever or read until 4 GB), OBJ
//! faces of two vertices and lines (dropped silently), `--frames` and `--runs` past
//! their bounds, a too bright emission (it blamed `emission_strength`), vectors (printed
//! as `F3([...])`) and a generator's --out that is a link to nothing (replaced by a
//! file). Each ends at once with exit 2 and one line naming the file, field, line or flag
//! and the value as written (`hostile/mod.rs` bounds time and memory).

mod hostile;
use hostile::*;

#[test]
fn fifos_and_devices_are_refused_not_read() {
    // The scene file itself a FIFO.
    let dir = folder("fifo-scene", "", vec![("fifo.toml", Content::Fifo)]);
    let (scene, out) = (dir.join("fifo.toml"), dir.join("out"));
    let args = [
        "--scene",
        scene.to_str().unwrap(),
        "--backend",
        "cpu",
        "--out",
        out.to_str().unwrap(),
    ];
    refused_args(
        "a FIFO scene file",
        &args,
        &["fifo.toml", "not a regular file (a FIFO)"],
    );
    std::fs::remove_dir_all(&dir).unwrap();
    let obj = folder(
        "fifo-obj",
        "file = \"t.obj\"",
        vec![("t.obj", Content::Fifo)],
    );
    refused(
        "a FIFO OBJ file",
        &obj,
        &["t.obj", "not a regular file (a FIFO)"],
    );
    let json = gltf(ONE_NODE, "[0]");
    let buf = folder(
        "fifo-buffer",
        "file = \"t.gltf\"",
        gltf_files(json.clone(), Content::Fifo),
    );
    refused(
        "a FIFO glTF buffer",
        &buf,
        &["t.gltf", "buffer 0", "tri.bin", "(a FIFO)"],
    );
    for uri in ["/dev/zero", "file:///dev/zero"] {
        let json = json.replace("tri.bin", uri);
        let files = gltf_files(json, Content::Bytes(tri_bin()));
        let dir = folder("zero-buffer", "file = \"t.gltf\"", files);
        refused(
            uri,
            &dir,
            &["t.gltf", "buffer 0", "/dev/zero", "(a character device)"],
        );
    }
    // An OBJ's mtllib that is no regular file is never opened (a warning, its materials
    // left out): the OBJ loads, and the scene's next fault is the one named.
    let obj = b"mtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec();
    let dir = folder(
        "zero-mtl",
        "file = \"t.obj\"",
        vec![("t.obj", Content::Bytes(obj))],
    );
    let text = std::fs::read_to_string(dir.join("scene.toml")).unwrap();
    std::fs::write(
        dir.join("scene.toml"),
        format!("light_scale = -1.0\n{text}"),
    )
    .unwrap();
    refused("mtllib /dev/zero", &dir, &["light_scale"]);
}

#[test]
fn obj_faces_of_two_vertices_and_lines_are_refused_naming_the_line() {
    for (k, (extra, names)) in [
        ("f 1 2\n", ["line 5", "a face of 2 vertices"]),
        ("l 1 2\n", ["line 5", "lines, which are not rendered"]),
        ("p 1\n", ["line 5", "points, which are not rendered"]),
    ]
    .into_iter()
    .enumerate()
    {
        let obj = format!("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n{extra}");
        let dir = folder(
            &format!("obj{k}"),
            "file = \"t.obj\"",
            vec![("t.obj", Content::Bytes(obj.into_bytes()))],
        );
        refused(extra.trim(), &dir, &[&names[..], &["t.obj"]].concat());
    }
}

#[test]
fn frame_and_run_counts_have_upper_bounds() {
    let dir = folder(
        "counts",
        "positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]\ntriangles = [[0, 1, 2]]",
        vec![],
    );
    let (scene, out) = (dir.join("scene.toml"), dir.join("out"));
    let (s, o) = (scene.to_str().unwrap(), out.to_str().unwrap());
    let base = ["--scene", s, "--backend", "cpu", "--out", o];
    for (sub, flag, value, most) in [
        (None, "--frames", "4294967295", "1000000"),
        (None, "--frames", "1000001", "1000000"),
        (Some("verify"), "--runs", "4294967295", "100000"),
        (Some("verify"), "--runs", "100001", "100000"),
        (Some("verify"), "--frames", "4294967295", "1000000"),
        (Some("sweep"), "--frames", "4294967295", "1000000"),
    ] {
        let mut args: Vec<&str> = sub.into_iter().collect();
        args.extend(base);
        args.extend([flag, value]);
        refused_args(&format!("{sub:?} {flag} {value}"), &args, &[flag, most]);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The folder's scene with `edit` applied (a replacement of its text) and `extra` added.
fn edited(name: &str, edit: (&str, &str), extra: &str) -> std::path::PathBuf {
    let mesh =
        "positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]\ntriangles = [[0, 1, 2]]";
    let dir = folder(name, mesh, vec![]);
    let text = std::fs::read_to_string(dir.join("scene.toml")).unwrap();
    assert!(text.contains(edit.0), "{name}: no `{}` to edit", edit.0);
    let text = text.replace(edit.0, edit.1) + extra;
    std::fs::write(dir.join("scene.toml"), text).unwrap();
    dir
}

/// A too bright emitter names the field that holds the bad value: the colour's channel
/// where the colour is the larger (it named `emission_strength`, which the file may not
/// even give), the strength where it is.
#[test]
fn a_too_bright_emission_names_the_field_that_holds_it() {
    let albedo = "albedo = [0.5, 0.5, 0.5]\n";
    for (k, (material, names)) in [
        (
            "emission = [1e30, 1, 1]",
            ["materials.m.emission[0]", "= 1e30"],
        ),
        (
            "emission = [1, 1e30, 1]\nemission_strength = 2.0",
            ["materials.m.emission[1]", "= 1e30"],
        ),
        (
            "emission = [0.5, 0.5, 0.5]\nemission_strength = 1e30",
            ["materials.m.emission_strength", "= 1e30"],
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let dir = edited(
            &format!("bright{k}"),
            (albedo, &format!("{albedo}{material}\n")),
            "",
        );
        let line = refused(
            material,
            &dir,
            &[&names[..], &["scene.toml", "too bright"]].concat(),
        );
        if k < 2 {
            assert!(!line.contains("emission_strength"), "{line}");
        }
    }
}

/// A vector in a message is printed as the file writes it, never as the `F3([...])` of
/// the type that holds it.
#[test]
fn vectors_in_messages_are_printed_as_written() {
    let quad = "[[quads]]\norigin = [0.0, 0.0, 0.0]\nedge_u = [1.0, 0.0, 0.0]\nedge_v = [2.0, 0.0, 0.0]\nmaterial = \"m\"\n";
    for (k, (edit, extra, names)) in [
        (
            ("look_at = [0.0, 0.0, 0.0]", "look_at = [0.0, 0.0, 10.0]"),
            "",
            ["camera.look_at", "= [0.0, 0.0, 10.0]:"],
        ),
        (
            ("up = [0.0, 1.0, 0.0]", "up = [0.0, 0.0, 1.0]"),
            "",
            ["camera.up", "= [0.0, 0.0, 1.0]:"],
        ),
        (("", ""), quad, ["quads[0].edge_v", "= [2.0, 0.0, 0.0]:"]),
    ]
    .into_iter()
    .enumerate()
    {
        let dir = edited(&format!("vector{k}"), edit, extra);
        let line = refused(names[0], &dir, &[&names[..], &["scene.toml"]].concat());
        assert!(!line.contains("F3("), "{line}");
    }
}

/// A generator's --out that is a link to nothing is refused, naming the link and its
/// target (it was replaced by a file, exit 0); a link to a file is written through and
/// stays a link.
#[test]
fn generators_refuse_a_dangling_link_and_write_through_a_live_one() {
    let dir = folder("gen-links", "", vec![]);
    let (link, target) = (dir.join("scene.toml.link"), dir.join("gone/x.toml"));
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let l = link.to_str().unwrap();
    let gens: [&[&str]; 4] = [
        &["gen-many-lights", "--count", "4"],
        &["gen-many-emitters", "--count", "4"],
        &["gen-many-objects", "--still"],
        &["gen-mesh", "--triangles", "8"],
    ];
    for g in gens {
        let args = [g, &["--out", l]].concat();
        let names = ["--out", l, target.to_str().unwrap(), "does not exist"];
        refused_args(&format!("{} --out a dangling link", g[0]), &args, &names);
        let meta = std::fs::symlink_metadata(&link).unwrap();
        assert!(
            meta.file_type().is_symlink(),
            "{}: the link was replaced",
            g[0]
        );
        assert!(!target.exists());
    }
    let (live, real) = (dir.join("live.toml"), dir.join("real.toml"));
    std::fs::write(&real, "old").unwrap();
    std::os::unix::fs::symlink("real.toml", &live).unwrap();
    let log = dir.join("gen.err");
    let args = [
        "gen-mesh",
        "--triangles",
        "8",
        "--out",
        live.to_str().unwrap(),
    ];
    let (code, err, _) = run("gen-mesh --out a live link", &args, &log);
    assert_eq!(code, Some(0), "{err}");
    assert!(std::fs::symlink_metadata(&live)
        .unwrap()
        .file_type()
        .is_symlink());
    assert!(std::fs::read_to_string(&real)
        .unwrap()
        .contains("[[meshes]]"));
    std::fs::remove_dir_all(&dir).unwrap();
}
