//! `restir sweep`: error against time over a grid of methods.

use super::prepare;
use crate::cli::SweepArgs;
use crate::output::Staged;
use crate::progress::Progress;
use crate::report::{adapter_of, UsageError};
use anyhow::Result;
use restir::render::Renderer;
use restir::shard::Manifest;
use restir::sweep::shard::SweepMeta;
use restir::sweep::Row;

/// The scene and the base settings. The families are named by their candidate count (the
/// table of equal candidate counts compares them): each keeps it in every frame, and
/// draws that many even where point lights could be selected exactly
/// (`restir::sweep::counted`).
fn sweep_settings(args: &SweepArgs) -> Result<(restir_scene::Scene, restir_frame::Settings)> {
    let refused = |option: &str| {
        Err(UsageError(format!(
            "sweep's families draw their candidate counts in every frame: {option} is not for it"
        ))
        .into())
    };
    if args.mode.motion_candidates.is_some() {
        return refused("--motion-candidates");
    }
    if args.mode.point_ris == Some(restir_frame::PointRis::Exact) {
        return refused("--point-ris exact");
    }
    let (scene, mut settings) = prepare(&args.scene, &args.mode)?;
    settings.motion_candidates = 0;
    Ok((scene, settings))
}

pub fn sweep(args: SweepArgs) -> Result<()> {
    let (scene, mut settings) = sweep_settings(&args)?;
    let out = Staged::begin(&args.out)?;
    let (width, height) = args.size.unwrap_or((
        (scene.film.width / 4).max(1),
        (scene.film.height / 4).max(1),
    ));
    crate::limits::check(&scene, (width, height), crate::limits::Work::Sweep(&args))?;
    let ctx = args.mode.gpu(&mut settings)?;
    let mut renderer = Renderer::new(ctx.as_ref(), &scene, width, height)?;
    let methods = match (args.animated, scene.frames()) {
        (false, _) => restir::sweep::methods(&settings, args.frames),
        (true, Some(n)) => restir::sweep::animated::methods(&settings, n),
        (true, None) => {
            return Err(UsageError(format!(
                "--animated needs an animated scene ({} has no [animation] table)",
                scene.path.display()
            ))
            .into())
        }
    };
    let mut methods = methods;
    if args.mode.temporal_cap.is_none() {
        restir::sweep::own_caps(&mut methods);
    }
    if let Some(s) = args.shard.filter(|s| s.count as usize > methods.len()) {
        return Err(UsageError(format!(
            "--shard {}/{}: the sweep has {} methods, at most one a shard",
            s.index,
            s.count,
            methods.len()
        ))
        .into());
    }
    let part = args
        .shard
        .map_or(0..methods.len() as u32, |s| s.part(methods.len() as u32));
    let mine = &methods[part.start as usize..part.end as usize];
    let progress = Progress::new(mine.len(), "methods");
    let rows = restir::sweep::run(&mut renderer, &scene, mine, (width, height), |k| {
        progress.set(k)
    })?;
    progress.finish();
    let meta = SweepMeta {
        scene: scene.path.display().to_string(),
        width,
        height,
        frames: args.frames,
        animated: args.animated,
        methods: methods.len() as u32,
    };
    let adapter = adapter_of(&ctx);
    let Some(shard) = args.shard else {
        return conclude(out, &meta, &adapter, &rows);
    };
    let version = restir::shard::VERSION.into();
    let m = Manifest {
        command: "sweep".into(),
        shard,
        version,
        adapter,
        meta,
    };
    restir::sweep::shard::write(out.dir(), &m, &rows)?;
    out.commit()?;
    println!(
        "shard {}/{}: methods {}..{} of {} written to {}; combine the shards with `restir merge`",
        shard.index,
        shard.count,
        part.start,
        part.end,
        methods.len(),
        args.out.display()
    );
    Ok(())
}

/// Writes and prints the tables and plots of every method's rows (a run's, or merged
/// shards').
pub fn conclude(out: Staged, meta: &SweepMeta, adapter: &str, rows: &[Row]) -> Result<()> {
    let table = match meta.animated {
        true => {
            let t = restir::sweep::animated::table(rows);
            restir::sweep::write_rows(rows, out.dir())?;
            restir_eval::write_atomic(&out.path("sweep.md"), |tmp| Ok(std::fs::write(tmp, &t)?))?;
            restir::sweep::animated::plot(rows, &out.path("sweep_relmse_vs_frame.png"))?;
            t
        }
        false => {
            restir::sweep::write(rows, meta.frames, out.dir())?;
            restir::sweep::tables(rows, meta.frames)
        }
    };
    let wrote = out.final_path("sweep.csv").display().to_string();
    out.commit()?;
    println!(
        "{} {}x{}, {} methods on {}",
        meta.scene, meta.width, meta.height, meta.methods, adapter
    );
    println!(
        "command: {}",
        std::env::args().collect::<Vec<_>>().join(" ")
    );
    println!("{table}");
    println!("wrote {wrote}, sweep.md and sweep_*.png");
    Ok(())
}
