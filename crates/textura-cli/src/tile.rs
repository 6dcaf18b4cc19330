//! `textura tile`: how visible a texture's wrap seams and repetition are, and making it
//! tileable ([`textura::texture::tiling`]).

use std::path::PathBuf;

use anyhow::Result;
use clap::{Args, Subcommand};
use textura::texture::tiling::{self, TileMethod};
use textura::texture::{load_image, save_image, LoadOptions};

/// `textura tile`.
#[derive(Subcommand, Debug)]
pub enum TileCommand {
    /// Report the seam ratios (1 = as smooth as the image next to the seam) and how visible
    /// the repetition is.
    Check(CheckArgs),
    /// Make a texture tileable.
    Make(MakeArgs),
    /// Quilt the 16 Wang tiles of an exemplar into their 4 x 4 atlas (what `tiling = "wang"`
    /// samples), to look at.
    Wang(WangArgs),
}

/// `textura tile wang`.
#[derive(Args, Debug)]
pub struct WangArgs {
    /// The exemplar.
    image: PathBuf,
    /// The atlas (.png, .exr or .hdr).
    #[arg(short, long)]
    out: PathBuf,
    /// The seed of the quilting (a texture's `tiling_seed`).
    #[arg(long, default_value_t = 0)]
    seed: u32,
}

/// `textura tile check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// The image.
    image: PathBuf,
}

/// `textura tile make`.
#[derive(Args, Debug)]
pub struct MakeArgs {
    /// The image.
    image: PathBuf,
    /// The output (.png, .exr or .hdr).
    #[arg(short, long)]
    out: PathBuf,
    /// blend (offset by half, cross-fade the old seams), mirror (2w x 2h, mirrored copies),
    /// poisson (gradient-domain correction of the wraps) or quilt (re-synthesis by image
    /// quilting, whose output wraps).
    #[arg(long, default_value = "blend", value_parser = crate::named::<TileMethod>)]
    method: TileMethod,
    /// For `quilt`: the output's size (default the input's shorter side), rounded to the nearest
    /// whole number of patch steps.
    #[arg(long)]
    size: Option<u32>,
}

/// `textura tile`.
pub fn run(c: &TileCommand) -> Result<()> {
    match c {
        TileCommand::Check(a) => {
            let img = load_image(&a.image, &LoadOptions::default())?.image;
            let s = tiling::seams(&img);
            println!(
                "{}: {}x{}\nseam ratio: left/right {:.3}, top/bottom {:.3} (1 = as smooth as next to it)\nrepetition: {:.2} (autocorrelation one period on, over a few texels off)",
                a.image.display(),
                img.width(),
                img.height(),
                s.horizontal,
                s.vertical,
                tiling::repetition(&img)
            );
        }
        TileCommand::Make(a) => {
            crate::not_an_input(&a.out, [a.image.as_path()])?;
            let l = load_image(&a.image, &LoadOptions::default())?;
            let made = match (a.method, a.size) {
                (TileMethod::Quilt, Some(size)) => tiling::quilt(&l.image, size, 1)?,
                (_, Some(_)) => {
                    anyhow::bail!("--size is for --method quilt (the others keep the input's size)")
                }
                _ => tiling::make_tileable(&l.image, a.method)?,
            };
            save_image(&a.out, &made, l.encoding)?;
            let s = tiling::seams(&made);
            println!(
                "{}: {}x{} by {}, seam ratio {:.3}",
                a.out.display(),
                made.width(),
                made.height(),
                textura::Named::name(a.method),
                s.ratio()
            );
        }
        TileCommand::Wang(a) => {
            crate::not_an_input(&a.out, [a.image.as_path()])?;
            let l = load_image(&a.image, &LoadOptions::default())?;
            let (atlas, sz) = textura::texture::wang::atlas(&l.image, a.seed)?;
            save_image(&a.out, &atlas, l.encoding)?;
            println!(
                "{}: 16 Wang tiles of {t}x{t} in a 4 x 4 atlas ({}x{}), guard band {} texels",
                a.out.display(),
                atlas.width(),
                atlas.height(),
                sz.guard,
                t = sz.tile
            );
        }
    }
    Ok(())
}
