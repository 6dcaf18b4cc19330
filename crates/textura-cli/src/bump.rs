//! `textura bump`: a height image as a tangent-space normal map (PNG) or as its gradient
//! `(B_u, B_v)` (OpenEXR, unencoded floats).

use std::path::PathBuf;

use anyhow::{bail, Result};
use clap::Args;
use textura::texture::{self, bump, Encoding, LoadOptions};

/// `textura bump`.
#[derive(Args, Debug)]
pub struct BumpArgs {
    /// The height image (its red channel, or luminance, is the height in [0, 1]).
    height: PathBuf,
    /// The output: a normal map (.png), or with --gradient the gradient (.exr).
    #[arg(short, long)]
    out: PathBuf,
    /// The displacement of a height of 1, in units of the texture's width.
    #[arg(long, default_value_t = 0.05)]
    scale: f32,
    /// Write the two-channel gradient (B_u, B_v) instead of a normal map.
    #[arg(long)]
    gradient: bool,
}

/// `textura bump`.
pub fn run(a: &BumpArgs) -> Result<()> {
    if !a.scale.is_finite() {
        bail!("--scale {}: not a finite number", a.scale);
    }
    crate::not_an_input(&a.out, [a.height.as_path()])?;
    let h = texture::load_image(&a.height, &LoadOptions::default())?.image;
    let exr = a
        .out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    if a.gradient {
        if !exr {
            bail!(
                "{}: the gradient is written as OpenEXR (give a .exr name)",
                a.out.display()
            );
        }
        texture::save_exr(&a.out, &bump::gradient(&h, a.scale)?)?;
    } else {
        texture::save_png(&a.out, &bump::normal_map(&h, a.scale)?, Encoding::Unorm8)?;
    }
    println!("{}: {}x{}", a.out.display(), h.width(), h.height());
    Ok(())
}
