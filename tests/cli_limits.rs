//! The adapter's limits: what a GPU (lavapipe here) cannot hold or run is refused before
//! anything is written.

mod common;
use common::{restir, tmp};

#[test]
fn buffers_beyond_the_adapter_limit_are_refused_with_a_message() {
    let _ = common::gpu();
    let dir = tmp("limit");
    let out = dir.join("out");
    // 4096 x 4096 pixels need a 768 MiB G-buffer and 320 MiB reservoir buffers: over
    // lavapipe's 128 MiB binding limit (and most GPUs'); the renderer refuses before
    // allocating and writes nothing. (The G-buffers' texture copies, 12,288 rows of
    // texels, fit lavapipe's 16,384.)
    let o = restir(&[
        "--backend",
        "gpu",
        "--size",
        "4096x4096",
        "--frames",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("buffer `") && err.contains("MiB") && err.contains("allows"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.join("final.png").exists());
}

/// Lavapipe stops a shader after 65535 loop iterations: more candidates than it can run
/// are refused before anything is written (exit 2); another adapter runs them.
#[test]
fn candidates_beyond_the_adapter_limit_are_refused_with_exit_2() {
    let out = tmp("lavapipe_candidates");
    let o = restir(&[
        "--candidates",
        "32769",
        "--backend",
        "gpu",
        "--size",
        "1x1",
        "--ris-only",
        "--frames",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    let lavapipe = restir_gpu::GpuContext::new()
        .expect("a Vulkan adapter")
        .max_candidates()
        < 32769;
    if lavapipe {
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains("65535 loop iterations") && err.contains("--backend cpu"),
            "{err}"
        );
        assert!(!out.join("report.json").exists());
    } else {
        assert!(o.status.success(), "{err}");
    }
}
