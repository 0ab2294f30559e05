//! The memory check (`src/limits.rs`): a run that would not fit is refused up front, with
//! exit 2 and one line naming the estimate, the limit and where it comes from, under a
//! process limit too (where the allocator used to abort); and the estimate is not below
//! the peak a run really reaches, nor far above it.
//!
//! A `--max-memory` below the estimate is refused naming `--max-memory`: that case is
//! `bad_flag_combinations_are_refused_cleanly` in `tests/fuzz_inputs.rs` (`--max-memory
//! 1K`), not repeated here.

#[allow(dead_code)]
mod hostile;

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const GIB: u64 = 1 << 30;

fn seed() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/seed_checker.toml")
}

fn out(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("restir-memory-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The binary on `args`, with `limit` (an rlimit and its bytes) set in the child.
fn command(args: &[&str], limit: Option<(libc::__rlimit_resource_t, u64)>) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_restir"));
    cmd.args(args)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    if let Some((resource, bytes)) = limit {
        // SAFETY: between fork and exec only async-signal-safe calls are allowed: the
        // closure calls setrlimit alone, on a struct on its own stack, and allocates
        // nothing. Lowering a limit needs no privilege; it binds the child only.
        unsafe {
            cmd.pre_exec(move || {
                let r = libc::rlimit {
                    rlim_cur: bytes,
                    rlim_max: bytes,
                };
                if libc::setrlimit(resource, &r) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
    }
    cmd
}

/// Exit 2 within 3 s, no panic, one line holding every one of `names`, no output folder.
fn refused(
    what: &str,
    args: &[&str],
    limit: Option<(libc::__rlimit_resource_t, u64)>,
    names: &[&str],
) -> String {
    let start = Instant::now();
    let o = command(args, limit).output().expect("the binary runs");
    let took = start.elapsed();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    let line = hostile::one_line_refusal(what, o.status.code(), &err, names);
    assert!(took < Duration::from_secs(3), "{what}: took {took:?}");
    line
}

/// A 8000x8000 run (about 12 GiB on the twin) under 1 GiB of address space or data, on
/// the twin and with no --backend (the GPU's estimate, before any driver is opened): it
/// used to abort in the allocator (exit 134). A --max-memory above the rlimit does not
/// lift it. A small run under a roomy limit still renders.
#[test]
fn a_large_run_under_a_tight_rlimit_is_refused_naming_it() {
    let o = out("rlimit");
    let (s, o) = (seed(), o.to_str().unwrap().to_string());
    let s = s.to_str().unwrap();
    let cases = [
        (libc::RLIMIT_AS, "RLIMIT_AS", "cpu"),
        (libc::RLIMIT_AS, "RLIMIT_AS", ""),
        (libc::RLIMIT_DATA, "RLIMIT_DATA", "cpu"),
    ];
    for (resource, name, backend) in cases {
        let mut args = vec![
            "--scene",
            s,
            "--size",
            "8000x8000",
            "--out",
            &o,
            "--max-memory",
            "1T",
        ];
        if !backend.is_empty() {
            args.extend(["--backend", backend]);
        }
        let what = format!("{name} {backend}");
        let line = refused(
            &what,
            &args,
            Some((resource, GIB)),
            &[name, "8000x8000", "needs about", "--max-memory 1024.0 GiB"],
        );
        assert!(line.contains(" GiB; the limit is "), "{what}: {line}");
        assert!(
            !Path::new(&o).exists(),
            "{what}: the output folder was created"
        );
    }
    let small = [
        "--scene",
        s,
        "--size",
        "16x16",
        "--frames",
        "1",
        "--backend",
        "cpu",
        "--out",
        &o,
    ];
    let run = command(&small, Some((libc::RLIMIT_AS, 8 * GIB)))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(0), "a 16x16 run under 8 GiB: {err}");
    let _ = std::fs::remove_dir_all(&o);
}

/// "needs about 115.3 MiB" of a refusal, in bytes.
fn estimate_of(line: &str) -> u64 {
    let rest = line.split("needs about ").nth(1).expect("an estimate");
    let mut words = rest.split([' ', ';']);
    let n: f64 = words.next().unwrap().parse().unwrap();
    let unit = match words.next().unwrap() {
        "GiB" => GIB,
        "MiB" => 1 << 20,
        u => panic!("unit {u}"),
    };
    (n * unit as f64) as u64
}

/// An 800x600 twin render of the seed scene (about 1 s): the estimate, read from the
/// refusal a --max-memory of 1K gets, is at least the child's peak resident memory and
/// at most twice it. The peak is wait4's ru_maxrss of that child alone (KiB), not
/// getrusage(RUSAGE_CHILDREN), which holds the largest of every child this test binary
/// has waited for, the other tests' among them.
#[test]
fn the_estimate_bounds_the_measured_peak_of_a_twin_run() {
    let o = out("peak");
    let (s, o) = (seed(), o.to_str().unwrap().to_string());
    let args = [
        "--scene",
        s.to_str().unwrap(),
        "--size",
        "800x600",
        "--frames",
        "2",
        "--backend",
        "cpu",
        "--out",
        &o,
    ];
    let mut probe = args.to_vec();
    probe.extend(["--max-memory", "1K"]);
    let line = refused(
        "--max-memory 1K",
        &probe,
        None,
        &["--max-memory", "800x600"],
    );
    let estimate = estimate_of(&line);
    // Reaped by wait4 below, which std cannot see.
    #[allow(clippy::zombie_processes)]
    let child = command(&args, None).stderr(Stdio::null()).spawn().unwrap();
    // SAFETY: rusage is plain integers (and timevals of integers): all zeros is a value.
    let (mut status, mut usage) = (0, unsafe { std::mem::zeroed::<libc::rusage>() });
    // SAFETY: wait4 reaps this test's own child (std's Child is not waited on after) and
    // writes the status and usage it is given, both on this stack frame.
    let pid = unsafe { libc::wait4(child.id() as i32, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as i32, "wait4");
    assert!(
        libc::WIFEXITED(status) && libc::WEXITSTATUS(status) == 0,
        "the run failed: {status}"
    );
    let peak = usage.ru_maxrss as u64 * 1024;
    let mib = |b: u64| b as f64 / (1 << 20) as f64;
    let (e, p) = (mib(estimate), mib(peak));
    eprintln!("800x600 twin render: estimate {e:.1} MiB, peak {p:.1} MiB");
    assert!(
        estimate >= peak,
        "estimate {e:.1} MiB below the peak {p:.1} MiB"
    );
    assert!(
        estimate <= 2 * peak,
        "estimate {e:.1} MiB above twice the peak {p:.1} MiB"
    );
    let _ = std::fs::remove_dir_all(&o);
}
