//! `restir sweep`: error against time over a grid of methods.

use super::prepare;
use crate::cli::SweepArgs;
use crate::output::Staged;
use crate::progress::Progress;
use crate::report::adapter_of;
use anyhow::Result;
use restir::render::Renderer;

pub fn sweep(args: SweepArgs) -> Result<()> {
    let (scene, settings) = prepare(&args.scene, &args.mode)?;
    let out = Staged::begin(&args.out)?;
    let (width, height) = args.size.unwrap_or((
        (scene.film.width / 4).max(1),
        (scene.film.height / 4).max(1),
    ));
    crate::limits::check(&scene, (width, height), crate::limits::Work::Sweep(&args))?;
    let ctx = args.mode.gpu()?;
    let mut renderer = Renderer::new(ctx.as_ref(), &scene, width, height)?;
    let methods = match (args.animated, scene.frames()) {
        (false, _) => restir::sweep::methods(&settings, args.frames),
        (true, Some(n)) => restir::sweep::animated::methods(&settings, n),
        (true, None) => {
            return Err(crate::report::UsageError(format!(
                "--animated needs an animated scene ({} has no [animation] table)",
                scene.path.display()
            ))
            .into())
        }
    };
    let progress = Progress::new(methods.len(), "methods");
    let rows = restir::sweep::run(&mut renderer, &scene, &methods, (width, height), |k| {
        progress.set(k)
    })?;
    progress.finish();
    let table = match args.animated {
        true => {
            let t = restir::sweep::animated::table(&rows);
            restir::sweep::write_rows(&rows, out.dir())?;
            restir_eval::write_atomic(&out.path("sweep.md"), |tmp| Ok(std::fs::write(tmp, &t)?))?;
            restir::sweep::animated::plot(&rows, &out.path("sweep_relmse_vs_frame.png"))?;
            t
        }
        false => {
            restir::sweep::write(&rows, args.frames, out.dir())?;
            restir::sweep::tables(&rows, args.frames)
        }
    };
    out.commit()?;
    println!(
        "{} {}x{}, {} methods on {}",
        scene.path.display(),
        width,
        height,
        methods.len(),
        adapter_of(&ctx)
    );
    println!(
        "command: {}",
        std::env::args().collect::<Vec<_>>().join(" ")
    );
    println!("{table}");
    println!(
        "wrote {}/sweep.csv, sweep.md and sweep_*.png",
        args.out.display()
    );
    Ok(())
}
