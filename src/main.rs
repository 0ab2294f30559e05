//! `restir`: ReSTIR direct illumination (Bitterli et al. 2020) in WGSL compute passes,
//! with a CPU twin of every pass and an exact reference.

mod cli;
mod commands;
mod limits;
mod output;
mod progress;
mod report;

use clap::Parser;
use cli::{Cli, Command};
use report::UsageError;
use std::process::ExitCode;

/// A command-line error on one line (clap's own spans several): its first line, and the
/// possible values or the suggestion where it gives them.
fn usage_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let mut parts: Vec<&str> = Vec::new();
    for l in text.lines().map(str::trim).filter(|l| !l.is_empty()) {
        if parts.is_empty() || l.starts_with("[possible values") || l.starts_with("tip:") {
            parts.push(l);
        }
    }
    let line = parts.join(" ");
    restir_scene::error::cut(&line, 280)
}

fn main() -> ExitCode {
    // Before any thread starts, so that every thread leaves these signals to it.
    output::watch_signals();
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) if e.use_stderr() => {
            eprintln!("{}", usage_line(&e));
            return ExitCode::from(2);
        }
        Err(e) => {
            // --help and --version.
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
    };
    let result = match cli.command {
        Some(Command::Verify(args)) => commands::verify::verify(args),
        Some(Command::Sweep(args)) => commands::sweep::sweep(args).map(|()| ExitCode::SUCCESS),
        Some(Command::Merge(args)) => commands::merge::merge(args),
        Some(Command::GenManyLights {
            count,
            out,
            moving_camera,
        }) => commands::gen_many_lights::gen_many_lights(count, out, moving_camera)
            .map(|()| ExitCode::SUCCESS),
        Some(Command::GenManyEmitters {
            count,
            out,
            moving_camera,
        }) => commands::gen_many_lights::gen_many_emitters(count, out, moving_camera)
            .map(|()| ExitCode::SUCCESS),
        Some(Command::GenManyObjects { out, still }) => {
            commands::gen_many_lights::gen_many_objects(out, still).map(|()| ExitCode::SUCCESS)
        }
        Some(Command::GenMesh { triangles, out }) => {
            commands::gen_many_lights::gen_mesh(triangles, out).map(|()| ExitCode::SUCCESS)
        }
        None => commands::render::render(cli.render).map(|()| ExitCode::SUCCESS),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            if let Some(se) = e.downcast_ref::<restir_scene::SceneError>() {
                eprintln!("error: {se}");
                return ExitCode::from(2);
            }
            if let Some(UsageError(msg)) = e.downcast_ref::<UsageError>() {
                eprintln!("error: {msg}");
                return ExitCode::from(2);
            }
            // A buffer past the adapter's binding limits: the image size or scene the
            // user chose (the message names the size that fits).
            if let Some(restir_gpu::LimitError(msg)) = e.downcast_ref::<restir_gpu::LimitError>() {
                eprintln!("error: {msg}");
                return ExitCode::from(2);
            }
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}
