//! `restir sweep`: error against time over a grid of methods.

use crate::cli::{prepare, SweepArgs};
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
    crate::limits::check(
        &scene,
        (width, height),
        crate::limits::RENDER_IMAGE_BYTES,
        args.mode.max_memory,
    )?;
    let ctx = args.mode.gpu()?;
    let mut renderer = Renderer::new(ctx.as_ref(), &scene, width, height)?;
    let methods = restir::sweep::methods(&settings, args.frames);
    let progress = Progress::new(methods.len(), "methods");
    let rows = restir::sweep::run(&mut renderer, &scene, &methods, (width, height), |k| {
        progress.set(k)
    })?;
    progress.finish();
    restir::sweep::write(&rows, args.frames, out.dir())?;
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
    println!("{}", restir::sweep::tables(&rows, args.frames));
    println!(
        "wrote {}/sweep.csv, sweep.md and sweep_*.png",
        args.out.display()
    );
    Ok(())
}
