//! The sampler: from texture coordinates and their screen derivatives to a filtered colour,
//! exactly as GL 4.6 chapter 8 prescribes.
//!
//! 1. [`SamplerState`] is GL's sampler object: wrap modes, filters, LOD range and bias,
//!    border colour, anisotropy, cube seamlessness. Defaults are GL's (Table 23.23).
//! 2. [`SamplerState::bind`] pairs it with a [`Texture`](crate::texture::Texture) once:
//!    completeness is checked (section 8.17), the border colour is converted to the texture's
//!    format, and the kernels for the wrap modes are chosen ("decide once, sample many").
//! 3. [`BoundTexture::sample`] (1D/2D) and [`BoundTexture::sample_cube`] then compute the level
//!    of detail (section 8.14.1, [`lod`]), choose magnification or minification and the level(s)
//!    (8.14.3, 8.15), and filter inside each level (`filter`, 8.14.2).
//!
//! ```
//! use textura::glam::Vec4;
//! use textura::sampler::{Footprint, MinFilter, SamplerState, Wrap};
//! use textura::texture::{BaseFormat, Encoding, Image, Texture};
//!
//! let img = Image::from_fn(2, 1, |i, _| Vec4::splat(i as f32))?;
//! let tex = Texture::new_2d(vec![img], BaseFormat::Rgba, Encoding::Float32)?;
//! let state = SamplerState { min_filter: MinFilter::Linear, wrap_s: Wrap::ClampToEdge, ..SamplerState::default() };
//! let bound = state.bind(&tex)?;
//! // Half-way between the texel centres s = 0.25 and s = 0.75: their average.
//! let c = bound.sample(&Footprint::new(0.5, 0.5, 0.0, 0.0, 0.0, 0.0), 0.0);
//! assert_eq!(c, Vec4::splat(0.5));
//! # Ok::<(), textura::Error>(())
//! ```
//!
//! Texel centres: texel `i` of a level `w` texels wide covers `u in [i, i+1)` with `u = s*w`;
//! NEAREST takes `floor(u)`, LINEAR takes `floor(u - 1/2)` and `frac(u - 1/2)`.
//!
//! Non-finite input never panics nor reads out of bounds: a NaN coordinate samples as 0, an
//! infinite one as +-2^30 texels (clamped before wrapping); NaN derivatives count as an
//! infinite footprint (the coarsest allowed level), as does an infinite derivative.

// The layers, each depending only on those listed before it: the rules (`wrap`, `lod`), the
// scalar level filters (`filter`, the twin of the SIMD arithmetic), the lane types (`lanes`),
// the AVX2 kernels (`simd`, `float8`), the fused lookup of the commonest bindings over them
// (`chain8`, held by the binding), the binding and its reference lookup (`bound`), then the
// eight-lane and batch paths (`batch`) and the explanation (`explain`), which both build on
// the reference lookup. (The spec reference itself, in plain f64, is in the tests.) The
// lookups of tiled textures (`tiling`) are made of the untiled ones of `bound` and `batch`,
// whose `sample` and `sample8` hand them out for a texture with a tiling: the one way back.
mod batch;
mod bound;
#[cfg(target_arch = "x86_64")]
mod chain8;
pub mod explain;
pub(crate) mod filter;
#[cfg(target_arch = "x86_64")]
mod float8;
mod lanes;
pub mod lod;
#[cfg(target_arch = "x86_64")]
mod simd;
mod tiling;
pub mod wrap;

pub(crate) use batch::{Sample8, SampleCube8};
pub use bound::BoundTexture;
pub use explain::Explanation;
#[cfg(target_arch = "x86_64")]
pub(crate) use float8::rgba8_pairs;
pub(crate) use lanes::{Cube8, Lanes8, Rgba8Pairs, Texels8, PAIR_ORDER};
pub use wrap::{clamps_coordinate, wrap};

use glam::{Vec2, Vec4};

use crate::error::{Error, Result};

/// A wrap mode (TEXTURE_WRAP_S/T/R), Table 8.28. Documented with 4 texels (`size = 4`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Wrap {
    /// GL_REPEAT (default): the texture tiles. `s = -0.25 -> 0.75`, `1.25 -> 0.25`.
    #[default]
    Repeat,
    /// GL_MIRRORED_REPEAT: every other tile mirrored. `s = 1.25 -> 0.75`, `-0.25 -> 0.25`.
    MirroredRepeat,
    /// GL_CLAMP_TO_EDGE: edge texels extend outwards. `s = 1.25 -> 1`, `-0.25 -> 0`.
    ClampToEdge,
    /// GL_CLAMP_TO_BORDER: outside is the border colour; LINEAR blends it at the edge.
    ClampToBorder,
    /// GL_MIRROR_CLAMP_TO_EDGE: one mirrored copy around 0, then the edge. `s = -0.25 -> 0.25`, `-1.25 -> 1`.
    MirrorClampToEdge,
    /// Legacy GL_CLAMP (the lecture's): `s` clamped to [0, 1]; LINEAR mixes the edge texels
    /// half-and-half with the border colour at `s = 0` and `s = 1`.
    Clamp,
}

crate::names::named!(Wrap, "wrap mode", {
    Repeat => "repeat",
    MirroredRepeat => "mirrored_repeat",
    ClampToEdge => "clamp_to_edge",
    ClampToBorder => "clamp_to_border",
    MirrorClampToEdge => "mirror_clamp_to_edge",
    Clamp => "clamp",
});

/// The magnification filter (TEXTURE_MAG_FILTER), section 8.15.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum MagFilter {
    /// GL_NEAREST: the texel containing `(u, v)`.
    Nearest,
    /// GL_LINEAR (default): bilinear blend of the 2x2 texels around `(u - 1/2, v - 1/2)`.
    #[default]
    Linear,
}

crate::names::named!(MagFilter, "magnification filter", {
    Nearest => "nearest",
    Linear => "linear",
});

/// The minification filter (TEXTURE_MIN_FILTER), section 8.14.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum MinFilter {
    /// GL_NEAREST on the base level.
    Nearest,
    /// GL_LINEAR on the base level.
    Linear,
    /// GL_NEAREST_MIPMAP_NEAREST: nearest texel of the nearest level.
    NearestMipmapNearest,
    /// GL_LINEAR_MIPMAP_NEAREST: bilinear in the nearest level.
    LinearMipmapNearest,
    /// GL_NEAREST_MIPMAP_LINEAR (GL's default): nearest texel in two levels, blended.
    #[default]
    NearestMipmapLinear,
    /// GL_LINEAR_MIPMAP_LINEAR: trilinear.
    LinearMipmapLinear,
}

impl MinFilter {
    /// Whether the filter reads mipmap levels (and so needs a mipmap-complete texture).
    #[must_use]
    pub fn uses_mipmaps(self) -> bool {
        !matches!(self, MinFilter::Nearest | MinFilter::Linear)
    }

    /// The filter applied inside a level: NEAREST or LINEAR.
    #[must_use]
    pub fn texel_filter(self) -> MagFilter {
        match self {
            MinFilter::Nearest
            | MinFilter::NearestMipmapNearest
            | MinFilter::NearestMipmapLinear => MagFilter::Nearest,
            _ => MagFilter::Linear,
        }
    }
}

crate::names::named!(MinFilter, "minification filter", {
    Nearest => "nearest",
    Linear => "linear",
    NearestMipmapNearest => "nearest_mipmap_nearest",
    LinearMipmapNearest => "linear_mipmap_nearest",
    NearestMipmapLinear => "nearest_mipmap_linear",
    LinearMipmapLinear => "linear_mipmap_linear",
});

/// GL's MAX_TEXTURE_LOD_BIAS: the summed bias is clamped to +-this (eq. 8.9).
pub const MAX_TEXTURE_LOD_BIAS: f32 = 16.0;
/// GL's MAX_TEXTURE_MAX_ANISOTROPY.
pub const MAX_TEXTURE_MAX_ANISOTROPY: f32 = 16.0;

/// GL's sampler state. [`Default`] gives GL's initial values: REPEAT everywhere,
/// NEAREST_MIPMAP_LINEAR / LINEAR, border (0,0,0,0), LOD range [-1000, 1000], bias 0,
/// anisotropy 1, seamless cube filtering on (GL's default is off; textura's cube maps
/// default to the seamless filtering every modern GPU uses; set it to `false` for GL's).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SamplerState {
    /// TEXTURE_WRAP_S.
    pub wrap_s: Wrap,
    /// TEXTURE_WRAP_T.
    pub wrap_t: Wrap,
    /// TEXTURE_WRAP_R (unused by 2D and cube textures, kept for completeness).
    pub wrap_r: Wrap,
    /// TEXTURE_MIN_FILTER.
    pub min_filter: MinFilter,
    /// TEXTURE_MAG_FILTER.
    pub mag_filter: MagFilter,
    /// TEXTURE_BORDER_COLOR (RGBA, converted to the texture's base format on bind).
    pub border_color: Vec4,
    /// TEXTURE_MIN_LOD.
    pub min_lod: f32,
    /// TEXTURE_MAX_LOD.
    pub max_lod: f32,
    /// TEXTURE_LOD_BIAS (of the texture object / sampler).
    pub lod_bias: f32,
    /// TEXTURE_MAX_ANISOTROPY (1 disables anisotropic filtering).
    pub max_anisotropy: f32,
    /// TEXTURE_CUBE_MAP_SEAMLESS (section 8.13.1).
    pub cube_seamless: bool,
}

impl Default for SamplerState {
    fn default() -> Self {
        SamplerState {
            wrap_s: Wrap::Repeat,
            wrap_t: Wrap::Repeat,
            wrap_r: Wrap::Repeat,
            min_filter: MinFilter::NearestMipmapLinear,
            mag_filter: MagFilter::Linear,
            border_color: Vec4::ZERO,
            min_lod: -1000.0,
            max_lod: 1000.0,
            lod_bias: 0.0,
            max_anisotropy: 1.0,
            cube_seamless: true,
        }
    }
}

/// Where and how large a sample is: the texture coordinates `(s, t)` (normalized) and their
/// derivatives with respect to window `x` and `y`. This is all the sampler ever sees of the
/// geometry (pbrt's texture evaluation context, reduced to what GL uses).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Footprint {
    /// `(s, t)`.
    pub st: Vec2,
    /// `(ds/dx, dt/dx)`.
    pub d_dx: Vec2,
    /// `(ds/dy, dt/dy)`.
    pub d_dy: Vec2,
}

impl Footprint {
    /// A footprint from its six numbers, in the order of the `sample` command's records.
    #[must_use]
    pub fn new(s: f32, t: f32, ds_dx: f32, dt_dx: f32, ds_dy: f32, dt_dy: f32) -> Self {
        Footprint {
            st: Vec2::new(s, t),
            d_dx: Vec2::new(ds_dx, dt_dx),
            d_dy: Vec2::new(ds_dy, dt_dy),
        }
    }
}

impl SamplerState {
    /// Checks the state: finite LOD range with `min_lod <= max_lod` (GL leaves the opposite
    /// undefined), finite bias, anisotropy >= 1.
    pub fn validate(&self) -> Result<()> {
        if !(self.min_lod.is_finite() && self.max_lod.is_finite()) || self.min_lod > self.max_lod {
            return Err(Error::invalid(
                "min_lod/max_lod",
                format!(
                    "[{}, {}] is not a finite range with min <= max",
                    self.min_lod, self.max_lod
                ),
            ));
        }
        if !self.lod_bias.is_finite() {
            return Err(Error::invalid("lod_bias", "must be finite"));
        }
        if self.max_anisotropy.is_nan() || self.max_anisotropy < 1.0 {
            return Err(Error::invalid(
                "max_anisotropy",
                format!("{} is below 1", self.max_anisotropy),
            ));
        }
        if !self.border_color.is_finite() {
            return Err(Error::invalid("border_color", "must be finite"));
        }
        Ok(())
    }
}

/// A xorshift32 stream for the unit tests' random cases (deterministic, no dependency).
#[cfg(test)]
pub(crate) fn xorshift(seed: u32) -> impl FnMut() -> u32 {
    let mut s = seed;
    move || {
        s ^= s << 13;
        s ^= s >> 17;
        s ^= s << 5;
        s
    }
}
