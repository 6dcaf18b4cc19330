//! `textura envmap`: an environment map converted from one layout to another
//! ([`textura::environment::EnvMap::convert`]), 8-bit or HDR.

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use textura::environment::{self, Layout};
use textura::texture::LoadOptions;

/// `textura envmap`.
#[derive(Args, Debug)]
pub struct EnvmapArgs {
    /// The input: an image, or for a cube map a cross image or a folder of px nx py ny pz nz.
    input: PathBuf,
    /// The input's layout: cube | sphere_map | latlong | paraboloid.
    #[arg(long, value_parser = crate::named::<Layout>)]
    from: Layout,
    /// The output's layout.
    #[arg(long, value_parser = crate::named::<Layout>)]
    to: Layout,
    /// The edge of a cube face, of the sphere map, of each paraboloid half, or the width of a
    /// lat-long map (default: about as many texels as the input has).
    #[arg(long)]
    size: Option<u32>,
    /// The output: .png (8-bit), .exr or .hdr (float); a cube map as a cross image with such
    /// a name, or as six files in the folder named.
    #[arg(short, long)]
    out: PathBuf,
}

/// `textura envmap`.
pub fn run(a: &EnvmapArgs) -> Result<()> {
    for (flag, l) in [("--from", a.from), ("--to", a.to)] {
        if !l.is_environment() {
            bail!("{flag} 2d: not an environment layout (use cube, sphere_map, latlong or paraboloid)");
        }
    }
    crate::not_an_input(&a.out, [a.input.as_path()])?;
    let src = environment::io::load(&a.input, a.from, &LoadOptions::default())?;
    let size = a.size.unwrap_or_else(|| same_texels(&src, a.to));
    let out = src.convert(a.to, size)?;
    environment::io::save(&a.out, &out)?;
    let i = &out.images()[0];
    println!(
        "{}: {} {}x{}{}",
        a.out.display(),
        textura::Named::name(a.to),
        i.width(),
        i.height(),
        if out.images().len() == 6 {
            " x 6 faces"
        } else {
            ""
        }
    );
    Ok(())
}

/// A size for `to` with about as many texels as `src` has.
fn same_texels(src: &environment::EnvMap, to: Layout) -> u32 {
    let n: u64 = src
        .images()
        .iter()
        .map(|i| i.width() as u64 * i.height() as u64)
        .sum();
    // Texels of a map of size s: cube 6 s², sphere map s², paraboloid 2 s², lat-long s²/2.
    let per = match to {
        Layout::Cube => 6.0,
        Layout::Paraboloid => 2.0,
        Layout::LatLong => 0.5,
        _ => 1.0,
    };
    ((n as f64 / per).sqrt().round() as u32).clamp(2, environment::convert::MAX_SIZE)
}
