//! The adapter's limits: what a GPU (lavapipe here) cannot hold or run is refused before
//! anything is written.

mod common;
mod hostile;
use common::{restir, tmp};

/// A size whose buffers the adapter cannot bind is the user's choice: exit 2 with one
/// line naming the size, the binding, the limit and a size of the same shape that fits
/// (it was exit 1), before anything is written.
#[test]
fn buffers_beyond_the_adapter_limit_are_refused_with_a_size_that_fits() {
    let ctx = common::gpu();
    let dir = tmp("limit");
    let out = dir.join("out");
    // Past the binding limit in the G-buffer (2000 x 1500 on lavapipe's 128 MiB; the
    // reservoir buffers, or the G-buffers' texture copies, may come first elsewhere).
    let binding =
        (ctx.limits.max_storage_buffer_binding_size as u64).min(ctx.limits.max_buffer_size);
    let entry = std::mem::size_of::<restir_frame::GBufferEntry>() as u64;
    let side = ((binding / entry) as f64 * 1.1).sqrt() as u64;
    let (w, h) = (side * 4 / 3, side * 3 / 4);
    let size = format!("{w}x{h}");
    let o = restir(&[
        "--backend",
        "gpu",
        "--size",
        &size,
        "--frames",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    let line = hostile::one_line_refusal(
        &size,
        o.status.code(),
        &err,
        &[&size, "`", "allows", "pixels fit, as --size "],
    );
    assert!(!out.join("final.png").exists());
    // The size named fits the pixel count named, and keeps the shape.
    let most: u64 = line
        .split("at most ")
        .nth(1)
        .and_then(|t| t.split(' ').next())
        .unwrap()
        .parse()
        .unwrap();
    let fits = line
        .rsplit("--size ")
        .next()
        .unwrap()
        .split(' ')
        .next()
        .unwrap();
    let (fw, fh) = fits.split_once('x').unwrap();
    let (fw, fh): (u64, u64) = (fw.parse().unwrap(), fh.parse().unwrap());
    assert!(fw * fh <= most && (fw + 1) * (fh + 1) > most, "{line}");
    assert!(
        ((fw as f64 / fh as f64) / (w as f64 / h as f64) - 1.0).abs() < 0.01,
        "{line}"
    );
    let _ = std::fs::remove_dir_all(&dir);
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
