//! The render state of one draw: what glEnable, glTexEnv, glTexGen, glBlendFunc, ... set.

use glam::{Mat4, Vec4};

use super::lighting::{Lighting, Material};
use super::texenv::EnvMode;
use super::texgen::TexGen;
use super::transform::Viewport;
use crate::sampler::BoundTexture;

/// Most texture units a draw may use (GL's MAX_TEXTURE_UNITS is at least 4 in fixed function).
pub const MAX_UNITS: usize = 8;

/// One texture unit (glActiveTexture): a bound texture, its environment, its coordinates.
#[derive(Clone)]
pub struct TextureUnit<'a> {
    /// The texture with its sampler; an incomplete one disables the unit (section 16.2).
    pub texture: BoundTexture<'a>,
    /// TEXTURE_ENV_MODE (default MODULATE).
    pub env: EnvMode,
    /// TEXTURE_ENV_COLOR (default (0,0,0,0)).
    pub env_color: Vec4,
    /// Which vertex texture-coordinate set feeds this unit.
    pub texcoord: usize,
    /// Generators for s, t, r, q (None: take the vertex's coordinate).
    pub texgen: [Option<TexGen>; 4],
    /// The texture matrix (GL_TEXTURE matrix mode), applied after texgen.
    pub matrix: Mat4,
    /// The unit's TEXTURE_LOD_BIAS (TEXTURE_FILTER_CONTROL), added to the sampler's.
    pub lod_bias: f32,
    /// Automatic coordinates by two-stage mapping ([`crate::mapping`]), replacing the
    /// vertex's coordinates and texgen; the texture matrix applies after it.
    pub mapping: Option<crate::mapping::UnitMapping>,
    /// An environment texture's lookup by direction ([`crate::environment`]), replacing the
    /// vertex's coordinates and texgen; the texture matrix's linear part turns the direction.
    pub environment: Option<crate::environment::EnvLookup>,
}

impl<'a> TextureUnit<'a> {
    /// A unit with GL's defaults (MODULATE, coordinate set = its own index is up to the
    /// caller; here set 0, identity matrix, no texgen) for a bound texture.
    #[must_use]
    pub fn new(texture: BoundTexture<'a>) -> Self {
        TextureUnit {
            texture,
            env: EnvMode::Modulate,
            env_color: Vec4::ZERO,
            texcoord: 0,
            texgen: [None; 4],
            matrix: Mat4::IDENTITY,
            lod_bias: 0.0,
            mapping: None,
            environment: None,
        }
    }
}

/// glShadeModel, plus per-pixel lighting.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Shading {
    /// GL_FLAT: the provoking (last) vertex's colour for the whole triangle.
    Flat,
    /// GL_SMOOTH (default): lighting per vertex, colours interpolated (Gouraud).
    #[default]
    Gouraud,
    /// Lighting per fragment from the interpolated eye-space position and normal (Phong).
    Phong,
}

crate::names::named!(Shading, "shading", {
    Flat => "flat",
    Gouraud => "gouraud",
    Phong => "phong",
});

/// glCullFace with GL_CULL_FACE enabled or not.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Cull {
    /// No culling (default).
    #[default]
    None,
    /// Cull back faces.
    Back,
    /// Cull front faces.
    Front,
}

crate::names::named!(Cull, "cull mode", {
    None => "none",
    Back => "back",
    Front => "front",
});

/// glDepthFunc / glAlphaFunc comparisons.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CompareFunc {
    /// Never passes.
    Never,
    /// Passes if incoming < stored (GL's default depth function).
    #[default]
    Less,
    /// ==
    Equal,
    /// <=
    LEqual,
    /// >
    Greater,
    /// !=
    NotEqual,
    /// >=
    GEqual,
    /// Always passes.
    Always,
}

impl CompareFunc {
    /// `incoming OP stored`.
    #[inline]
    #[must_use]
    pub fn passes(self, incoming: f32, stored: f32) -> bool {
        match self {
            CompareFunc::Never => false,
            CompareFunc::Less => incoming < stored,
            CompareFunc::Equal => incoming == stored,
            CompareFunc::LEqual => incoming <= stored,
            CompareFunc::Greater => incoming > stored,
            CompareFunc::NotEqual => incoming != stored,
            CompareFunc::GEqual => incoming >= stored,
            CompareFunc::Always => true,
        }
    }
}

crate::names::named!(CompareFunc, "comparison", {
    Never => "never",
    Less => "less",
    Equal => "equal",
    LEqual => "lequal",
    Greater => "greater",
    NotEqual => "notequal",
    GEqual => "gequal",
    Always => "always",
});

/// glBlendFunc factors (equation FUNC_ADD).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BlendFactor {
    /// 0
    Zero,
    /// 1
    One,
    /// source colour
    SrcColor,
    /// 1 - source colour
    OneMinusSrcColor,
    /// destination colour
    DstColor,
    /// 1 - destination colour
    OneMinusDstColor,
    /// source alpha
    SrcAlpha,
    /// 1 - source alpha
    OneMinusSrcAlpha,
    /// destination alpha
    DstAlpha,
    /// 1 - destination alpha
    OneMinusDstAlpha,
}

impl BlendFactor {
    /// The factor for source `s` and destination `d`.
    #[inline]
    #[must_use]
    pub fn of(self, s: Vec4, d: Vec4) -> Vec4 {
        match self {
            BlendFactor::Zero => Vec4::ZERO,
            BlendFactor::One => Vec4::ONE,
            BlendFactor::SrcColor => s,
            BlendFactor::OneMinusSrcColor => Vec4::ONE - s,
            BlendFactor::DstColor => d,
            BlendFactor::OneMinusDstColor => Vec4::ONE - d,
            BlendFactor::SrcAlpha => Vec4::splat(s.w),
            BlendFactor::OneMinusSrcAlpha => Vec4::splat(1.0 - s.w),
            BlendFactor::DstAlpha => Vec4::splat(d.w),
            BlendFactor::OneMinusDstAlpha => Vec4::splat(1.0 - d.w),
        }
    }

    /// Channel `c` of the factor for eight lanes of source `s` and destination `d` (channels
    /// r, g, b, a, each eight lanes): lane `i` is `self.of(s_i, d_i)[c]`, the same operations.
    #[inline(always)]
    #[must_use]
    pub(crate) fn lanes(self, c: usize, s: &[[f32; 8]; 4], d: &[[f32; 8]; 4]) -> [f32; 8] {
        let one_minus = |x: &[f32; 8]| x.map(|v| 1.0 - v);
        match self {
            BlendFactor::Zero => [0.0; 8],
            BlendFactor::One => [1.0; 8],
            BlendFactor::SrcColor => s[c],
            BlendFactor::OneMinusSrcColor => one_minus(&s[c]),
            BlendFactor::DstColor => d[c],
            BlendFactor::OneMinusDstColor => one_minus(&d[c]),
            BlendFactor::SrcAlpha => s[3],
            BlendFactor::OneMinusSrcAlpha => one_minus(&s[3]),
            BlendFactor::DstAlpha => d[3],
            BlendFactor::OneMinusDstAlpha => one_minus(&d[3]),
        }
    }
}

crate::names::named!(BlendFactor, "blend factor", {
    Zero => "zero",
    One => "one",
    SrcColor => "src_color",
    OneMinusSrcColor => "one_minus_src_color",
    DstColor => "dst_color",
    OneMinusDstColor => "one_minus_dst_color",
    SrcAlpha => "src_alpha",
    OneMinusSrcAlpha => "one_minus_src_alpha",
    DstAlpha => "dst_alpha",
    OneMinusDstAlpha => "one_minus_dst_alpha",
});

/// Everything a draw needs besides the mesh. Build it with [`DrawState::new`] and set fields.
#[derive(Clone)]
pub struct DrawState<'a> {
    /// The modelview matrix (eye from object).
    pub eye_from_object: Mat4,
    /// The model matrix (world from object): what the modelview is made of besides the view,
    /// read only by mappings in world space (default identity: world = object).
    pub world_from_object: Mat4,
    /// The projection matrix (clip from eye).
    pub clip_from_eye: Mat4,
    /// Viewport and depth range.
    pub viewport: Viewport,
    /// Lighting, or None for GL_LIGHTING disabled (light positions are in eye space).
    pub lighting: Option<Lighting>,
    /// The front material (glMaterial with GL_FRONT; back faces too unless two-sided
    /// lighting is on and [`DrawState::back_material`] is set).
    pub material: Material,
    /// The back material (glMaterial with GL_BACK), read only with
    /// [`Lighting::two_side`](super::Lighting::two_side); `None`: the front material.
    pub back_material: Option<Material>,
    /// Shading model.
    pub shading: Shading,
    /// The primary colour when lighting is off; None takes each vertex's colour.
    pub color: Option<Vec4>,
    /// Texture units in order; unit i combines with the result of unit i-1.
    pub units: Vec<TextureUnit<'a>>,
    /// Face culling; front faces are counter-clockwise in window coordinates (glFrontFace(GL_CCW)).
    pub cull: Cull,
    /// The depth test, or None for GL_DEPTH_TEST disabled.
    pub depth_test: Option<CompareFunc>,
    /// glDepthMask.
    pub depth_write: bool,
    /// glBlendFunc(src, dst) with GL_BLEND enabled, or None.
    pub blend: Option<(BlendFactor, BlendFactor)>,
    /// glAlphaFunc(func, ref) with GL_ALPHA_TEST enabled, or None.
    pub alpha_test: Option<(CompareFunc, f32)>,
    /// glScissor(x, y, width, height) with GL_SCISSOR_TEST enabled, or None.
    pub scissor: Option<[u32; 4]>,
    /// PERSPECTIVE_CORRECTION_HINT: `true` (NICEST, the default and what GL 4.6 requires)
    /// interpolates attributes perspective-correctly (eq. 14.9); `false` (FASTEST, as old
    /// hardware did) interpolates them affinely in window space, which warps textures on
    /// receding surfaces: the lecture's "interpolate (correctly!)".
    pub perspective_correct: bool,
    /// A glClear of both whole buffers to do first (what [`crate::pipeline::Framebuffer::clear_color`]
    /// and [`crate::pipeline::Framebuffer::clear_depth`] do), fused into this draw: each band of
    /// rows is cleared by the thread that then draws it, while the rows are in its cache,
    /// instead of in a pass of its own over the whole framebuffer. None (the default): no clear.
    pub clear: Option<Clear>,
    /// A bump or normal map perturbing the normal per fragment ([`super::surface`]); with
    /// one, a lit draw is lit per fragment whatever its shading.
    pub surface: Option<super::surface::SurfaceMap<'a>>,
}

impl<'a> DrawState<'a> {
    /// GL's initial state for a `width x height` window: identity matrices, no lighting,
    /// Gouraud shading, no texture units, depth test LESS on, no culling, no blending.
    #[must_use]
    pub fn new(width: u32, height: u32) -> Self {
        DrawState {
            eye_from_object: Mat4::IDENTITY,
            world_from_object: Mat4::IDENTITY,
            clip_from_eye: Mat4::IDENTITY,
            viewport: Viewport::full(width, height),
            lighting: None,
            material: Material::default(),
            back_material: None,
            shading: Shading::Gouraud,
            color: None,
            units: Vec::new(),
            cull: Cull::None,
            depth_test: Some(CompareFunc::Less),
            depth_write: true,
            blend: None,
            alpha_test: None,
            scissor: None,
            perspective_correct: true,
            clear: None,
            surface: None,
        }
    }
}

/// glClear of the colour and depth buffers, fused into a draw ([`DrawState::clear`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clear {
    /// glClearColor.
    pub color: Vec4,
    /// glClearDepth (clamped to [0, 1]).
    pub depth: f32,
}
