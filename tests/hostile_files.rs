//! Hostile files and counts through the binary: FIFOs and devices where a scene file,
//! an OBJ file or a glTF buffer belongs (they blocked forever or read until 4 GB), OBJ
//! faces of two vertices and lines (dropped silently), and `--frames` and `--runs` past
//! their bounds. Each ends at once with exit 2 and one line naming the file, line or flag
//! (`hostile/mod.rs` bounds time and memory).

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
    // An OBJ's mtllib is never opened (its materials are not read): the OBJ loads, and
    // the scene's next fault is the one named.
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
