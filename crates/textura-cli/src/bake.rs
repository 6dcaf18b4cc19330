//! `textura bake`: a scene's light maps ([`textura::scene::Prepared::bake`]), one float image
//! per object.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Result};
use clap::Args;
use textura::bake::Settings;

/// `textura bake`.
#[derive(Args, Debug)]
pub struct BakeArgs {
    /// The scene.
    scene: PathBuf,
    /// The objects to bake, by name, comma-separated (default: every object with light-map
    /// coordinates, texture coordinate set 1).
    #[arg(long, value_delimiter = ',')]
    objects: Option<Vec<String>>,
    /// The light map's width and height.
    #[arg(long, default_value_t = 256)]
    size: u32,
    /// Paths per texel for the bounced light.
    #[arg(long, default_value_t = 64)]
    samples: u32,
    /// Bounces of diffuse interreflection (0: direct light and shadows only).
    #[arg(long, default_value_t = 2)]
    bounces: u32,
    /// Texels of dilation around the charts.
    #[arg(long, default_value_t = 4)]
    margin: u32,
    /// The output folder: `<name>.exr` per object (float irradiance), or with --png
    /// `<name>.png` (8-bit, irradiance x --png-scale, clamped).
    #[arg(short, long)]
    out: PathBuf,
    /// Write 8-bit PNG instead of EXR.
    #[arg(long)]
    png: bool,
    /// What a PNG stores: irradiance times this (default 1: GL's [0, 1] range).
    #[arg(long, default_value_t = 1.0)]
    png_scale: f32,
    /// Override a scene key (as for render).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Unwrap the objects that have no light-map coordinates (charts by normal direction,
    /// packed into the square) before baking; the maps then go with those coordinates, which
    /// a scene gets with `[[object]] unwrap = true`.
    #[arg(long)]
    unwrap: bool,
    /// Worker threads, 1 to 256 (default: all cores).
    #[arg(long, value_parser = crate::threads())]
    threads: Option<u16>,
}

/// `textura bake`.
pub fn run(a: &BakeArgs) -> Result<()> {
    if !(a.png_scale.is_finite() && a.png_scale > 0.0) {
        bail!("--png-scale {}: not a positive finite number", a.png_scale);
    }
    let mut prepared = textura::scene::load(&a.scene, &a.set)?;
    if a.unwrap {
        for name in prepared.unwrap_missing(a.size) {
            println!("{name}: unwrapped into light-map charts");
        }
    }
    let names = match &a.objects {
        Some(n) => n.clone(),
        None => prepared
            .object_names()
            .into_iter()
            .filter(|n| prepared.has_lightmap_coords(n))
            .collect(),
    };
    if names.is_empty() {
        bail!(
            "{}: no object has light-map coordinates (texture coordinate set 1); name objects with --objects",
            a.scene.display()
        );
    }
    if a.out.exists() && !a.out.is_dir() {
        bail!("{}: exists and is not a folder", a.out.display());
    }
    std::fs::create_dir_all(&a.out)?;
    let set = Settings {
        size: a.size,
        samples: a.samples,
        bounces: a.bounces,
        margin: a.margin,
        ..Settings::default()
    };
    let bar = crate::progress(names.len() as u64 * a.size as u64, "baking");
    let start = Instant::now();
    let pool = crate::render::pool(a.threads)?;
    let baked = pool.install(|| prepared.bake(&names, &set, &|rows| bar.set_position(rows)))?;
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();
    let rays: u64 = baked.iter().map(|(_, b)| b.rays).sum();
    for (name, b) in &baked {
        let path = a
            .out
            .join(format!("{name}.{}", if a.png { "png" } else { "exr" }));
        if a.png {
            let img = textura::texture::Image::from_fn(a.size, a.size, |i, j| {
                let c = b.image.texel(i, j);
                (c.truncate() * a.png_scale).extend(1.0)
            })?;
            textura::texture::save_png(&path, &img, textura::texture::Encoding::Unorm8)?;
        } else {
            textura::texture::save_exr(&path, &b.image)?;
        }
        let texels = b.covered.iter().filter(|c| **c).count();
        println!(
            "{}: {texels} texels in its charts, {} rays",
            path.display(),
            b.rays
        );
    }
    println!(
        "{} light map(s) of {}x{} in {secs:.2} s: {:.2} Mrays/s on {} threads",
        baked.len(),
        a.size,
        a.size,
        rays as f64 / secs / 1e6,
        pool.current_num_threads()
    );
    Ok(())
}
