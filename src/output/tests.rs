use super::*;

/// A fresh folder under the system's temporary one.
fn scratch(what: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("restir-output-{what}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// One run writing `files` (name, contents; a name with '/' goes in a subfolder).
fn run(out: &Path, files: &[(&str, &str)]) {
    let s = Staged::begin(out).unwrap();
    for (name, text) in files {
        let p = s.path(name);
        std::fs::create_dir_all(p.parent().unwrap()).unwrap();
        std::fs::write(p, text).unwrap();
    }
    s.commit().unwrap();
}

fn listing(dir: &Path) -> Vec<String> {
    entries(dir).unwrap()
}

#[test]
fn a_run_replaces_the_last_runs_files_whole_and_keeps_the_users() {
    let root = scratch("replace");
    let out = root.join("out");
    run(
        &out,
        &[
            ("final.png", "1"),
            ("reference.exr", "1"),
            ("frames/0.png", "1"),
        ],
    );
    assert_eq!(
        listing(&out),
        [MANIFEST, "final.png", "frames", "reference.exr"]
    );
    // The second run writes no reference and no frames: none of the first's stay.
    run(&out, &[("final.png", "2"), ("report.json", "2")]);
    assert_eq!(listing(&out), [MANIFEST, "final.png", "report.json"]);
    assert_eq!(std::fs::read_to_string(out.join("final.png")).unwrap(), "2");
    // A file of the user's is kept; the last run's files that this one did not write go.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    run(&out, &[("final.png", "3"), ("frames/0.png", "3")]);
    assert_eq!(
        listing(&out),
        [MANIFEST, "final.png", "frames", "notes.txt"]
    );
    assert_eq!(
        std::fs::read_to_string(out.join("frames/0.png")).unwrap(),
        "3"
    );
    assert_eq!(listing(&root), ["out"], "nothing beside --out");
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn a_failed_run_leaves_the_folder_as_it_was_and_nothing_beside_it() {
    let root = scratch("failed");
    let out = root.join("out");
    run(&out, &[("final.png", "1")]);
    {
        let s = Staged::begin(&out).unwrap();
        std::fs::write(s.path("final.png"), "2").unwrap();
        // Dropped without commit: the command failed.
    }
    assert_eq!(std::fs::read_to_string(out.join("final.png")).unwrap(), "1");
    assert_eq!(listing(&root), ["out"]);
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn a_killed_runs_staging_folder_is_removed_by_the_next_run() {
    let root = scratch("stale");
    let out = root.join("out");
    // PIDs are below 2^22 on Linux: this process cannot be running.
    let stale = root.join(".out.restir-4294967");
    std::fs::create_dir_all(stale.join("frames")).unwrap();
    // A live process's (this one's parent) is left alone.
    let live = root.join(format!(
        ".out.restir-{}",
        std::os::unix::process::parent_id()
    ));
    std::fs::create_dir(&live).unwrap();
    run(&out, &[("final.png", "1")]);
    assert!(!stale.exists() && live.exists());
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn one_at_a_time_replaces_folders_whole_and_removes_only_listed_names() {
    let root = scratch("merge");
    let (staging, target) = (root.join("staging"), root.join("target"));
    for d in [&staging, &target] {
        std::fs::create_dir_all(d.join("frames")).unwrap();
    }
    std::fs::write(target.join("frames/old.png"), "").unwrap();
    std::fs::write(target.join("reference.exr"), "").unwrap();
    std::fs::write(target.join("mine.txt"), "").unwrap();
    // A manifest naming a path outside the folder is not followed.
    std::fs::write(target.join(MANIFEST), "frames\nreference.exr\n../staging\n").unwrap();
    std::fs::write(staging.join("frames/new.png"), "").unwrap();
    std::fs::write(staging.join(MANIFEST), "frames\n").unwrap();
    merge(&staging, &target, &["frames".to_string()]).unwrap();
    assert_eq!(listing(&target), [MANIFEST, "frames", "mine.txt"]);
    assert_eq!(listing(&target.join("frames")), ["new.png"]);
    std::fs::remove_dir_all(&root).unwrap();
}

#[test]
fn a_path_that_cannot_be_a_folder_is_refused_before_any_work() {
    let root = scratch("refused");
    let file = root.join("file");
    std::fs::write(&file, "").unwrap();
    let e = Staged::begin(&file).err().unwrap().to_string();
    assert!(e.contains("exists and is not a folder"), "{e}");
    let e = Staged::begin(Path::new("/proc")).err().unwrap().to_string();
    assert!(e.contains("cannot write in /proc"), "{e}");
    assert!(!Path::new("/.proc.restir-0").exists());
    std::fs::remove_dir_all(&root).unwrap();
}
