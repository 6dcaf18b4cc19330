//! Textures: images, their mipmap chains, cube maps, where texels come from.
//!
//! A [`Texture`] is GL's texture object: a target (1D, 2D, cube), a base internal format,
//! an encoding, and for each face a chain of levels, plus BASE_LEVEL and MAX_LEVEL. It knows
//! nothing of triangles; the [`crate::sampler`] reads it.

pub mod bump;
pub mod cube;
pub mod format;
pub mod image;
pub mod io;
pub mod mipmap;
pub mod procedural;
pub mod source;
pub mod srgb;
pub mod stochastic;
pub mod tiling;
pub mod wang;

pub use cube::CubeFace;
pub use format::{BaseFormat, Encoding};
pub use image::Image;
pub use io::{
    decode_image, load_image, probe_image, save_exr, save_hdr, save_image, save_png, FileKind,
    Limits, LoadOptions, Probe,
};
pub use source::{load_texture, Source};

use crate::error::{Error, Result};

/// The texture target: how many coordinates address it (GL_TEXTURE_1D, _2D, _CUBE_MAP).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Target {
    /// A row of texels addressed by `s` alone (height 1; `t` is ignored).
    Texture1D,
    /// A rectangle of texels addressed by `(s, t)`.
    Texture2D,
    /// Six square faces addressed by a direction (section 8.13).
    CubeMap,
}

/// Why a texture cannot be sampled with a given filter (section 8.17).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Incomplete {
    /// What is missing or wrong, in words (`level 3 is 4x4, expected 2x2`).
    pub reason: String,
}

impl std::fmt::Display for Incomplete {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "texture is incomplete ({}); GL samples it as (0,0,0,1) and fixed-function texturing is disabled on its unit",
            self.reason
        )
    }
}

/// A texture object: levels per face, their format and the level range (GL's texture state).
#[derive(Clone, Debug)]
pub struct Texture {
    target: Target,
    base_format: BaseFormat,
    encoding: Encoding,
    /// One chain per face (1 for 1D/2D, 6 for a cube map in [`CubeFace`] order), level 0 first.
    faces: Vec<Vec<Image>>,
    base_level: u32,
    max_level: u32,
    /// How lookups tile the plane (None: GL's own wrap modes).
    tiling: Option<std::sync::Arc<Tiling>>,
    /// Copies of the levels the sampler derives on first use ([`Texture::derived_levels`]:
    /// the bordered faces of a seamless cube map, `sampler::filter::bordered_levels`),
    /// dropped when the levels change ([`Texture::generate_mipmaps`]).
    derived: Cached<Option<Vec<Image>>>,
}

/// A value derived from the data around it and kept once made (a decoded copy of an image, the
/// bordered faces of a cube map): a cache, not part of that data's value. It is equal to any
/// other, and a clone starts empty (the clone's owner may change the data).
#[derive(Debug)]
pub(crate) struct Cached<T>(std::sync::OnceLock<T>);

impl<T> Cached<T> {
    /// The kept value, made by `make` on the first call.
    #[inline(always)]
    pub(crate) fn get_or_init(&self, make: impl FnOnce() -> T) -> &T {
        self.0.get_or_init(make)
    }
}

impl<T> Default for Cached<T> {
    fn default() -> Self {
        Cached(std::sync::OnceLock::new())
    }
}

impl<T> Clone for Cached<T> {
    fn clone(&self) -> Self {
        Cached::default()
    }
}

impl<T> PartialEq for Cached<T> {
    fn eq(&self, _: &Cached<T>) -> bool {
        true
    }
}

/// A texture that tiles the plane without visible repetition: what its levels hold and how a
/// lookup reads them (`[[texture]] tiling`; the sampler does the lookups, [`crate::sampler`]).
/// Both tile with REPEAT whatever the wrap modes say, and both are deterministic.
#[derive(Clone, Debug, PartialEq)]
pub enum Tiling {
    /// Histogram-preserving blending of three offset lookups on a triangle grid
    /// ([`stochastic`]): the levels are the Gaussianised exemplar, the histograms map back.
    Stochastic {
        /// The inverse transformations, per level.
        histograms: stochastic::Histograms,
        /// The seed of the grid's offsets.
        seed: u32,
    },
    /// Wang tiles ([`wang`]): the levels are the 4 x 4 atlas.
    Wang {
        /// Which tile each cell takes.
        layout: wang::Layout,
        /// Cells per unit of `s` and of `t`: the exemplar's size over the tile's, so that a
        /// texel covers as much of the plane as one of the exemplar under REPEAT.
        cells: (f32, f32),
    },
}

crate::names::named!(TilingMode, "tiling", {
    Repeat => "repeat",
    Stochastic => "stochastic",
    Wang => "wang",
});

/// The `tiling` key's values: GL's REPEAT (the default) or one of the [`Tiling`]s.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum TilingMode {
    /// The wrap modes as GL has them.
    #[default]
    Repeat,
    /// [`Tiling::Stochastic`].
    Stochastic,
    /// [`Tiling::Wang`].
    Wang,
}

impl Texture {
    /// A 2D texture with the given levels (level 0 first; one level is fine).
    ///
    /// The levels are taken as they are: sizes are not checked here, because GL lets a
    /// texture be incomplete. [`Texture::completeness`] tells whether a filter can use them.
    pub fn new_2d(levels: Vec<Image>, base_format: BaseFormat, encoding: Encoding) -> Result<Self> {
        if levels.is_empty() {
            return Err(Error::invalid("levels", "a texture needs at least level 0"));
        }
        let levels = levels.into_iter().map(|l| l.encoded(encoding)).collect();
        Ok(Texture {
            target: Target::Texture2D,
            base_format,
            encoding,
            faces: vec![levels],
            base_level: 0,
            max_level: 1000,
            tiling: None,
            derived: Cached::default(),
        })
    }

    /// A 2D texture that tiles without repetition, built from `exemplar` (level 0, in the
    /// texture's base format already) by `mode` with `seed`: for `stochastic`, the
    /// Gaussianised exemplar (8-bit) and its histograms; for `wang`, the atlas of 16 Wang tiles
    /// quilted from it (in `encoding`). `mipmaps` gives the levels a mipmapping filter needs.
    /// [`TilingMode::Repeat`] gives the plain texture.
    pub fn tiled(
        exemplar: Image,
        base_format: BaseFormat,
        encoding: Encoding,
        mipmaps: bool,
        mode: TilingMode,
        seed: u32,
    ) -> Result<Self> {
        let chain = |img: Image, enc| {
            if mipmaps {
                mipmap::generate(img, enc)
            } else {
                vec![img.encoded(enc)]
            }
        };
        match mode {
            TilingMode::Repeat => Texture::new_2d(chain(exemplar, encoding), base_format, encoding),
            TilingMode::Stochastic => {
                let (levels, histograms) = stochastic::prepare(exemplar, encoding, mipmaps)?;
                let mut t = Texture::new_2d(levels, base_format, Encoding::Unorm8)?;
                t.tiling = Some(std::sync::Arc::new(Tiling::Stochastic { histograms, seed }));
                Ok(t)
            }
            TilingMode::Wang => {
                let (atlas, sz) = wang::atlas(&exemplar, seed)?;
                let cells = (
                    exemplar.width() as f32 / sz.tile as f32,
                    exemplar.height() as f32 / sz.tile as f32,
                );
                let mut t = Texture::new_2d(chain(atlas, encoding), base_format, encoding)?;
                let layout = wang::Layout { seed };
                t.tiling = Some(std::sync::Arc::new(Tiling::Wang { layout, cells }));
                Ok(t)
            }
        }
    }

    /// How lookups tile the plane: None for GL's wrap modes.
    #[must_use]
    pub fn tiling(&self) -> Option<&Tiling> {
        self.tiling.as_deref()
    }

    /// The encoding of what lookups return: the levels' own, except for a stochastic texture,
    /// whose Gaussianised levels map back to its exemplar's colours.
    #[must_use]
    pub fn values_encoding(&self) -> Encoding {
        match self.tiling() {
            Some(Tiling::Stochastic { histograms, .. }) => histograms.encoding(),
            _ => self.encoding,
        }
    }

    /// A 1D texture from the levels of a row of texels (each level has height 1).
    pub fn new_1d(levels: Vec<Image>, base_format: BaseFormat, encoding: Encoding) -> Result<Self> {
        if let Some((l, img)) = levels.iter().enumerate().find(|(_, i)| i.height() != 1) {
            return Err(Error::invalid(
                format!("levels[{l}]"),
                format!("a 1D texture level has height 1, got {}", img.height()),
            ));
        }
        let mut t = Texture::new_2d(levels, base_format, encoding)?;
        t.target = Target::Texture1D;
        Ok(t)
    }

    /// A cube map from six chains in the order +X, -X, +Y, -Y, +Z, -Z.
    /// The faces of each level must be square and of one size (cube completeness, 8.17).
    pub fn new_cube(
        faces: [Vec<Image>; 6],
        base_format: BaseFormat,
        encoding: Encoding,
    ) -> Result<Self> {
        let size = faces[0].first().map(|i| (i.width(), i.height()));
        for (f, chain) in faces.iter().enumerate() {
            let name = CubeFace::ALL[f].name();
            let Some(l0) = chain.first() else {
                return Err(Error::invalid(
                    format!("cube face {name}"),
                    "has no level 0",
                ));
            };
            if l0.width() != l0.height() {
                return Err(Error::invalid(
                    format!("cube face {name}"),
                    format!(
                        "is {}x{}; cube faces must be square",
                        l0.width(),
                        l0.height()
                    ),
                ));
            }
            if Some((l0.width(), l0.height())) != size {
                return Err(Error::invalid(
                    format!("cube face {name}"),
                    "differs in size from face +x; all six faces must be the same size",
                ));
            }
        }
        let faces: Vec<Vec<Image>> = faces
            .into_iter()
            .map(|chain| chain.into_iter().map(|l| l.encoded(encoding)).collect())
            .collect();
        Ok(Texture {
            target: Target::CubeMap,
            base_format,
            encoding,
            faces,
            base_level: 0,
            max_level: 1000,
            tiling: None,
            derived: Cached::default(),
        })
    }

    /// A 2D texture from one image, with its full mipmap chain generated (section 8.14.4).
    pub fn with_mipmaps(base: Image, base_format: BaseFormat, encoding: Encoding) -> Result<Self> {
        Texture::new_2d(mipmap::generate(base, encoding), base_format, encoding)
    }

    /// Replaces levels `base_level+1 ..` of every face by generated ones (glGenerateMipmap).
    pub fn generate_mipmaps(&mut self) {
        self.derived = Cached::default();
        let enc = self.encoding;
        let base = self.base_level as usize;
        for chain in &mut self.faces {
            if base >= chain.len() {
                continue;
            }
            chain.truncate(base + 1);
            let mut rest = mipmap::generate(chain[base].clone(), enc);
            chain.extend(rest.drain(1..).map(|l| l.encoded(enc)));
        }
    }

    /// Sets GL's TEXTURE_BASE_LEVEL and TEXTURE_MAX_LEVEL (defaults 0 and 1000).
    pub fn set_level_range(&mut self, base_level: u32, max_level: u32) {
        self.base_level = base_level;
        self.max_level = max_level;
    }

    /// The target.
    #[must_use]
    pub fn target(&self) -> Target {
        self.target
    }

    /// The base internal format.
    #[must_use]
    pub fn base_format(&self) -> BaseFormat {
        self.base_format
    }

    /// The texel encoding.
    #[must_use]
    pub fn encoding(&self) -> Encoding {
        self.encoding
    }

    /// TEXTURE_BASE_LEVEL.
    #[must_use]
    pub fn base_level(&self) -> u32 {
        self.base_level
    }

    /// TEXTURE_MAX_LEVEL.
    #[must_use]
    pub fn max_level(&self) -> u32 {
        self.max_level
    }

    /// The levels of face `face` (0 for 1D/2D textures), level 0 first.
    #[must_use]
    pub fn levels(&self, face: usize) -> &[Image] {
        &self.faces[face]
    }

    /// The sampler's derived copies of the levels: `derive`'s result, computed on the
    /// first call and kept until the levels change (one kind of copy per texture: the
    /// sampler derives only the bordered faces of cube maps).
    pub(crate) fn derived_levels(
        &self,
        derive: impl FnOnce(&Texture) -> Option<Vec<Image>>,
    ) -> Option<&[Image]> {
        self.derived.get_or_init(|| derive(self)).as_deref()
    }

    /// Number of faces (1 or 6).
    #[must_use]
    pub fn face_count(&self) -> usize {
        self.faces.len()
    }

    /// Level `level` of face `face`, if present.
    #[must_use]
    pub fn level(&self, face: usize, level: u32) -> Option<&Image> {
        self.faces.get(face)?.get(level as usize)
    }

    /// `q`, the last level a mipmap filter may use: `min(p, max_level)` with
    /// `p = floor(log2(maxsize)) + base_level` (section 8.14.3). `None` without a base level.
    #[must_use]
    pub fn last_level(&self) -> Option<u32> {
        let b = self.level(0, self.base_level)?;
        let p = mipmap::level_count(b.width(), b.height()) - 1 + self.base_level;
        Some(p.min(self.max_level))
    }

    /// GL's completeness rule (section 8.17) for a filter that does (`needs_mipmaps`) or does
    /// not use mipmaps: the base level must exist, and with mipmaps every level from
    /// base to `q` must exist with the size the sequence prescribes, and base <= max.
    pub fn completeness(&self, needs_mipmaps: bool) -> Result<(), Incomplete> {
        let fail = |reason: String| Err(Incomplete { reason });
        let Some(base) = self.level(0, self.base_level) else {
            return fail(format!("BASE_LEVEL {} has no image", self.base_level));
        };
        if !needs_mipmaps {
            return Ok(());
        }
        if self.base_level > self.max_level {
            return fail(format!(
                "BASE_LEVEL {} is above MAX_LEVEL {}",
                self.base_level, self.max_level
            ));
        }
        let q = self.last_level().unwrap_or(self.base_level);
        for (f, chain) in self.faces.iter().enumerate() {
            for level in self.base_level..=q {
                let want = mipmap::level_size(base.width(), base.height(), level - self.base_level);
                let face = if self.faces.len() == 6 {
                    format!("face {} ", CubeFace::ALL[f].name())
                } else {
                    String::new()
                };
                match chain.get(level as usize) {
                    None => {
                        return fail(format!(
                            "{face}level {level} is missing; the filter needs levels {}..={q}",
                            self.base_level
                        ))
                    }
                    Some(img) if (img.width(), img.height()) != want => {
                        return fail(format!(
                            "{face}level {level} is {}x{}, expected {}x{}",
                            img.width(),
                            img.height(),
                            want.0,
                            want.1
                        ))
                    }
                    Some(_) => {}
                }
            }
        }
        Ok(())
    }

    /// Texels held by all levels of all faces.
    #[must_use]
    pub fn texel_count(&self) -> usize {
        self.faces.iter().flatten().map(Image::len).sum()
    }

    /// Bytes of texel storage held by all levels of all faces.
    #[must_use]
    pub fn byte_size(&self) -> usize {
        self.faces.iter().flatten().map(Image::byte_size).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec4;

    fn img(w: u32, h: u32) -> Image {
        Image::filled(w, h, Vec4::ONE).unwrap()
    }

    #[test]
    fn a_full_chain_is_complete() {
        let t = Texture::with_mipmaps(img(37, 10), BaseFormat::Rgba, Encoding::Unorm8).unwrap();
        assert_eq!(t.completeness(true), Ok(()));
        assert_eq!(t.last_level(), Some(5));
    }

    #[test]
    fn a_missing_or_wrong_level_is_incomplete() {
        let t = Texture::new_2d(
            vec![img(8, 8), img(4, 4)],
            BaseFormat::Rgba,
            Encoding::Unorm8,
        )
        .unwrap();
        assert!(t.completeness(false).is_ok());
        let e = t.completeness(true).unwrap_err();
        assert!(e.reason.contains("level 2 is missing"), "{}", e.reason);
        let t = Texture::new_2d(
            vec![img(8, 8), img(4, 4), img(3, 2), img(1, 1)],
            BaseFormat::Rgba,
            Encoding::Unorm8,
        )
        .unwrap();
        let e = t.completeness(true).unwrap_err();
        assert!(
            e.reason.contains("level 2 is 3x2, expected 2x2"),
            "{}",
            e.reason
        );
    }

    #[test]
    fn max_level_limits_what_is_needed() {
        let mut t = Texture::new_2d(
            vec![img(8, 8), img(4, 4)],
            BaseFormat::Rgba,
            Encoding::Unorm8,
        )
        .unwrap();
        t.set_level_range(0, 1);
        assert_eq!(t.completeness(true), Ok(()));
        t.set_level_range(1, 0);
        assert!(t.completeness(true).is_err());
        t.set_level_range(1, 1000);
        // base level 1 (4x4) needs 2x2 and 1x1 as levels 2 and 3.
        assert!(t.completeness(true).unwrap_err().reason.contains("level 2"));
    }
}
