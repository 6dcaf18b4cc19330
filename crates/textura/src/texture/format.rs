//! How texels are encoded in memory and which components a texture has.

use glam::Vec4;

/// GL's base internal format: which components a texture has, and so which row of the
/// texture-environment tables (GL 4.6 compatibility, Tables 16.1-16.3) it uses.
///
/// Texels are stored already expanded to RGBA as a shader would see them (Table 16.1):
/// `Luminance` as `(L, L, L, 1)`, `Alpha` as `(0, 0, 0, A)`, `Intensity` as `(I, I, I, I)`,
/// `Rg` as `(R, G, 0, 1)`. The base format then only chooses the texenv rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum BaseFormat {
    /// GL_ALPHA: one component, alpha.
    Alpha,
    /// GL_LUMINANCE: one component replicated to RGB; alpha 1.
    Luminance,
    /// GL_LUMINANCE_ALPHA: luminance and alpha.
    LuminanceAlpha,
    /// GL_INTENSITY: one component replicated to RGBA.
    Intensity,
    /// GL_RED: red only.
    Red,
    /// GL_RG: two components (the lecture's "store B_u and B_v in a 2-component texture map").
    Rg,
    /// GL_RGB: three components; alpha 1.
    Rgb,
    /// GL_RGBA: four components.
    #[default]
    Rgba,
}

impl BaseFormat {
    /// Expands a decoded RGBA colour (as read from a file, or a border colour) to the
    /// texture's components per Table 16.1. Luminance and intensity are taken from red,
    /// as GL does when it converts RGBA pixel data to a LUMINANCE internal format
    /// (section 8.4.4: L = R).
    #[must_use]
    pub fn expand(self, c: Vec4) -> Vec4 {
        match self {
            BaseFormat::Alpha => Vec4::new(0.0, 0.0, 0.0, c.w),
            BaseFormat::Luminance => Vec4::new(c.x, c.x, c.x, 1.0),
            BaseFormat::LuminanceAlpha => Vec4::new(c.x, c.x, c.x, c.w),
            BaseFormat::Intensity => Vec4::splat(c.x),
            BaseFormat::Red => Vec4::new(c.x, 0.0, 0.0, 1.0),
            BaseFormat::Rg => Vec4::new(c.x, c.y, 0.0, 1.0),
            BaseFormat::Rgb => Vec4::new(c.x, c.y, c.z, 1.0),
            BaseFormat::Rgba => c,
        }
    }
}

crate::names::named!(BaseFormat, "base format", {
    Alpha => "alpha",
    Luminance => "luminance",
    LuminanceAlpha => "luminance_alpha",
    Intensity => "intensity",
    Red => "red",
    Rg => "rg",
    Rgb => "rgb",
    Rgba => "rgba",
});

/// How the texels of a texture are encoded: what GL's sized internal format would be.
///
/// The sampler always works on linear-light `f32`; the encoding decides how values are
/// quantised when levels are generated (as GL stores generated levels in the internal
/// format) and how they are written back to files.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Encoding {
    /// 8-bit unsigned normalized (GL_RGBA8): values are multiples of 1/255.
    #[default]
    Unorm8,
    /// 8-bit sRGB-encoded colour, linear alpha (GL_SRGB8_ALPHA8).
    Srgb8,
    /// 32-bit float (GL_RGBA32F): HDR, no quantisation.
    Float32,
}

impl Encoding {
    /// Rounds a linear-light value to what this encoding can store (and decodes it back).
    #[must_use]
    pub fn quantize(self, c: Vec4) -> Vec4 {
        let q8 = |v: f32| super::image::unorm8(super::image::to_unorm8(v));
        match self {
            Encoding::Float32 => c,
            Encoding::Unorm8 => Vec4::new(q8(c.x), q8(c.y), q8(c.z), q8(c.w)),
            Encoding::Srgb8 => {
                let q = |v: f32| super::srgb::srgb_to_linear(q8(super::srgb::linear_to_srgb(v)));
                Vec4::new(q(c.x), q(c.y), q(c.z), q8(c.w))
            }
        }
    }
}
