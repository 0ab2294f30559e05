//! Hostile input, generated: hundreds of broken scene files and bad flag combinations
//! through the binary. Each must exit 2 with one line under 300 characters that names the
//! field or flag, never panic, and leave the output folder as it was.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

const ARRAYS: [&str; 12] = [
    "[1.0, 2.0, 3.0, 4.0, 5.0]",
    "[[1.0, 2.0, 3.0]]",
    "1.0",
    "[true, 1.0, 2.0]",
    "[1.0, 2.0]",
    "[1.0, 2.0, 3.0, 4.0]",
    "[1.0, 2.0, \"junk\"]",
    "[]",
    "\"here\"",
    "[nan, 1.0, 2.0]",
    "[1e300, 0.0, 0.0]",
    "{ x = 1 }",
];
const POSITIVE: [&str; 10] = [
    "0", "-1.0", "nan", "inf", "-inf", "1e300", "1e39", "\"one\"", "\"\"", "[1.0]",
];

/// (a line of TINY, the name the message must contain, values that are all invalid there).
fn mutations() -> Vec<(&'static str, &'static str, Vec<String>)> {
    let v = |xs: &[&str]| xs.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let arrays = v(&ARRAYS);
    let positive = v(&POSITIVE);
    let albedo = [v(&["[1.5, 0.5, 0.5]", "[-0.1, 0.5, 0.5]"]), arrays.clone()].concat();
    vec![
        (
            "width = 16",
            "width",
            v(&["0", "-5", "16385", "1.5", "\"16\"", "99999999999999999999"]),
        ),
        (
            "height = 16",
            "height",
            v(&["0", "-5", "16385", "2.5", "true"]),
        ),
        ("exposure = 1.0", "exposure", positive.clone()),
        (
            "projection = \"orthographic\"",
            "projection",
            v(&["\"fisheye\"", "3", "[]"]),
        ),
        ("position = [0.0, 0.0, 10.0]", "position", arrays.clone()),
        (
            "look_at = [0.0, 0.0, 0.0]",
            "look_at",
            [v(&["[0.0, 0.0, 10.0]"]), arrays.clone()].concat(),
        ),
        (
            "up = [0.0, 1.0, 0.0]",
            "up",
            [v(&["[0.0, 0.0, 0.0]"]), arrays.clone()].concat(),
        ),
        ("view_width = 8.0", "view_width", positive.clone()),
        ("albedo = [0.5, 0.5, 0.5]", "albedo", albedo.clone()),
        ("albedo = [0.8, 0.6, 0.4]", "albedo", albedo),
        (
            "edge_v = [0.0, 8.0, 0.0]",
            "edge_v",
            [v(&["[0.0, 0.0, 0.0]", "[8.0, 0.0, 0.0]"]), arrays.clone()].concat(),
        ),
        (
            "material = \"floor\"",
            "material",
            v(&["\"grey2\"", "1.5", "{}"]),
        ),
        ("center = [0.0, 0.0, 0.0]", "center", arrays.clone()),
        ("radius = 1.0", "radius", positive.clone()),
        (
            "material = \"grey\"",
            "material",
            v(&["\"nosuch\"", "3", "[\"grey\"]"]),
        ),
        ("origin = [-4.0, -4.0, -1.0]", "origin", arrays.clone()),
        (
            "edge_u = [8.0, 0.0, 0.0]",
            "edge_u",
            [v(&["[0.0, 0.0, 0.0]", "[0.0, 8.0, 0.0]"]), arrays.clone()].concat(),
        ),
        ("position = [0.0, 0.0, 5.0]", "position", arrays.clone()),
        (
            "color = [1.0, 1.0, 1.0]",
            "color",
            [v(&["[-1.0, 1.0, 1.0]"]), arrays.clone()].concat(),
        ),
        (
            "intensity = 10.0",
            "intensity",
            v(&["-1.0", "nan", "inf", "1e300", "\"bright\""]),
        ),
    ]
}

/// Whole-file breakage: (text, name the message must contain).
fn structural() -> Vec<(String, String)> {
    let mut v = vec![
        (
            TINY.replace("exposure = 1.0", "exposure = 1.0\nshutter = 2"),
            "shutter".to_string(),
        ),
        (
            TINY.replace("exposure = 1.0", "exposure = 1.0\nexposure = 2.0"),
            "exposure".into(),
        ),
        (
            TINY.replace("[0.0, 0.0, 10.0]", "[0.0, 0.0, 10.0"),
            "line".into(),
        ),
        (TINY[..TINY.len() / 2].to_string(), "line".into()),
        (String::new(), "film".into()),
        (
            "\u{0}\u{1}garbage\u{ff}".to_string(),
            "NUL byte at byte 0".into(),
        ),
        ("\u{1}garbage\u{ff}".to_string(), "line".into()),
        (
            TINY.replace(
                "material = \"grey\"",
                &format!("material = \"{}\"", "g".repeat(1 << 20)),
            ),
            "material".into(),
        ),
        (
            TINY.replace("[materials.grey]", "[materials.grey]\nshine = 3"),
            "shine".into(),
        ),
    ];
    let mesh = |tri: &str| {
        format!("{TINY}\n[[meshes]]\npositions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]\ntriangles = [{tri}]\nmaterial = \"grey\"\n")
    };
    v.push((mesh("[0, 1, 2, 999]"), "triangles".into()));
    v.push((mesh("[0, 1, 3]"), "triangles".into()));
    v.push((mesh("[0, 1]"), "triangles".into()));
    v.push((mesh("[0, 1, -1]"), "triangles".into()));
    let coincident: String = (0..40)
        .map(|_| "[[spheres]]\ncenter = [2.0, 2.0, 0.0]\nradius = 0.5\nmaterial = \"grey\"\n")
        .collect();
    v.push((format!("{TINY}\n{coincident}"), "spheres".into()));
    v.extend(common::broken_animation::cases());
    v
}

fn run(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_restir"))
        .args(args)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .expect("the binary runs")
}

/// Exit 2, one line under 300 characters containing `name`, no panic, `out` untouched.
fn refused(what: &str, o: &std::process::Output, name: &str, out: &Path) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{what}: exit {:?}: {err}",
        o.status.code()
    );
    assert!(!err.contains("panicked"), "{what}: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{what}: not one line: {err}");
    assert!(
        lines[0].len() < 300,
        "{what}: {} characters: {}",
        lines[0].len(),
        lines[0]
    );
    assert!(
        lines[0].contains(name),
        "{what}: `{name}` not named: {}",
        lines[0]
    );
    let left: Vec<String> = std::fs::read_dir(out)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(left, ["keep.txt"], "{what}: the output folder changed");
    assert_eq!(
        std::fs::read_to_string(out.join("keep.txt")).unwrap(),
        "earlier output"
    );
    let staging = std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .file_name()
                .to_string_lossy()
                .contains(".restir-")
        })
        .count();
    assert_eq!(staging, 0, "{what}: a staging folder was left behind");
}

fn folder(name: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("restir-fuzz-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "earlier output").unwrap();
    (dir, out)
}

#[test]
fn hundreds_of_broken_scene_files_are_refused_cleanly() {
    let (dir, out) = folder("scenes");
    let mut cases: Vec<(String, String, String)> = Vec::new();
    for (line, name, values) in mutations() {
        assert!(TINY.contains(line), "TINY has no line `{line}`");
        let key = line.split(" = ").next().unwrap();
        for value in values {
            let text = TINY.replacen(line, &format!("{key} = {value}"), 1);
            cases.push((format!("{line} -> {value}"), text, name.to_string()));
        }
    }
    for (k, (text, name)) in structural().into_iter().enumerate() {
        cases.push((format!("structural case {k}"), text, name));
    }
    assert!(cases.len() > 200, "only {} cases", cases.len());
    for (k, (what, text, name)) in cases.iter().enumerate() {
        let scene = dir.join(format!("case{k}.toml"));
        std::fs::write(&scene, text).unwrap();
        let o = run(&[
            "--scene",
            scene.to_str().unwrap(),
            "--backend",
            "cpu",
            "--frames",
            "1",
            "--out",
            out.to_str().unwrap(),
        ]);
        refused(what, &o, name, &out);
    }
}

#[test]
fn bad_flag_combinations_are_refused_cleanly() {
    let (dir, out) = folder("flags");
    let scene = dir.join("tiny.toml");
    std::fs::write(&scene, TINY).unwrap();
    let file = dir.join("a_file");
    std::fs::write(&file, "x").unwrap();
    let s = scene.to_str().unwrap().to_string();
    let o = out.to_str().unwrap().to_string();
    let cases: Vec<(Vec<String>, &str)> = [
        (vec!["--size", "0x4"], "--size"),
        (vec!["--size", "4"], "--size"),
        (vec!["--size", "99999x4"], "--size"),
        (vec!["--frames", "0"], "--frames"),
        (vec!["--candidates", "0"], "--candidates"),
        (vec!["--candidates", "16777217"], "--candidates"),
        (vec!["--candidates=-3"], "--candidates"),
        (vec!["--spatial-neighbors", "33"], "--spatial-neighbors"),
        (vec!["--spatial-radius", "0.5"], "--spatial-radius"),
        (vec!["--spatial-radius", "nan"], "--spatial-radius"),
        (vec!["--temporal-cap", "0"], "--temporal-cap"),
        (vec!["--temporal-cap", "inf"], "--temporal-cap"),
        (
            vec!["--spatial", "--spatial-iterations", "17"],
            "--spatial-iterations",
        ),
        (vec!["--max-memory", "0"], "--max-memory"),
        (vec!["--max-memory", "1K"], "--max-memory"),
        (vec!["--mis", "fancy"], "--mis"),
        (vec!["--light-sampler", "magic"], "--light-sampler"),
        (vec!["--backend", "tpu"], "--backend"),
        (vec!["--biased", "--unbiased"], "--unbiased"),
        (vec!["--no-such-flag"], "--no-such-flag"),
    ]
    .into_iter()
    .map(|(a, n)| (a.into_iter().map(String::from).collect(), n))
    .collect();
    for (args, name) in &cases {
        let mut all = vec![
            "--scene".to_string(),
            s.clone(),
            "--out".into(),
            o.clone(),
            "--backend".into(),
            "cpu".into(),
        ];
        if args[0] == "--backend" {
            all.truncate(4);
        }
        all.extend(args.iter().cloned());
        let refs: Vec<&str> = all.iter().map(String::as_str).collect();
        refused(&format!("{args:?}"), &run(&refs), name, &out);
    }
    // Outputs that cannot be folders, and scene paths that are no scene file.
    for (args, name) in [
        (vec!["--out", file.to_str().unwrap()], "--out"),
        (vec!["--out", "/proc/restir/out"], "--out"),
        (vec!["--scene", "/nonexistent/scene.toml"], "scene.toml"),
        (vec!["--scene", dir.to_str().unwrap()], "cannot read"),
    ] {
        let mut all = vec!["--backend", "cpu", "--frames", "1"];
        if args[0] == "--scene" {
            all.extend(["--out", o.as_str()]);
        } else {
            all.extend(["--scene", s.as_str()]);
        }
        all.extend(args.iter().copied());
        refused(&format!("{args:?}"), &run(&all), name, &out);
    }
}

#[test]
fn devices_are_neither_read_without_end_nor_replaced() {
    let (_dir, out) = folder("devices");
    let o = out.to_str().unwrap();
    // /dev/zero has no end: only a regular file is read (a FIFO would block the read).
    let r = run(&["--scene", "/dev/zero", "--backend", "cpu", "--out", o]);
    refused("--scene /dev/zero", &r, "not a regular file", &out);
    // A device as the output file is refused, and stays a device.
    use std::os::unix::fs::FileTypeExt;
    let r = run(&["gen-many-lights", "--count", "4", "--out", "/dev/full"]);
    refused("gen-many-lights --out /dev/full", &r, "--out", &out);
    assert!(std::fs::metadata("/dev/full")
        .unwrap()
        .file_type()
        .is_char_device());
    // A full standard output is an error, not a silent success. (A closed one cannot be
    // told from /dev/null: Rust reopens closed standard streams on /dev/null before main.)
    let sh = Command::new("sh")
        .args([
            "-c",
            &format!(
                "{} gen-many-lights --count 4 > /dev/full",
                env!("CARGO_BIN_EXE_restir")
            ),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&sh.stderr);
    assert_eq!(sh.status.code(), Some(1), "{err}");
    assert!(
        err.contains("standard output") && err.lines().count() == 1,
        "{err}"
    );
}
