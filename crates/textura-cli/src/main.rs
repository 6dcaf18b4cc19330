//! The `textura` command: render scenes, sample textures, benchmark, build the gallery.
//!
//! Every failure is reported as one `error: ...` line naming the file and the field, with a
//! non-zero exit; the library's typed errors are carried through `anyhow`.

mod sample;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// textura: an exact, deterministic software renderer of textured scenes (OpenGL's rules).
#[derive(Parser)]
#[command(name = "textura", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Sample a texture at the points of a coordinates file, exactly as GL's sampler would.
    ///
    /// Examples:
    ///   textura sample --texture wall.png --coords in.f32 --out out.f32
    ///   textura sample --texture wall.png --min-filter linear_mipmap_linear --coords in.f32 --out out.f32 --explain
    ///   textura sample --cube px.png,nx.png,py.png,ny.png,pz.png,nz.png --coords dirs.f32 --out out.f32
    #[command(verbatim_doc_comment)]
    Sample(sample::SampleArgs),
    /// Measure speed: `bench sample` (texture sampling rate).
    #[command(subcommand)]
    Bench(BenchCommand),
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Sample every record of a coordinates file and print `<rate> Msamples/s` last.
    ///
    /// Example:
    ///   textura bench sample --texture tex.png --min-filter linear --coords in.f32 --threads 1
    #[command(verbatim_doc_comment)]
    Sample(sample::BenchSampleArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Sample(a) => sample::run(&a),
        Command::Bench(BenchCommand::Sample(a)) => sample::bench(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
