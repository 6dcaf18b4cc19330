//! Building a [`Texture`] from files: one image, explicit mipmap levels, or six cube faces.
//! The scene loader and the command line both come through here.

use std::path::PathBuf;

use super::io::{load_image, LoadOptions, Loaded};
use super::{mipmap, Texture};
use crate::error::{Error, Result};

/// Where a texture's texels come from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// Level 0 from one file.
    Image(PathBuf),
    /// Every level from its own file, level 0 first.
    Levels(Vec<PathBuf>),
    /// Six faces in the order +X, -X, +Y, -Y, +Z, -Z.
    Cube([PathBuf; 6]),
}

/// Loads a texture. With `mipmaps` set, levels below a single given level are generated
/// (for `Source::Levels` the files given are kept as they are, complete or not).
/// All files must agree in encoding.
pub fn load_texture(source: &Source, opts: &LoadOptions, mipmaps: bool) -> Result<Texture> {
    let chain = |first: Loaded| {
        if mipmaps {
            mipmap::generate(first.image, first.encoding)
        } else {
            vec![first.image]
        }
    };
    match source {
        Source::Image(p) => {
            let l = load_image(p, opts)?;
            let (f, e) = (l.base_format, l.encoding);
            Texture::new_2d(chain(l), f, e)
        }
        Source::Levels(paths) => {
            if paths.is_empty() {
                return Err(Error::invalid("levels", "no files given"));
            }
            let loaded = paths
                .iter()
                .map(|p| load_image(p, opts))
                .collect::<Result<Vec<_>>>()?;
            let (f, e) = (loaded[0].base_format, loaded[0].encoding);
            if let Some(k) = loaded.iter().position(|l| l.encoding != e) {
                return Err(Error::invalid(
                    format!("levels[{k}] ({})", paths[k].display()),
                    "differs in encoding (8-bit vs float) from level 0",
                ));
            }
            Texture::new_2d(loaded.into_iter().map(|l| l.image).collect(), f, e)
        }
        Source::Cube(paths) => {
            let loaded = paths
                .iter()
                .map(|p| load_image(p, opts))
                .collect::<Result<Vec<_>>>()?;
            // The cube takes the format and encoding of its +X face.
            let (f, e) = (loaded[0].base_format, loaded[0].encoding);
            let faces: Vec<_> = loaded.into_iter().map(chain).collect();
            let faces: [Vec<_>; 6] = faces
                .try_into()
                .map_err(|_| Error::invalid("cube", "needs six faces"))?;
            Texture::new_cube(faces, f, e)
        }
    }
}
