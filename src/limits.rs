//! Memory needed by a run, estimated before anything is allocated and refused (exit 2,
//! one line naming the estimate, the limit and where the limit comes from) instead of
//! aborting in the allocator or being killed.
//!
//! The rule: the estimate (`estimate.rs`: what the process holds now, the fixed cost of
//! the backend, the frame buffers, staging copies and the command's images) must not
//! exceed the smallest of
//! - `--max-memory`, or by default 3/4 of the RAM (MemTotal) and 3/4 of the cgroup's
//!   memory.max;
//! - the cgroup's memory.max;
//! - RLIMIT_AS and RLIMIT_DATA less the address space and private memory the threads
//!   and the GPU driver map beyond what they hold (`system.rs`).
//!
//! The last three are enforced by the kernel: a `--max-memory` above them does not lift
//! them, and the refusal names them. They see what rendering will allocate; the budget
//! (`--max-memory` or its default) also the peak that loading the scene reached.

mod estimate;
mod system;

pub use estimate::Work;

use crate::report::UsageError;
use anyhow::Result;
use restir_scene::Scene;
use system::{size_text, Limit};

/// A byte count such as `512M`, `8G` or `1000000` (suffixes K, M, G, T: powers of 1024).
pub fn parse_bytes(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let (num, mul) = match t.chars().last().map(|c| c.to_ascii_uppercase()) {
        Some('K') => (&t[..t.len() - 1], 1u64 << 10),
        Some('M') => (&t[..t.len() - 1], 1 << 20),
        Some('G') => (&t[..t.len() - 1], 1 << 30),
        Some('T') => (&t[..t.len() - 1], 1 << 40),
        _ => (t, 1),
    };
    let n: f64 = num
        .parse()
        .map_err(|_| format!("`{s}` is not a size such as 512M or 8G"))?;
    if !(n.is_finite() && n > 0.0) {
        return Err(format!("`{s}` must be a positive size"));
    }
    Ok((n * mul as f64) as u64)
}

/// Where /proc cannot tell what the process holds: about what a twin run holds before
/// it renders (the binary, the seed scene).
const RESIDENT_UNKNOWN: u64 = 16 << 20;

/// The run's peak as `limit` sees it. A budget (`--max-memory`, the shares of the RAM
/// and the cgroup) covers the whole run: what rendering will reach, or what loading the
/// scene reached (`loaded`, VmHWM: a 1M-triangle scene file peaks at 1.3 GiB while its
/// TOML is parsed) if more. A limit the kernel enforces sees only what rendering will
/// allocate: loading has already fit under it.
fn need_under(limit: &Limit, rendering: u64, loaded: u64) -> u64 {
    match limit.hard {
        true => rendering,
        false => rendering.max(loaded),
    }
}

/// The smallest of `limits` that the run exceeds, with the run's need there.
fn exceeded(limits: Vec<Limit>, rendering: u64, loaded: u64) -> Option<(Limit, u64)> {
    limits
        .into_iter()
        .map(|l| {
            let need = need_under(&l, rendering, loaded);
            (l, need)
        })
        .filter(|(l, need)| *need > l.bytes)
        .min_by_key(|(l, _)| l.bytes)
}

/// Refuses a run of `work` at `size` whose estimate exceeds a limit.
pub fn check(scene: &Scene, size: (u32, u32), work: Work) -> Result<()> {
    let mode = work.mode();
    let (resident, loaded) = system::resident().unwrap_or((RESIDENT_UNKNOWN, 0));
    let gpu = estimate::is_gpu(mode);
    let rendering = estimate::estimate(scene, size, work, resident, gpu);
    let limits = system::limits(mode.max_memory, gpu);
    let Some((limit, need)) = exceeded(limits, rendering, loaded) else {
        return Ok(());
    };
    let mut hint = match need > rendering {
        true => format!("loading the scene alone peaked at {}", size_text(loaded)),
        false => "try a smaller --size".into(),
    };
    // No --backend: the GPU's estimate was used; say so where the twin's would fit.
    if mode.backend.is_none() && need == rendering {
        let twin = estimate::estimate(scene, size, work, resident, false);
        if exceeded(system::limits(mode.max_memory, false), twin, loaded).is_none() {
            hint += &format!(" or --backend cpu (about {})", size_text(twin));
        }
    }
    if mode.max_memory.is_none() && !limit.hard {
        hint += ", or set --max-memory";
    }
    let above = match (limit.hard, mode.max_memory) {
        (true, Some(m)) if m > limit.bytes => format!(", below --max-memory {}", size_text(m)),
        _ => String::new(),
    };
    Err(UsageError(format!(
        "a {}x{} run of {} needs about {}; the limit is {}: {}{above}; {hint}",
        size.0,
        size.1,
        scene.path.display(),
        size_text(need),
        size_text(limit.bytes),
        limit.source,
    ))
    .into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_binary_suffixes_and_bad_ones_are_refused() {
        assert_eq!(parse_bytes("512M"), Ok(512 << 20));
        assert_eq!(parse_bytes("8g"), Ok(8 << 30));
        assert_eq!(parse_bytes("1.5K"), Ok(1536));
        assert_eq!(parse_bytes("1000"), Ok(1000));
        for bad in ["", "G", "-1G", "0", "nanM", "12X"] {
            assert!(parse_bytes(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_budget_counts_the_loading_peak_and_a_kernel_limit_only_what_is_to_come() {
        let limit = |bytes: u64, hard: bool| Limit {
            bytes,
            source: format!("{bytes}"),
            hard,
        };
        // Rendering needs 100, loading reached 300.
        let both = || vec![limit(200, false), limit(150, true)];
        assert_eq!(
            exceeded(both(), 100, 300).map(|(l, n)| (l.bytes, n)),
            Some((200, 300))
        );
        assert!(exceeded(vec![limit(150, true)], 100, 300).is_none());
        // Both exceeded: the smaller one binds.
        assert_eq!(
            exceeded(both(), 250, 0).map(|(l, n)| (l.bytes, n)),
            Some((150, 250))
        );
        assert!(exceeded(both(), 150, 200).is_none());
    }
}
