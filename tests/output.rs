//! `--out` is replaced whole (src/output.rs): a run killed at any instant, SIGKILL or
//! SIGTERM, leaves the folder holding every file of the last finished run or every file
//! of the new one, and no staging folder outlives the next run (a run stopped by SIGTERM
//! removes its own).

mod common;
use common::repo;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Instant;

/// A render of the far-object case on the CPU twin into `out` (`reference`: with the
/// reference, which writes other files).
fn render(out: &Path, reference: bool) -> Child {
    let mut c = Command::new(env!("CARGO_BIN_EXE_restir"));
    c.args(["--backend", "cpu", "--frames", "3", "--unbiased", "--scene"])
        .arg(repo().join("scenes/hard/far_object.toml"))
        .arg("--out")
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    if reference {
        c.args(["--reference", "--frames-exr"]);
    }
    c.spawn().unwrap()
}

/// The folder's entries, each with its bytes (a folder's as its listing), sorted; files
/// whose contents differ from run to run (the report's timings) by name alone.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let e = e.unwrap();
            let name = e.file_name().to_string_lossy().into_owned();
            let bytes = if e.path().is_dir() {
                let mut inner: Vec<String> = std::fs::read_dir(e.path())
                    .unwrap()
                    .map(|f| f.unwrap().file_name().to_string_lossy().into_owned())
                    .collect();
                inner.sort();
                inner.join("\n").into_bytes()
            } else if name.ends_with(".exr") {
                std::fs::read(e.path()).unwrap()
            } else {
                Vec::new()
            };
            (name, bytes)
        })
        .collect();
    v.sort();
    v
}

/// A new render into `out` killed after `delay` (SIGTERM if `term`, else SIGKILL): what it
/// left in `out`.
fn kill_after(
    out: &Path,
    root: &Path,
    delay: std::time::Duration,
    term: bool,
) -> Vec<(String, Vec<u8>)> {
    let mut c = render(out, false);
    std::thread::sleep(delay);
    if term {
        unsafe { libc::kill(c.id() as i32, libc::SIGTERM) };
    } else {
        let _ = c.kill();
    }
    let status = c.wait().unwrap();
    // Its own: a SIGTERM before the run reached its staging step (a loaded machine starts
    // processes slowly) leaves what an earlier SIGKILL left, for the next run to remove.
    let own = format!(".out.restir-{}", c.id());
    if term && !status.success() {
        assert!(
            !staging_beside(root).contains(&own),
            "SIGTERM left its own {own} (beside it: {:?})",
            staging_beside(root)
        );
    }
    snapshot(out)
}

fn staging_beside(root: &Path) -> Vec<String> {
    std::fs::read_dir(root)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "out")
        .collect()
}

#[test]
fn a_run_killed_at_any_instant_leaves_the_old_files_or_the_new() {
    let root = std::env::temp_dir().join(format!("restir-kill-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    std::fs::create_dir_all(&root).unwrap();
    let out = root.join("out");
    // The new run's files, from a run that finished, and how long it takes.
    let start = Instant::now();
    assert!(render(&out, false).wait().unwrap().success());
    let took = start.elapsed();
    let new = snapshot(&out);
    assert!(render(&out, true).wait().unwrap().success());
    let old = snapshot(&out);
    assert!(old.len() > new.len() && old.iter().any(|(n, _)| n == "reference.exr"));
    let (mut saw_old, mut saw_new) = (0, 0);
    let tries = 24;
    // Spread over the run and a little past its usual length; where the machine is slower
    // now than for the run timed (a loaded machine), later, until a run finishes first.
    let delays = (0..tries)
        .map(|k| took.mul_f64(1.3 * k as f64 / tries as f64))
        .chain((1..=8).map(|j| took.mul_f64(1.3 * 1.5f64.powi(j))));
    for (k, delay) in delays.enumerate() {
        if k >= tries && saw_new > 0 {
            break;
        }
        match kill_after(&out, &root, delay, k % 3 == 2) {
            s if s == old => saw_old += 1,
            s if s == new => {
                saw_new += 1;
                // Back to the old files for the next try.
                assert!(render(&out, true).wait().unwrap().success());
                assert_eq!(snapshot(&out), old);
            }
            s => panic!("killed after {delay:?} (a run took {took:?}): a mix {s:?}"),
        }
    }
    // A run after them all removes what the SIGKILLed runs left.
    assert!(render(&out, false).wait().unwrap().success());
    assert!(
        staging_beside(&root).is_empty(),
        "left beside --out: {:?}",
        staging_beside(&root)
    );
    eprintln!("{saw_old} kills left the old files, {saw_new} the new");
    assert!(
        saw_old > 0 && saw_new > 0,
        "the kills missed a side: {saw_old} old, {saw_new} new"
    );
    std::fs::remove_dir_all(&root).unwrap();
}
