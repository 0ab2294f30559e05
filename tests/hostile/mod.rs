//! Helpers of the hostile-input tests (`tests/hostile_gltf.rs`, `tests/hostile_files.rs`):
//! files generated into a fresh folder beside a scene file (FIFOs and sparse files
//! among them), and the binary run on them under a time and memory bound: a run still
//! going after 10 s is killed and fails its test, and runs are held to 4 GiB of address
//! space, so that a read without end or an unbounded instancing fails there, not on the
//! machine. A refusal is exit 2, within 3 s (they take milliseconds), with one line under
//! 300 characters naming what is at fault, and no panic.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A run still going after this is killed and fails its test.
pub const KILL_AFTER: Duration = Duration::from_secs(10);
/// A refusal must come sooner than this (a generous bound: they take milliseconds).
pub const PROMPT: Duration = Duration::from_secs(3);

/// A file a case puts beside its scene.
pub enum Content {
    Bytes(Vec<u8>),
    /// A named pipe: opening it to read blocks until something writes.
    Fifo,
    /// These bytes, then zeros to this length, as a sparse file (no disk used).
    Sparse(Vec<u8>, u64),
}

/// A fresh folder holding `files` and `scene.toml`, whose one mesh is `mesh`.
pub fn folder(name: &str, mesh: &str, files: Vec<(&str, Content)>) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("restir-hostile-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    for (file, content) in files {
        let path = dir.join(file);
        match content {
            Content::Bytes(b) => std::fs::write(&path, b).unwrap(),
            Content::Fifo => {
                let c = std::ffi::CString::new(path.to_str().unwrap()).unwrap();
                assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0, "mkfifo");
            }
            Content::Sparse(b, len) => {
                std::fs::write(&path, b).unwrap();
                std::fs::OpenOptions::new()
                    .write(true)
                    .open(&path)
                    .unwrap()
                    .set_len(len)
                    .unwrap();
            }
        }
    }
    let text = format!(
        "[film]\nwidth = 8\nheight = 8\nexposure = 1.0\n[camera]\nprojection = \"orthographic\"\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nview_width = 4.0\n[materials.m]\nalbedo = [0.5, 0.5, 0.5]\n[[meshes]]\nmaterial = \"m\"\n{mesh}\n"
    );
    std::fs::write(dir.join("scene.toml"), text).unwrap();
    dir
}

/// The binary run on `args` (4 GiB of address space at most, killed after
/// `KILL_AFTER`): exit code, standard error and time taken.
pub fn run(what: &str, args: &[&str], stderr: &Path) -> (Option<i32>, String, Duration) {
    use std::os::unix::process::CommandExt;
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_restir"));
    cmd.args(args)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(stderr).unwrap());
    // SAFETY: setrlimit only, between fork and exec.
    unsafe {
        cmd.pre_exec(|| {
            let cap = libc::rlimit {
                rlim_cur: 4 << 30,
                rlim_max: 4 << 30,
            };
            libc::setrlimit(libc::RLIMIT_AS, &cap);
            Ok(())
        });
    }
    let start = Instant::now();
    let mut child = cmd.spawn().expect("the binary runs");
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > KILL_AFTER {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "{what}: still running after {KILL_AFTER:?} (killed): {}",
                std::fs::read_to_string(stderr).unwrap_or_default()
            );
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let err = std::fs::read_to_string(stderr).unwrap_or_default();
    (status.code(), err, start.elapsed())
}

/// Exit 2, promptly, with one line under 300 characters holding every one of `names`:
/// that line.
pub fn refused_args(what: &str, args: &[&str], names: &[&str]) -> String {
    let log = std::env::temp_dir().join(format!(
        "restir-hostile-{}-{}.err",
        std::process::id(),
        what.replace(|c: char| !c.is_alphanumeric(), "_")
    ));
    let (code, err, took) = run(what, args, &log);
    let _ = std::fs::remove_file(&log);
    let line = one_line_refusal(what, code, &err, names);
    assert!(took < PROMPT, "{what}: took {took:?}");
    println!("{what} ({took:.0?}): {line}");
    line
}

/// Exit 2, no panic, and one line under 300 characters holding every one of `names`:
/// that line.
pub fn one_line_refusal(what: &str, code: Option<i32>, err: &str, names: &[&str]) -> String {
    assert_eq!(code, Some(2), "{what}: exit {code:?}: {err}");
    assert!(!err.contains("panicked"), "{what}: {err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{what}: not one line: {err}");
    assert!(
        lines[0].len() < 300,
        "{what}: {} characters",
        lines[0].len()
    );
    for name in names {
        assert!(lines[0].contains(name), "{what}: `{name}` not named: {err}");
    }
    lines[0].to_string()
}

/// `refused_args` for a render of the scene in `dir` (removed after): the line.
pub fn refused(what: &str, dir: &Path, names: &[&str]) -> String {
    let scene = dir.join("scene.toml");
    let out = dir.join("out");
    let args = [
        "--scene",
        scene.to_str().unwrap(),
        "--backend",
        "cpu",
        "--frames",
        "1",
        "--out",
        out.to_str().unwrap(),
    ];
    let line = refused_args(what, &args, names);
    std::fs::remove_dir_all(dir).unwrap();
    line
}

/// A glTF file of one triangle (POSITION accessor 0, u16 indices accessor 1, both in
/// the 44-byte `tri.bin`) as mesh 0, under the nodes `nodes` with the scene's roots
/// `roots`.
pub fn gltf(nodes: &str, roots: &str) -> String {
    format!(
        r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": {roots}}}], "nodes": {nodes},
  "meshes": [{{"name": "tri", "primitives": [{{"attributes": {{"POSITION": 0}}, "indices": 1}}]}}],
  "buffers": [{{"uri": "tri.bin", "byteLength": 44}}],
  "bufferViews": [{{"buffer": 0, "byteOffset": 0, "byteLength": 36}}, {{"buffer": 0, "byteOffset": 36, "byteLength": 6}}],
  "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "max": [1.0, 1.0, 0.0], "min": [0.0, 0.0, 0.0]}},
    {{"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}}]}}"#
    )
}

/// The one triangle's buffer: three positions, three u16 indices, two bytes of padding.
pub fn tri_bin() -> Vec<u8> {
    let mut bin: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0]
        .iter()
        .flat_map(|f| f.to_le_bytes())
        .collect();
    bin.extend([0u16, 1, 2, 0].iter().flat_map(|i| i.to_le_bytes()));
    bin
}

/// The glTF text `json` beside `tri.bin` holding `bin`.
pub fn gltf_files(json: String, bin: Content) -> Vec<(&'static str, Content)> {
    vec![
        ("t.gltf", Content::Bytes(json.into_bytes())),
        ("tri.bin", bin),
    ]
}

pub const ONE_NODE: &str = r#"[{"mesh": 0}]"#;
