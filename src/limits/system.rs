//! What bounds a run's memory on this machine: the RAM, the cgroup's memory.max, the
//! process's RLIMIT_AS and RLIMIT_DATA (`ulimit -v`, `ulimit -d`), and what the process
//! holds now.

use std::path::Path;

const MIB: u64 = 1 << 20;

/// One bound on a run's memory: the bytes it leaves for the estimate, and where they
/// come from, for the refusal.
#[derive(Clone, Debug, PartialEq)]
pub struct Limit {
    pub bytes: u64,
    pub source: String,
    /// A limit the kernel enforces (an rlimit, memory.max): `--max-memory` cannot raise it.
    pub hard: bool,
}

/// A size for messages: `1.5 GiB`, `320.0 MiB`, `1.0 KiB`.
pub fn size_text(b: u64) -> String {
    let (unit, name) = match b {
        b if b >= 1 << 30 => (1u64 << 30, "GiB"),
        b if b >= 1 << 20 => (1 << 20, "MiB"),
        _ => (1 << 10, "KiB"),
    };
    format!("{:.1} {name}", b as f64 / unit as f64)
}

/// A field of /proc/self/status or /proc/meminfo (`Name:   123 kB`), in bytes.
fn kib_field(text: &str, name: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(name))?;
    let kib: u64 = line[name.len()..].split_whitespace().next()?.parse().ok()?;
    Some(kib * 1024)
}

/// This machine's RAM (MemTotal of /proc/meminfo), if known.
pub fn machine_ram() -> Option<u64> {
    kib_field(&std::fs::read_to_string("/proc/meminfo").ok()?, "MemTotal:")
}

/// What this process holds now (VmRSS: the binary, its libraries, the loaded scene) and
/// the most it has held (VmHWM: parsing a large scene file peaks above what it keeps).
pub fn resident() -> Option<(u64, u64)> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    Some((kib_field(&status, "VmRSS:")?, kib_field(&status, "VmHWM:")?))
}

/// The smallest memory limit of this process's cgroup and its ancestors: cgroup v2's
/// memory.max (`max`: none) under `root`, v1's memory.limit_in_bytes (a value near
/// 2^63: none) under `root`/memory. `proc_cgroup` is /proc/self/cgroup's text.
pub fn cgroup_limit_in(root: &Path, proc_cgroup: &str) -> Option<u64> {
    let mut found: Option<u64> = None;
    for line in proc_cgroup.lines() {
        let mut f = line.splitn(3, ':');
        let (_, controllers, path) = (f.next(), f.next().unwrap_or(""), f.next().unwrap_or(""));
        let (base, file) = match controllers {
            "" => (root.to_path_buf(), "memory.max"),
            c if c.split(',').any(|c| c == "memory") => {
                (root.join("memory"), "memory.limit_in_bytes")
            }
            _ => continue,
        };
        // The cgroup, its ancestors and the mount's root: each one's limit applies (inside
        // a container the mount is often the container's own cgroup, its path `/`).
        let mut dir = base.join(path.trim_start_matches('/'));
        loop {
            let value = std::fs::read_to_string(dir.join(file)).ok();
            let bytes = value.and_then(|v| v.trim().parse::<u64>().ok());
            if let Some(b) = bytes.filter(|&b| b < 1 << 62) {
                found = Some(found.map_or(b, |f| f.min(b)));
            }
            if dir == base || !dir.pop() {
                break;
            }
        }
    }
    found
}

/// This process's cgroup memory limit, if it has one.
pub fn cgroup_limit() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    cgroup_limit_in(Path::new("/sys/fs/cgroup"), &text)
}

/// The soft limit (the one the kernel enforces) of an rlimit, None where unlimited.
fn rlimit(resource: libc::__rlimit_resource_t) -> Option<u64> {
    let mut r = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit writes the struct it is given, which lives on this stack frame.
    let ok = unsafe { libc::getrlimit(resource, &mut r) } == 0;
    (ok && r.rlim_cur != libc::RLIM_INFINITY).then_some(r.rlim_cur)
}

/// Threads that allocate, for the margins below: the twin's rayon pool (one a core) and
/// the main and signal threads; the GPU adds lavapipe's pool (one a core) and wgpu's and
/// Mesa's queue and shader-cache threads. At most 32 cores counted: past that the
/// per-thread reservations would swallow any `ulimit -v`, and glibc, refused an arena,
/// shares another.
fn threads(gpu: bool) -> u64 {
    // SAFETY: sysconf reads a value and touches no memory of ours.
    let online = unsafe { libc::sysconf(libc::_SC_NPROCESSORS_ONLN) }.max(1) as u64;
    let usable = std::thread::available_parallelism().map_or(1, |n| n.get() as u64);
    let cores = online.max(usable).min(32);
    if gpu {
        2 * cores + 4
    } else {
        cores + 2
    }
}

/// Address space a run maps beyond what it holds: glibc reserves 64 MiB for each
/// thread's malloc arena, and the libraries' mappings (for the GPU libLLVM's 112 MiB,
/// the other Mesa drivers the Vulkan loader opens, ICU, z3: 320 MiB in all). Measured
/// on 2 cores: a 16x16 GPU run maps 979 MiB at a 142 MiB peak, and needs `ulimit -v`
/// of 850 MiB (lavapipe crashes below); a 2000x1500 twin run needs 792 MiB at 579.
pub fn address_margin(gpu: bool) -> u64 {
    let libraries = if gpu { 320 * MIB } else { 64 * MIB };
    libraries + 64 * MIB * threads(gpu)
}

/// Private writable memory beyond what a run holds (RLIMIT_DATA counts it, mapped or
/// not): the threads' stacks (8 MiB each at most) and the arenas' unused tails. A
/// 16x16 GPU run needs `ulimit -d` of 182 MiB at a 142 MiB peak.
pub fn data_margin(gpu: bool) -> u64 {
    let base = if gpu { 64 * MIB } else { 32 * MIB };
    base + 8 * MIB * threads(gpu)
}

/// Every bound that applies: `--max-memory` where given, else 3/4 of the RAM (8 GiB
/// where it is unknown) and 3/4 of the cgroup's memory.max; the cgroup's memory.max
/// itself; RLIMIT_AS and RLIMIT_DATA less the margins above.
pub fn limits(max_memory: Option<u64>, gpu: bool) -> Vec<Limit> {
    let limit = |bytes: u64, source: String, hard: bool| Limit {
        bytes,
        source,
        hard,
    };
    let cgroup = cgroup_limit();
    let mut v = Vec::new();
    match max_memory {
        Some(m) => v.push(limit(m, "--max-memory".into(), false)),
        None => {
            v.push(match machine_ram() {
                Some(ram) => {
                    let of = format!("3/4 of this machine's RAM of {}", size_text(ram));
                    limit(ram / 4 * 3, of, false)
                }
                None => limit(8 << 30, "8 GiB, this machine's RAM unknown".into(), false),
            });
            if let Some(c) = cgroup {
                let of = format!("3/4 of the cgroup's memory.max of {}", size_text(c));
                v.push(limit(c / 4 * 3, of, false));
            }
        }
    }
    if let Some(c) = cgroup {
        let of = format!("the cgroup's memory.max of {}", size_text(c));
        v.push(limit(c, of, true));
    }
    let what = if gpu {
        "the GPU driver's"
    } else {
        "the threads'"
    };
    for (resource, name, margin) in [
        (
            libc::RLIMIT_AS,
            "RLIMIT_AS (ulimit -v)",
            address_margin(gpu),
        ),
        (
            libc::RLIMIT_DATA,
            "RLIMIT_DATA (ulimit -d)",
            data_margin(gpu),
        ),
    ] {
        if let Some(r) = rlimit(resource) {
            let of = format!(
                "{name} {} less {} for {what} mappings",
                size_text(r),
                size_text(margin)
            );
            v.push(limit(r.saturating_sub(margin), of, true));
        }
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cgroup_limits_of_v1_and_v2_and_their_ancestors_are_read_and_none_is_none() {
        let root = std::env::temp_dir().join(format!("restir-cgroup-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let put = |dir: &str, file: &str, text: &str| {
            std::fs::create_dir_all(root.join(dir)).unwrap();
            std::fs::write(root.join(dir).join(file), text).unwrap();
        };
        put("a/b", "memory.max", "max\n");
        put("a", "memory.max", "4294967296\n");
        assert_eq!(cgroup_limit_in(&root, "0::/a/b\n"), Some(4 << 30));
        put("memory/x", "memory.limit_in_bytes", "9223372036854771712\n");
        assert_eq!(cgroup_limit_in(&root, "4:memory:/x\n"), None);
        put("memory", "memory.limit_in_bytes", "1073741824\n");
        let both = "5:cpu,memory:/x\n0::/a/b\n";
        assert_eq!(cgroup_limit_in(&root, both), Some(1 << 30));
        assert_eq!(cgroup_limit_in(&root, "3:cpuset:/\n"), None);
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn the_machine_and_the_process_are_measured() {
        assert!(machine_ram().is_some_and(|r| r > 1 << 28));
        assert!(resident().is_some_and(|(now, most)| now > 1 << 20 && most >= now));
        assert_eq!(size_text(1536), "1.5 KiB");
        assert_eq!(size_text(3 << 29), "1.5 GiB");
        assert!(address_margin(true) > address_margin(false));
    }
}
