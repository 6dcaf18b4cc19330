//! `textura render`, `textura bench render`, `textura info`, `textura mipmaps`.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use clap::Args;
use textura::scene;
use textura::texture::{self, mipmap, Limits, LoadOptions};

/// `textura render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    /// Output PNG (written through a temporary file, so a failure leaves nothing behind).
    #[arg(short, long)]
    out: PathBuf,
    /// Override a scalar of the scene: --set output.width=1024 --set object.0.shading=phong
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Worker threads (default: all cores). The image is the same for any count.
    #[arg(long)]
    threads: Option<usize>,
}

/// `textura bench render`.
#[derive(Args, Debug)]
pub struct BenchRenderArgs {
    /// The scene file.
    scene: PathBuf,
    /// Frames to time after one warm-up frame.
    #[arg(long, default_value_t = 20)]
    frames: usize,
    /// Worker threads.
    #[arg(long)]
    threads: Option<usize>,
    /// Scene overrides, as for render.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

/// `textura info`.
#[derive(Args, Debug)]
pub struct InfoArgs {
    /// An image file.
    image: PathBuf,
    /// Allow images up to this many texels on a side (default 16384).
    #[arg(long)]
    max_image_size: Option<u32>,
}

/// `textura mipmaps`.
#[derive(Args, Debug)]
pub struct MipmapsArgs {
    /// An image file.
    image: PathBuf,
    /// Output folder for level0.png, level1.png, ...
    #[arg(short, long)]
    out: PathBuf,
    /// Treat the image as sRGB-encoded (levels are averaged in linear light).
    #[arg(long)]
    srgb: bool,
}

pub(crate) fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    Ok(rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()?)
}

pub(crate) fn render_to(
    scene_path: &Path,
    out: &Path,
    set: &[String],
) -> Result<Vec<textura::Warning>> {
    let prepared = scene::load(scene_path, set)?;
    let (fb, warnings) = prepared.render()?;
    fb.save_png(out)?;
    Ok(warnings)
}

/// `textura render`.
pub fn render(a: &RenderArgs) -> Result<()> {
    let warnings = pool(a.threads)?.install(|| render_to(&a.scene, &a.out, &a.set))?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}

/// `textura bench render`: median frame time, file loading excluded.
pub fn bench_render(a: &BenchRenderArgs) -> Result<()> {
    let prepared = scene::load(&a.scene, &a.set)?;
    let pool = pool(a.threads)?;
    let threads = pool.current_num_threads();
    let mut times = pool.install(|| -> Result<Vec<f64>> {
        // One framebuffer for every frame, cleared and drawn each time (glClear + draw +
        // glFinish, what the llvmpipe comparison times); the warm-up allocates it.
        let (mut fb, _) = prepared.render()?;
        let mut t = Vec::with_capacity(a.frames.max(1));
        for _ in 0..a.frames.max(1) {
            let t0 = Instant::now();
            prepared.render_into(&mut fb)?;
            t.push(t0.elapsed().as_secs_f64());
            std::hint::black_box(&fb);
        }
        Ok(t)
    })?;
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    println!(
        "{}x{}  frames: {}  threads: {threads}  min: {:.3} ms  paths: {}",
        prepared.width,
        prepared.height,
        times.len(),
        times[0] * 1e3,
        textura::cpu::describe()
    );
    println!("{:.3} ms/frame", median * 1e3);
    Ok(())
}

/// `textura info`.
pub fn info(a: &InfoArgs) -> Result<()> {
    let mut limits = Limits::default();
    if let Some(m) = a.max_image_size {
        limits.max_width = m;
        limits.max_height = m;
        limits.max_alloc = (m as u64 * m as u64 * 16).max(limits.max_alloc);
    }
    let l = texture::load_image(
        &a.image,
        &LoadOptions {
            limits,
            ..LoadOptions::default()
        },
    )?;
    let (w, h) = (l.image.width(), l.image.height());
    println!("{}: {w}x{h}, {:?} texels", a.image.display(), l.encoding);
    let n = mipmap::level_count(w, h);
    println!("mipmap levels: {n}");
    let mut total = 0u64;
    for k in 0..n {
        let (lw, lh) = mipmap::level_size(w, h, k);
        total += lw as u64 * lh as u64;
        println!("  level {k}: {lw}x{lh}");
    }
    println!(
        "texels in the full chain: {total} ({:.4} x level 0)",
        total as f64 / (w as f64 * h as f64)
    );
    Ok(())
}

/// `textura mipmaps`.
pub fn mipmaps(a: &MipmapsArgs) -> Result<()> {
    let l = texture::load_image(
        &a.image,
        &LoadOptions {
            srgb: a.srgb,
            ..LoadOptions::default()
        },
    )?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("{}: cannot create the folder", a.out.display()))?;
    let levels = mipmap::generate(l.image, l.encoding);
    for (k, img) in levels.iter().enumerate() {
        let p = a.out.join(format!("level{k}.png"));
        texture::save_png(&p, img, l.encoding)?;
        println!("{}: {}x{}", p.display(), img.width(), img.height());
    }
    if levels.is_empty() {
        bail!("no levels");
    }
    Ok(())
}
