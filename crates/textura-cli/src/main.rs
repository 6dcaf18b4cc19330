//! The `textura` command: render scenes, sample textures, benchmark, build the gallery.
//!
//! Every failure is reported as one `error: ...` line naming the file and the field, with a
//! non-zero exit; the library's typed errors are carried through `anyhow`.

mod bake;
mod bump;
mod envmap;
mod gallery;
mod render;
mod sample;
mod strip;
mod tile;
mod uv;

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
    /// Render a scene file to a PNG.
    ///
    /// Examples:
    ///   textura render scenes/wrap_repeat.toml -o wrap.png
    ///   textura render model.glb -o model.png
    ///   textura render scene.toml -o big.png --set output.width=1024 --set output.height=1024
    ///   textura render scenes/floor_linear.toml -o strip.png --sweep texture.0.min_filter=nearest,linear,linear_mipmap_linear
    #[command(verbatim_doc_comment)]
    Render(render::RenderArgs),
    /// Render the lecture gallery: gallery/index.html and its images.
    ///
    /// Examples:
    ///   textura gallery
    ///   textura gallery -o /tmp/gallery
    #[command(verbatim_doc_comment)]
    Gallery(gallery::GalleryArgs),
    /// Show an image's size, texel format and mipmap levels.
    ///
    /// Example:
    ///   textura info wall.png
    #[command(verbatim_doc_comment)]
    Info(render::InfoArgs),
    /// Write an image's mipmap levels as level0.png, level1.png, ...
    ///
    /// Example:
    ///   textura mipmaps wall.png -o levels/ --srgb
    #[command(verbatim_doc_comment)]
    Mipmaps(render::MipmapsArgs),
    /// Sample a texture at the points of a coordinates file, exactly as GL's sampler would.
    ///
    /// Examples:
    ///   textura sample --texture wall.png --coords in.f32 --out out.f32
    ///   textura sample --texture wall.png --min-filter linear_mipmap_linear --coords in.f32 --out out.f32 --explain
    ///   textura sample --cube px.png,nx.png,py.png,ny.png,pz.png,nz.png --coords dirs.f32 --out out.f32
    #[command(verbatim_doc_comment)]
    Sample(sample::SampleArgs),
    /// Turn a height image into a tangent-space normal map, or its gradient (B_u, B_v).
    ///
    /// Examples:
    ///   textura bump height.png -o normals.png --scale 0.05
    ///   textura bump height.png -o gradient.exr --gradient
    #[command(verbatim_doc_comment)]
    Bump(bump::BumpArgs),
    /// Bake light maps: the irradiance at each texel of objects' light-map coordinates (set
    /// 1), from the scene's GL lights with shadows and bounced light.
    ///
    /// Examples:
    ///   textura bake scenes/bake_cornell.toml --objects floor --size 256 --samples 64 -o maps/
    ///   textura bake room.toml --bounces 0 --png -o maps/
    #[command(verbatim_doc_comment)]
    Bake(bake::BakeArgs),
    /// Seamless tiling: check a texture's seams and repetition, or make it tileable.
    ///
    /// Examples:
    ///   textura tile check scenes/brick.png
    ///   textura tile make scenes/grass.png --method blend -o grass_tile.png
    #[command(subcommand, verbatim_doc_comment)]
    Tile(tile::TileCommand),
    /// Convert an environment map between layouts (cube, sphere_map, latlong, paraboloid),
    /// integrating each output texel's solid angle; 8-bit or HDR (.hdr, .exr).
    ///
    /// Examples:
    ///   textura envmap sky.hdr --from latlong --to cube --size 256 -o sky_cube.exr
    ///   textura envmap faces/ --from cube --to latlong --size 1024 -o sky.png
    ///   textura envmap ball.png --from sphere_map --to paraboloid -o dual.png
    #[command(verbatim_doc_comment)]
    Envmap(envmap::EnvmapArgs),
    /// Generate a mesh file's texture coordinates by two-stage mapping and write an OBJ.
    ///
    /// Examples:
    ///   textura uv model.obj --surface cylinder --via centroid -o model_uv.obj
    ///   textura uv model.glb --surface sphere --center 0,0.5,0 -o globe.obj
    #[command(verbatim_doc_comment)]
    Uv(uv::UvArgs),
    /// Write a scene as a standalone C program that renders it with legacy OpenGL (the
    /// calls the lecture teaches) into an OSMesa context, saves the frame and times it.
    ///
    /// Examples:
    ///   textura export-gl scenes/bench_floor.toml -o floor.c
    ///   cc -O2 floor.c -o floor -lOSMesa -lGL && LP_NUM_THREADS=2 ./floor 20 floor.ppm
    #[command(verbatim_doc_comment)]
    ExportGl(render::ExportGlArgs),
    /// Measure speed: `bench sample` (sampling rate) and `bench render` (frame time).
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
    /// Render a scene N times after a warm-up (file loading excluded); print `<ms> ms/frame` last.
    ///
    /// Example:
    ///   textura bench render scenes/bench_floor.toml --frames 20 --threads 2
    #[command(verbatim_doc_comment)]
    Render(render::BenchRenderArgs),
}

/// `--threads`: 1 to 256 worker threads (more only adds start-up time; the image is the same).
pub(crate) fn threads() -> clap::builder::RangedI64ValueParser<u16> {
    clap::value_parser!(u16).range(1..=256)
}

/// `--frames`, `--reps`: 1 to 100000 timed repetitions.
pub(crate) fn count() -> clap::builder::RangedI64ValueParser<u32> {
    clap::value_parser!(u32).range(1..=100_000)
}

/// A value of an enumeration by its GL name, for clap.
pub(crate) fn named<T: textura::Named>(s: &str) -> Result<T, String> {
    T::from_name(s).ok_or_else(|| format!("unknown {} '{s}' (use {})", T::WHAT, T::choices()))
}

/// `--max-memory`: a size in bytes with an optional binary suffix (`512M`, `8G`, `1T`).
pub(crate) fn bytes(s: &str) -> Result<u64, String> {
    let t = s.trim();
    let (num, scale) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => {
            let k: u32 = match c.to_ascii_uppercase() {
                'K' => 10,
                'M' => 20,
                'G' => 30,
                'T' => 40,
                _ => {
                    return Err(format!(
                        "'{s}': use a number of bytes, or one with K, M, G or T"
                    ))
                }
            };
            (&t[..i], 1u64 << k)
        }
        _ => (t, 1),
    };
    let n: u64 = num
        .trim()
        .parse()
        .map_err(|_| format!("'{s}': use a number of bytes, or one with K, M, G or T"))?;
    n.checked_mul(scale)
        .filter(|&b| b > 0)
        .ok_or_else(|| format!("'{s}' is not a size from 1 byte to 16 EiB"))
}

/// The scene budget of `--max-memory`, or the default.
pub(crate) fn budget(max_memory: Option<u64>) -> textura::scene::Budget {
    let mut b = textura::scene::Budget::default();
    if let Some(m) = max_memory {
        b.max_bytes = m;
    }
    b
}

/// Refuses an output that would overwrite one of the command's inputs.
pub(crate) fn not_an_input<'a>(
    out: &std::path::Path,
    inputs: impl IntoIterator<Item = &'a std::path::Path>,
) -> anyhow::Result<()> {
    for i in inputs {
        if textura::texture::io::same_file(out, i) {
            anyhow::bail!(
                "{}: refusing to write the output over an input ({}); choose another output",
                out.display(),
                i.display()
            );
        }
    }
    Ok(())
}

/// A progress bar on stderr when it is a terminal and the work is long enough to want one;
/// hidden otherwise (pipes, CI).
pub(crate) fn progress(len: u64, msg: &'static str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(len).with_message(msg);
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{msg} [{bar:30}] {pos}/{len} ({elapsed})")
    {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

fn main() -> ExitCode {
    // A reader that stops early (`textura bench render ... | head -1`) closes the pipe. Rust
    // ignores SIGPIPE, so the next `println!` panicked; with the default disposition the
    // program ends quietly there, as Unix tools do. Output files are written to temporary
    // names and renamed when complete, so none is left half-written.
    #[cfg(unix)]
    // SAFETY: sets a signal's disposition to its default, before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    // Ctrl-C: remove the temporary files being written, so nothing partial is left, and exit
    // as an interrupted program does (128 + SIGINT).
    let _ = ctrlc::set_handler(|| {
        textura::texture::io::remove_in_flight();
        std::process::exit(130);
    });
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(a) => render::render(&a),
        Command::Gallery(a) => gallery::run(&a),
        Command::Info(a) => render::info(&a),
        Command::Mipmaps(a) => render::mipmaps(&a),
        Command::Sample(a) => sample::run(&a),
        Command::Uv(a) => uv::run(&a),
        Command::Bump(a) => bump::run(&a),
        Command::Envmap(a) => envmap::run(&a),
        Command::Bake(a) => bake::run(&a),
        Command::Tile(c) => tile::run(&c),
        Command::ExportGl(a) => render::export_gl(&a),
        Command::Bench(BenchCommand::Sample(a)) => sample::bench(&a),
        Command::Bench(BenchCommand::Render(a)) => render::bench_render(&a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
