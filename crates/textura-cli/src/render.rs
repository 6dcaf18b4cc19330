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
    /// The scene file (TOML), or a mesh file (.obj, .gltf, .glb) to show on its own, framed
    /// by a camera (or its own) and lit by a headlight.
    scene: PathBuf,
    /// Output PNG (written through a temporary file, so a failure leaves nothing behind).
    #[arg(short, long)]
    out: PathBuf,
    /// Override a scalar of the scene: --set output.width=1024 --set object.0.shading=phong
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Worker threads, 1 to 256 (default: all cores). The image is the same for any count.
    #[arg(long, value_parser = crate::threads())]
    threads: Option<u16>,
    /// The most memory the scene may make textura allocate (textures, meshes, copies,
    /// output), checked before allocating: bytes, or with K, M, G (default 4G).
    #[arg(long, value_parser = crate::bytes, value_name = "SIZE")]
    max_memory: Option<u64>,
    /// Render once per value of one key, side by side in a captioned strip:
    /// --sweep texture.0.min_filter=nearest,linear,linear_mipmap_linear
    #[arg(long, value_name = "KEY=V1,V2,...")]
    sweep: Option<String>,
}

/// `textura bench render`.
#[derive(Args, Debug)]
pub struct BenchRenderArgs {
    /// The scene file.
    scene: PathBuf,
    /// Frames to time after one warm-up frame (1 to 100000).
    #[arg(long, default_value_t = 20, value_parser = crate::count())]
    frames: u32,
    /// Worker threads, 1 to 256 (default: all cores).
    #[arg(long, value_parser = crate::threads())]
    threads: Option<u16>,
    /// Scene overrides, as for render.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// The scene's memory budget, as for render.
    #[arg(long, value_parser = crate::bytes, value_name = "SIZE")]
    max_memory: Option<u64>,
}

/// `textura export-gl`.
#[derive(Args, Debug)]
pub struct ExportGlArgs {
    /// The scene file (or a mesh file, as for render).
    scene: PathBuf,
    /// The C program to write.
    #[arg(short, long)]
    out: PathBuf,
    /// Scene overrides, as for render.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// The scene's memory budget, as for render.
    #[arg(long, value_parser = crate::bytes, value_name = "SIZE")]
    max_memory: Option<u64>,
}

/// `textura info`.
#[derive(Args, Debug)]
pub struct InfoArgs {
    /// An image file.
    image: PathBuf,
    /// Accept headers declaring up to this many texels on a side (default 16384; only the
    /// header is read, so any size is safe to ask about).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..))]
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

pub(crate) fn pool(threads: Option<u16>) -> Result<rayon::ThreadPool> {
    Ok(rayon::ThreadPoolBuilder::new()
        .num_threads(threads.map_or(0, usize::from))
        .build()?)
}

/// A scene file, or a mesh file shown on its own (by its extension: .obj, .gltf, .glb).
fn load(path: &Path, set: &[String], budget: &scene::Budget) -> Result<scene::Prepared> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    Ok(match ext.as_str() {
        "obj" | "gltf" | "glb" => scene::load_mesh(path, set, budget)?,
        _ => scene::load_with(path, set, budget)?,
    })
}

pub(crate) fn render_to(
    scene_path: &Path,
    out: &Path,
    set: &[String],
    budget: &scene::Budget,
) -> Result<Vec<textura::Warning>> {
    let prepared = load(scene_path, set, budget)?;
    crate::not_an_input(out, prepared.inputs.iter().map(|p| p.as_path()))?;
    let (fb, warnings) = prepared.render()?;
    fb.save(out, prepared.alpha, prepared.exposure)?;
    Ok(warnings)
}

/// `textura render --sweep`: one render per value, into a captioned strip.
fn sweep(a: &RenderArgs, spec: &str) -> Result<()> {
    let (key, values) = spec
        .split_once('=')
        .filter(|(k, v)| !k.trim().is_empty() && !v.trim().is_empty())
        .ok_or_else(|| anyhow::anyhow!("--sweep {spec}: expected KEY=V1,V2,..."))?;
    let budget = crate::budget(a.max_memory);
    let mut images = Vec::new();
    for v in values.split(',').map(str::trim) {
        let mut set = a.set.clone();
        set.push(format!("{key}={v}"));
        let prepared = load(&a.scene, &set, &budget)?;
        crate::not_an_input(&a.out, prepared.inputs.iter().map(|p| p.as_path()))?;
        let (fb, warnings) = pool(a.threads)?.install(|| prepared.render())?;
        for w in warnings {
            eprintln!("warning: {key}={v}: {w}");
        }
        let rgba = fb.to_top_down_rgba();
        let img = image::RgbaImage::from_raw(fb.width(), fb.height(), rgba)
            .ok_or_else(|| anyhow::anyhow!("a framebuffer of the wrong size"))?;
        images.push((
            format!("{}={v}", key.rsplit('.').next().unwrap_or(key)),
            img,
        ));
    }
    let mut s = crate::strip::strip(&images)?;
    s.pixels_mut().for_each(|p| p[3] = 255);
    let (w, h) = s.dimensions();
    let bytes = s.into_raw();
    textura::texture::io::write_atomically(&a.out, |wr| {
        textura::texture::io::encode_png(wr, w, h, &bytes)
    })?;
    Ok(())
}

/// `textura render`.
pub fn render(a: &RenderArgs) -> Result<()> {
    if let Some(spec) = &a.sweep {
        return sweep(a, spec);
    }
    let warnings = pool(a.threads)?
        .install(|| render_to(&a.scene, &a.out, &a.set, &crate::budget(a.max_memory)))?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    Ok(())
}

/// `textura bench render`: median frame time, file loading excluded.
pub fn bench_render(a: &BenchRenderArgs) -> Result<()> {
    let prepared = load(&a.scene, &a.set, &crate::budget(a.max_memory))?;
    let pool = pool(a.threads)?;
    let threads = pool.current_num_threads();
    let mut times = pool.install(|| -> Result<Vec<f64>> {
        // One framebuffer for every frame, cleared and drawn each time (glClear + draw +
        // glFinish, what the llvmpipe comparison times); the warm-up allocates it.
        let (mut fb, _) = prepared.render()?;
        let mut t = Vec::with_capacity(a.frames as usize);
        for _ in 0..a.frames {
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

/// `textura export-gl`: the scene as a C program drawing it with legacy OpenGL (OSMesa).
pub fn export_gl(a: &ExportGlArgs) -> Result<()> {
    let prepared = load(&a.scene, &a.set, &crate::budget(a.max_memory))?;
    crate::not_an_input(&a.out, prepared.inputs.iter().map(|p| p.as_path()))?;
    let title = a.scene.display().to_string();
    let c = scene::export_gl::export_gl(&prepared, &title)
        .map_err(|e| anyhow::anyhow!("{}: cannot export to GL: {e}", a.scene.display()))?;
    textura::texture::io::write_atomically(&a.out, |w| w.write_all(c.as_bytes()))?;
    println!(
        "{}: {}x{}, {} KiB of C (cc -O2 {} -o scene -lOSMesa -lGL)",
        a.out.display(),
        prepared.width,
        prepared.height,
        c.len() / 1024,
        a.out.display()
    );
    Ok(())
}

/// `textura info`: from the file's header alone, so a huge declared size costs nothing.
pub fn info(a: &InfoArgs) -> Result<()> {
    let mut limits = Limits::default();
    if let Some(m) = a.max_image_size {
        // Only the sides: the header is all that is read, whatever size it declares.
        limits.max_width = m;
        limits.max_height = m;
        limits.max_alloc = u64::MAX;
    }
    let p = texture::probe_image(
        &a.image,
        &LoadOptions {
            limits,
            ..LoadOptions::default()
        },
    )?;
    let (w, h) = (p.width, p.height);
    println!("{}: {w}x{h}, {:?} texels", a.image.display(), p.encoding);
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
    let paths: Vec<PathBuf> = (0..levels.len())
        .map(|k| a.out.join(format!("level{k}.png")))
        .collect();
    for p in &paths {
        crate::not_an_input(p, [a.image.as_path()])?;
    }
    // All the levels or none: a failure part-way removes the levels already written.
    for (k, (img, p)) in levels.iter().zip(&paths).enumerate() {
        if let Err(e) = texture::save_png(p, img, l.encoding) {
            for q in &paths[..k] {
                let _ = std::fs::remove_file(q);
            }
            return Err(e.into());
        }
    }
    for (img, p) in levels.iter().zip(&paths) {
        println!("{}: {}x{}", p.display(), img.width(), img.height());
    }
    if levels.is_empty() {
        bail!("no levels");
    }
    Ok(())
}
