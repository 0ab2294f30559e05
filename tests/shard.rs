//! `--shard K/N` and `restir merge`: the shards of a verify or sweep, merged in any order,
//! give exactly what one run writes (every file of verify, bit for bit; sweep's rows but
//! their times), and folders that are not one command's N shards are refused.

mod common;
use common::{restir, tmp};
use std::path::Path;

fn ok(args: &[&str]) -> String {
    let o = restir(args);
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    assert!(o.status.success(), "{args:?}: {out}{err}");
    out.into_owned()
}

/// A refusal: exit 2 with one error line holding `says`.
fn refused(args: &[&str], says: &str) {
    let o = restir(args);
    let err = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert!(
        lines.len() == 1 && lines[0].contains(says),
        "{args:?}: {err}"
    );
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Every file `one` holds, `merged` holds with the same bytes.
fn same_files(one: &Path, merged: &Path) {
    let mut n = 0;
    for e in std::fs::read_dir(one).unwrap() {
        let name = e.unwrap().file_name();
        let (a, b) = (one.join(&name), merged.join(&name));
        assert!(
            std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap(),
            "{name:?} differs"
        );
        n += 1;
    }
    assert!(n >= 4, "verify wrote {n} files");
}

fn verify_args<'a>(scene: &'a str, size: &'a str, runs: &'a str, out: &'a str) -> Vec<&'a str> {
    // --max-runs = --runs: one process would add runs to a failing check, shards cannot.
    let mut a = vec!["verify", "--scene", scene, "--size", size, "--runs", runs];
    a.extend(["--max-runs", runs]);
    a.extend(["--backend", "cpu", "--unbiased", "--out", out]);
    a
}

/// Runs `args` as `count` shards into `dir`/s<K>, and merges them (last shard first).
fn shards_merged(args: &[&str], count: u32, dir: &Path) -> std::path::PathBuf {
    let mut folders = Vec::new();
    for k in 0..count {
        let (out, shard) = (dir.join(format!("s{k}")), format!("{k}/{count}"));
        let mut a = args.to_vec();
        a.extend(["--shard", &shard, "--out", s(&out)]);
        let said = ok(&a);
        assert!(said.contains(&format!("shard {shard}")), "{said}");
        folders.push(out);
    }
    folders.reverse();
    let merged = dir.join("merged");
    let mut a = vec!["merge", "--out", s(&merged)];
    a.extend(folders.iter().map(|f| s(f)));
    ok(&a);
    merged
}

#[test]
fn merged_verify_shards_write_what_one_run_writes() {
    let dir = tmp("shard-verify");
    let scene = common::repo().join("scenes/seed_checker.toml");
    let one = dir.join("one");
    // 27 runs: four blocks of 8, the last short; three shards of one or two blocks.
    ok(&verify_args(s(&scene), "40x30", "27", s(&one)));
    let base = verify_args(s(&scene), "40x30", "27", "unused");
    let merged = shards_merged(&base[..base.len() - 2], 3, &dir);
    same_files(&one, &merged);
}

#[test]
fn merged_shards_of_an_animation_check_every_frame_as_one_run() {
    let dir = tmp("shard-animation");
    let scene = common::repo().join("scenes/moving_lights.toml");
    let one = dir.join("one");
    let mut args = verify_args(s(&scene), "24x18", "16", s(&one));
    args.extend(["--frames", "3"]);
    ok(&args);
    let mut base = verify_args(s(&scene), "24x18", "16", "unused");
    base.truncate(base.len() - 2);
    base.extend(["--frames", "3"]);
    let merged = shards_merged(&base, 2, &dir);
    same_files(&one, &merged);
    let json = std::fs::read_to_string(merged.join("verify.json")).unwrap();
    assert_eq!(json.matches("\"frames\":").count(), 3, "{json}");
}

/// sweep.csv's rows without their times (ms, cumulative_ms), which no two runs share.
fn rows_but_times(csv: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(csv).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let timed: Vec<usize> = ["ms", "cumulative_ms"]
        .iter()
        .map(|n| header.iter().position(|h| h == n).unwrap())
        .collect();
    text.lines()
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let kept = (0..f.len()).filter(|i| !timed.contains(i));
            kept.map(|i| f[i]).collect::<Vec<_>>().join(",")
        })
        .collect()
}

#[test]
fn merged_sweep_shards_give_one_run_s_rows() {
    let dir = tmp("shard-sweep");
    let scene = common::repo().join("scenes/seed_checker.toml");
    let one = dir.join("one");
    let base = [
        "sweep",
        "--scene",
        s(&scene),
        "--size",
        "16x12",
        "--frames",
        "2",
        "--backend",
        "cpu",
    ];
    let mut args = base.to_vec();
    args.extend(["--out", s(&one)]);
    ok(&args);
    let merged = shards_merged(&base, 3, &dir);
    let (a, b) = (
        rows_but_times(&one.join("sweep.csv")),
        rows_but_times(&merged.join("sweep.csv")),
    );
    assert!(
        a.len() > 60 && a == b,
        "{} rows against {}",
        a.len(),
        b.len()
    );
    assert!(merged.join("sweep.md").exists() && merged.join("sweep_relmse_vs_ms.png").exists());
}

#[test]
fn folders_that_are_not_one_command_s_shards_are_refused() {
    let dir = tmp("shard-refusals");
    let scene = common::repo().join("scenes/seed_checker.toml");
    let base = verify_args(s(&scene), "16x12", "16", "unused");
    let base = &base[..base.len() - 2];
    let run = |shard: &str, out: &Path, extra: &[&str]| {
        let mut a = base.to_vec();
        a.extend(["--shard", shard, "--out", s(out)]);
        a.extend(extra);
        ok(&a);
    };
    let (a, b, other) = (dir.join("a"), dir.join("b"), dir.join("other"));
    run("0/2", &a, &[]);
    run("1/2", &b, &[]);
    run("1/2", &other, &["--candidates", "4"]);
    let m = s(&dir.join("m")).to_string();
    refused(
        &["merge", s(&a), "--out", &m],
        "1 folders given for 2 shards",
    );
    refused(
        &["merge", s(&a), s(&a), "--out", &m],
        "shard 1/2 is missing or given twice",
    );
    refused(&["merge", s(&a), s(&other), "--out", &m], "another verify");
    refused(&["merge", s(&dir), "--out", &m], "not a shard folder");
    // A shard of another program version or data layout (before the region sums held
    // cubes: "0.1.0").
    let manifest = b.join("shard.json");
    let text = std::fs::read_to_string(&manifest).unwrap();
    let old = text.replace(restir::shard::VERSION, "0.1.0");
    assert_ne!(old, text);
    std::fs::write(&manifest, old).unwrap();
    refused(
        &["merge", s(&a), s(&b), "--out", &m],
        "written by restir 0.1.0",
    );
    let mut more = base.to_vec();
    more.extend(["--shard", "2/3", "--out", &m]);
    refused(&more, "16 runs make 2 blocks of 8");
    let mut bad = base.to_vec();
    bad.extend(["--shard", "2/2", "--out", &m]);
    refused(&bad, "not K/N");
    assert!(!dir.join("m").exists(), "a refused merge wrote its --out");
}
