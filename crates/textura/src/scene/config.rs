//! The scene file's schema: every table and key, with its default (GL's where GL has one).
//! Parsing is strict: unknown keys are errors (see [`super::parse`]).
//!
//! Enumerated keys are typed: GL's own enumerations ([`Wrap`], [`MinFilter`], [`CompareFunc`],
//! ...) read by their GL names ([`Named`]), and the scene's own choices (a projection, a
//! procedural kind, ...) as enumerations of this module with name tables of their own. A
//! default is the enumeration's `Default`, which is GL's initial value where GL has one.

use serde::de::Error as _;
use serde::{Deserialize, Deserializer};

use crate::environment::{Direction, Footprint as EnvFootprint, Layout};
use crate::mapping::{Convention, Per, Space, Surface, Via};
use crate::names::{named, Named};
use crate::pipeline::{Combine, CombineFn, CompareFunc, Cull, Operand, Shading, Source};
use crate::sampler::{MagFilter, MinFilter, Wrap};
use crate::texture::tiling::TileMethod;
use crate::texture::{BaseFormat, TilingMode};

/// Reads each type by its name ([`Named::from_name`]); anything else is an error that lists
/// the names.
macro_rules! deserialize_by_name {
    ($($t:ty),+ $(,)?) => {$(
        impl<'de> Deserialize<'de> for $t {
            fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let s = String::deserialize(d)?;
                <$t as Named>::from_name(&s).ok_or_else(|| {
                    D::Error::custom(format!(
                        "unknown value \"{s}\" (use one of: {})",
                        <$t as Named>::choices()
                    ))
                })
            }
        }
    )+};
}

deserialize_by_name!(
    Wrap,
    MinFilter,
    MagFilter,
    BaseFormat,
    Shading,
    Cull,
    CompareFunc,
    CombineFn,
    Operand,
    Projection,
    Mipmaps,
    ProceduralKind,
    PrimitiveKind,
    GenMode,
    EnvName,
    BlendCfg,
    TargetCfg,
    HintCfg,
    FacesCfg,
    Surface,
    Via,
    Per,
    Space,
    Convention,
    Layout,
    Direction,
    EnvFootprint,
    FramebufferCfg,
    TileMethod,
    TilingMode,
    Signs,
    NormalSpace,
    Green,
);

/// A fixed-length array of numbers, exactly `N` of them: serde's arrays would take the first
/// `N` of a longer list and drop the rest without a word.
fn exact<'de, D: Deserializer<'de>, const N: usize>(d: D) -> Result<[f32; N], D::Error> {
    let v: Vec<f32> = Vec::deserialize(d)?;
    let n = v.len();
    v.try_into()
        .map_err(|_| D::Error::custom(format!("needs exactly {N} numbers, got {n}")))
}

/// [`exact`] for an optional array.
fn exact_opt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f32; 4]>, D::Error> {
    exact::<D, 4>(d).map(Some)
}

/// `[camera] projection`: gluPerspective or glOrtho.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Projection {
    /// gluPerspective(fovy, aspect, near, far) (default).
    #[default]
    Perspective,
    /// glOrtho(left, right, bottom, top, near, far).
    Ortho,
}
named!(Projection, "projection", {
    Perspective => "perspective",
    Ortho => "ortho",
});

/// One inline vertex: `{ position = [x, y, z], texcoord = [s, t] }` (glVertex3f after
/// glTexCoord2f, glNormal3f, glColor4f).
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VertexCfg {
    /// glVertex3f.
    #[serde(deserialize_with = "exact")]
    pub position: V3,
    /// glNormal3f (default +z).
    #[serde(deserialize_with = "exact")]
    pub normal: V3,
    /// glColor4f (default white).
    #[serde(deserialize_with = "exact")]
    pub color: V4,
    /// glTexCoord: 1 to 4 numbers (s, t, r, q), the missing ones GL's 0, 0, 1 (default (0, 0)).
    pub texcoord: Vec<f32>,
    /// glMultiTexCoord for set 1, as `texcoord`.
    pub texcoord1: Vec<f32>,
}

impl Default for VertexCfg {
    fn default() -> Self {
        VertexCfg {
            position: [0.0; 3],
            normal: [0.0, 0.0, 1.0],
            color: [1.0; 4],
            texcoord: Vec::new(),
            texcoord1: Vec::new(),
        }
    }
}

/// `[[object]] faces`: the glBegin mode of inline vertices.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FacesCfg {
    /// GL_POLYGON: one convex polygon (default).
    #[default]
    Polygon,
    /// GL_QUADS: every four vertices.
    Quads,
    /// GL_TRIANGLES: every three vertices.
    Triangles,
}
named!(FacesCfg, "face mode", {
    Polygon => "polygon",
    Quads => "quads",
    Triangles => "triangles",
});

/// A glHint value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum HintCfg {
    /// GL_NICEST (default).
    #[default]
    Nicest,
    /// GL_FASTEST.
    Fastest,
}
named!(HintCfg, "hint", {
    Nicest => "nicest",
    Fastest => "fastest",
});

/// `[[texture]] target`: a 2D texture, or a 1D one (cube maps are given by `cube`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TargetCfg {
    /// GL_TEXTURE_2D (default).
    #[default]
    Texture2D,
    /// GL_TEXTURE_1D: one row of texels; t is ignored.
    Texture1D,
}
named!(TargetCfg, "texture target", {
    Texture2D => "2d",
    Texture1D => "1d",
});

/// `[[texture]] mipmaps`: whether the levels are generated (glGenerateMipmap).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mipmaps {
    /// Generate levels 1.. from level 0 (the default when the min filter needs them).
    Generate,
    /// Level 0 only (the default otherwise).
    None,
}
named!(Mipmaps, "mipmap option", {
    Generate => "generate",
    None => "none",
});

/// `procedural.kind`: which generator of [`crate::texture::procedural`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ProceduralKind {
    /// The lecture's random texels (`seed`).
    Random,
    /// A checkerboard (`checks`, `color_a`, `color_b`) (default).
    #[default]
    Checker,
    /// Stripes (`count`, `color_a`, `color_b`).
    Stripes,
    /// A ramp from `color_a` to `color_b` (`vertical`).
    Gradient,
    /// A numbered UV grid (`cells`).
    UvGrid,
    /// Bricks (`rows`, `columns`, `mortar`, `color_a`, `color_b`, `seed`).
    Bricks,
    /// Value noise (`frequency`, `octaves`, `seed`).
    ValueNoise,
    /// Perlin noise (`frequency`, `octaves`, `seed`).
    Perlin,
    /// A light spot (`color_a`, `color_b`, `radius`, `center`).
    Spot,
    /// The benchmark pattern (`seed`).
    Bench,
    /// A room seen from its centre, for environment layouts only (`lamp`).
    Room,
    /// Round pits in square cells, a height map for bumps (`cells`, `seed`).
    Dimples,
}
named!(ProceduralKind, "procedural kind", {
    Random => "random",
    Checker => "checker",
    Stripes => "stripes",
    Gradient => "gradient",
    UvGrid => "uv_grid",
    Bricks => "bricks",
    ValueNoise => "value_noise",
    Perlin => "perlin",
    Spot => "spot",
    Room => "room",
    Dimples => "dimples",
    Bench => "bench",
});

/// `primitive.kind`: which built-in mesh of [`super::primitives`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PrimitiveKind {
    /// A square in the xy plane (default).
    #[default]
    Quad,
    /// A square in the xz plane, its texture repeated.
    Plane,
    /// A cube.
    Cube,
    /// A UV sphere.
    Sphere,
    /// A capped cylinder.
    Cylinder,
    /// A cone.
    Cone,
    /// A torus.
    Torus,
    /// Newell's teapot.
    Teapot,
}
named!(PrimitiveKind, "primitive", {
    Quad => "quad",
    Plane => "plane",
    Cube => "cube",
    Sphere => "sphere",
    Cylinder => "cylinder",
    Cone => "cone",
    Torus => "torus",
    Teapot => "teapot",
});

/// `texgen.s.mode` (TEXTURE_GEN_MODE, section 12.1.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum GenMode {
    /// OBJECT_LINEAR: the plane in object coordinates.
    ObjectLinear,
    /// EYE_LINEAR (GL's default): the plane in eye coordinates.
    #[default]
    EyeLinear,
    /// SPHERE_MAP.
    SphereMap,
    /// REFLECTION_MAP.
    ReflectionMap,
    /// NORMAL_MAP.
    NormalMap,
}
named!(GenMode, "texgen mode", {
    ObjectLinear => "object_linear",
    EyeLinear => "eye_linear",
    SphereMap => "sphere_map",
    ReflectionMap => "reflection_map",
    NormalMap => "normal_map",
});

/// `[[object.unit]] env` (TEXTURE_ENV_MODE).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum EnvName {
    /// REPLACE.
    Replace,
    /// MODULATE (GL's default).
    #[default]
    Modulate,
    /// DECAL.
    Decal,
    /// BLEND.
    Blend,
    /// ADD.
    Add,
    /// COMBINE, with the unit's `combine_*`, `sources*`, `operands*` and scales.
    Combine,
}
named!(EnvName, "texture environment", {
    Replace => "replace",
    Modulate => "modulate",
    Decal => "decal",
    Blend => "blend",
    Add => "add",
    Combine => "combine",
});

/// `[[object]] blend`: glBlendFunc presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BlendCfg {
    /// Blending disabled (default).
    #[default]
    None,
    /// SRC_ALPHA, ONE_MINUS_SRC_ALPHA: transparency.
    Alpha,
    /// ONE, ONE: additive.
    Add,
    /// DST_COLOR, ZERO: multiplicative (a light map's second pass).
    Multiply,
}
named!(BlendCfg, "blend mode", {
    None => "none",
    Alpha => "alpha",
    Add => "add",
    Multiply => "multiply",
});

/// `[[object]] depth_test`: a comparison (glDepthFunc), or `"none"` for GL_DEPTH_TEST
/// disabled. Default `less`, GL's.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DepthTestCfg(pub Option<CompareFunc>);

impl Default for DepthTestCfg {
    fn default() -> Self {
        DepthTestCfg(Some(CompareFunc::default()))
    }
}

impl<'de> Deserialize<'de> for DepthTestCfg {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        if s == "none" {
            return Ok(DepthTestCfg(None));
        }
        CompareFunc::from_name(&s)
            .map(|f| DepthTestCfg(Some(f)))
            .ok_or_else(|| {
                D::Error::custom(format!(
                    "unknown value \"{s}\" (use one of: none, {})",
                    CompareFunc::choices()
                ))
            })
    }
}

/// A COMBINE source (SRCn_RGB / SRCn_ALPHA, Tables 16.5-16.6): `texture`, `textureN` (the
/// texture of unit N), `constant`, `primary_color` or `previous`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SourceCfg(pub Source);

impl<'de> Deserialize<'de> for SourceCfg {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        let unit = s
            .strip_prefix("texture")
            .filter(|n| !n.is_empty())
            .map(|n| n.parse::<usize>());
        Ok(SourceCfg(match (s.as_str(), unit) {
            ("texture", _) => Source::Texture,
            ("constant", _) => Source::Constant,
            ("primary_color", _) => Source::PrimaryColor,
            ("previous", _) => Source::Previous,
            (_, Some(Ok(n))) => Source::TextureUnit(n),
            _ => {
                return Err(D::Error::custom(format!(
                "unknown source \"{s}\" (use texture, textureN, constant, primary_color, previous)"
            )))
            }
        }))
    }
}

/// A colour or homogeneous vector.
pub type V4 = [f32; 4];
/// A 3-vector.
pub type V3 = [f32; 3];

/// The whole scene file.
#[derive(Clone, Debug, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct SceneFile {
    /// `[output]`.
    pub output: Output,
    /// `[camera]`.
    pub camera: Camera,
    /// `[lighting]`.
    pub lighting: LightModel,
    /// `[[light]]`.
    pub light: Vec<LightCfg>,
    /// `[[texture]]`.
    pub texture: Vec<TextureCfg>,
    /// `[[object]]`.
    pub object: Vec<ObjectCfg>,
}

/// `[output]`: image size and clear colour.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Output {
    /// Width in pixels (default 512).
    pub width: i64,
    /// Height in pixels (default 512).
    pub height: i64,
    /// glClearColor (default opaque black).
    #[serde(deserialize_with = "exact")]
    pub background: V4,
    /// Keep the colour buffer's alpha in the PNG (default false: opaque, as a window shows
    /// the colour buffer).
    pub alpha: bool,
    /// An environment texture drawn behind everything, through the camera.
    pub background_texture: Option<String>,
    /// What a PNG shows of the colour buffer: its values times `exposure`, clamped (default
    /// 1). EXR output keeps the values.
    pub exposure: f32,
    /// The colour buffer: auto (default: rgba32f when a texture is float, else rgba8) |
    /// rgba8 | rgba32f (unclamped, GL's float colour buffer).
    pub framebuffer: FramebufferCfg,
}

/// `output.framebuffer`: the colour buffer's format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum FramebufferCfg {
    /// RGBA32F when any texture of the scene is float, else RGBA8 (default).
    #[default]
    Auto,
    /// 8 bits per channel, values clamped to [0, 1] (GL's default framebuffer).
    Rgba8,
    /// 32-bit float per channel, unclamped (GL's CLAMP_FRAGMENT_COLOR FIXED_ONLY leaves a
    /// float buffer's colours as they are).
    Rgba32f,
}
named!(FramebufferCfg, "framebuffer format", {
    Auto => "auto",
    Rgba8 => "rgba8",
    Rgba32f => "rgba32f",
});

impl Default for Output {
    fn default() -> Self {
        Output {
            width: 512,
            height: 512,
            background: [0.0, 0.0, 0.0, 1.0],
            alpha: false,
            background_texture: None,
            exposure: 1.0,
            framebuffer: FramebufferCfg::Auto,
        }
    }
}

/// `[camera]`: gluPerspective or glOrtho, and gluLookAt; or explicit matrices.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Camera {
    /// perspective (default) | ortho.
    pub projection: Projection,
    /// Vertical field of view in degrees (default 60).
    pub fovy: f32,
    /// Aspect ratio (default width/height).
    pub aspect: Option<f32>,
    /// Near plane (default 0.1).
    pub near: f32,
    /// Far plane (default 100).
    pub far: f32,
    /// glOrtho left (default -1).
    pub left: f32,
    /// glOrtho right (default 1).
    pub right: f32,
    /// glOrtho bottom (default -1).
    pub bottom: f32,
    /// glOrtho top (default 1).
    pub top: f32,
    /// Eye position (default (0, 0, 3): on +z looking at the origin).
    #[serde(deserialize_with = "exact")]
    pub eye: V3,
    /// Look-at point (default origin).
    #[serde(deserialize_with = "exact")]
    pub center: V3,
    /// Up vector (default +y).
    #[serde(deserialize_with = "exact")]
    pub up: V3,
    /// A column-major projection matrix (glLoadMatrixf), replacing the above.
    pub projection_matrix: Option<Vec<f32>>,
    /// A column-major view matrix, replacing eye/center/up.
    pub view_matrix: Option<Vec<f32>>,
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            projection: Projection::default(),
            fovy: 60.0,
            aspect: None,
            near: 0.1,
            far: 100.0,
            left: -1.0,
            right: 1.0,
            bottom: -1.0,
            top: 1.0,
            eye: [0.0, 0.0, 3.0],
            center: [0.0; 3],
            up: [0.0, 1.0, 0.0],
            projection_matrix: None,
            view_matrix: None,
        }
    }
}

/// `[lighting]`: the light model.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LightModel {
    /// LIGHT_MODEL_AMBIENT (default (0.2, 0.2, 0.2, 1)).
    #[serde(deserialize_with = "exact")]
    pub global_ambient: V4,
    /// LIGHT_MODEL_LOCAL_VIEWER (default false).
    pub local_viewer: bool,
    /// SEPARATE_SPECULAR_COLOR (default false).
    pub separate_specular: bool,
    /// LIGHT_MODEL_TWO_SIDE (default false): back faces lit with the normal reversed.
    pub two_side: bool,
}

impl Default for LightModel {
    fn default() -> Self {
        LightModel {
            global_ambient: [0.2, 0.2, 0.2, 1.0],
            local_viewer: false,
            separate_specular: false,
            two_side: false,
        }
    }
}

/// `[[light]]`: a light in world space (w = 0: directional). Defaults are GL's light 0.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LightCfg {
    /// Position (default (0, 0, 1, 0)).
    #[serde(deserialize_with = "exact")]
    pub position: V4,
    /// Ambient (default (0,0,0,1)).
    #[serde(deserialize_with = "exact")]
    pub ambient: V4,
    /// Diffuse (default white).
    #[serde(deserialize_with = "exact")]
    pub diffuse: V4,
    /// Specular (default white).
    #[serde(deserialize_with = "exact")]
    pub specular: V4,
    /// Spot direction in world space (default (0,0,-1)).
    #[serde(deserialize_with = "exact")]
    pub spot_direction: V3,
    /// Spot exponent (default 0).
    pub spot_exponent: f32,
    /// Spot cutoff in degrees (default 180: no spot).
    pub spot_cutoff: f32,
    /// k0 (default 1).
    pub constant_attenuation: f32,
    /// k1 (default 0).
    pub linear_attenuation: f32,
    /// k2 (default 0).
    pub quadratic_attenuation: f32,
}

impl Default for LightCfg {
    fn default() -> Self {
        LightCfg {
            position: [0.0, 0.0, 1.0, 0.0],
            ambient: [0.0, 0.0, 0.0, 1.0],
            diffuse: [1.0; 4],
            specular: [1.0; 4],
            spot_direction: [0.0, 0.0, -1.0],
            spot_exponent: 0.0,
            spot_cutoff: 180.0,
            constant_attenuation: 1.0,
            linear_attenuation: 0.0,
            quadratic_attenuation: 0.0,
        }
    }
}

/// A procedural texture (`procedural = { kind = "checker", ... }`).
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ProceduralCfg {
    /// random | checker (default) | stripes | gradient | uv_grid | bricks | value_noise |
    /// perlin | spot | bench.
    pub kind: ProceduralKind,
    /// Width and height (default 256).
    pub size: i64,
    /// Width, overriding size.
    pub width: Option<i64>,
    /// Height, overriding size.
    pub height: Option<i64>,
    /// Checker squares per side (default 8).
    pub checks: u32,
    /// Stripe pairs (default 8).
    pub count: u32,
    /// UV grid cells per side (default 8).
    pub cells: u32,
    /// Brick courses (default 8) and bricks per course (default 4).
    pub rows: u32,
    /// Bricks per course.
    pub columns: u32,
    /// Mortar width as a fraction (default 0.1).
    pub mortar: f32,
    /// Noise lattice frequency (default 8) and octaves (default 4).
    pub frequency: u32,
    /// Noise octaves.
    pub octaves: u32,
    /// Seed (default 1).
    pub seed: u32,
    /// First colour (default white).
    #[serde(deserialize_with = "exact")]
    pub color_a: V4,
    /// Second colour (default black).
    #[serde(deserialize_with = "exact")]
    pub color_b: V4,
    /// Gradient along t.
    pub vertical: bool,
    /// Spot radius as a fraction of the width (default 0.5).
    pub radius: f32,
    /// Spot centre (s, t) (default the middle).
    #[serde(deserialize_with = "exact")]
    pub center: [f32; 2],
    /// The room's lamp brightness (default 1; above 1 the texture is float, HDR).
    pub lamp: f32,
}

impl Default for ProceduralCfg {
    fn default() -> Self {
        ProceduralCfg {
            kind: ProceduralKind::default(),
            size: 256,
            width: None,
            height: None,
            checks: 8,
            count: 8,
            cells: 8,
            rows: 8,
            columns: 4,
            mortar: 0.1,
            frequency: 8,
            octaves: 4,
            seed: 1,
            color_a: [1.0; 4],
            color_b: [0.0, 0.0, 0.0, 1.0],
            vertical: false,
            radius: 0.5,
            center: [0.5, 0.5],
            lamp: 1.0,
        }
    }
}

/// Six cube faces.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CubeCfg {
    /// +X face.
    pub px: FaceCfg,
    /// -X face.
    pub nx: FaceCfg,
    /// +Y face.
    pub py: FaceCfg,
    /// -Y face.
    pub ny: FaceCfg,
    /// +Z face.
    pub pz: FaceCfg,
    /// -Z face.
    pub nz: FaceCfg,
}

/// A cube face: an image file or a procedural texture.
#[derive(Clone, Debug, Deserialize)]
#[serde(untagged)]
pub enum FaceCfg {
    /// An image file.
    File(String),
    /// A procedural texture.
    Procedural(ProceduralCfg),
}

/// `copy = { scene = "...", x, y, width, height }`: glCopyTexImage2D from another scene's
/// colour buffer.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[derive(Default)]
pub struct CopyCfg {
    /// The scene to render first.
    pub scene: String,
    /// Rectangle x (from the left).
    pub x: u32,
    /// Rectangle y (from the bottom, GL's convention).
    pub y: u32,
    /// Width (default: the whole buffer).
    pub width: Option<u32>,
    /// Height (default: the whole buffer).
    pub height: Option<u32>,
}

/// `[[texture]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TextureCfg {
    /// The name units refer to.
    pub name: String,
    /// An image file for level 0.
    pub image: Option<String>,
    /// A procedural texture.
    pub procedural: Option<ProceduralCfg>,
    /// Explicit mipmap levels, level 0 first.
    pub levels: Option<Vec<String>>,
    /// A cube map.
    pub cube: Option<CubeCfg>,
    /// glCopyTexImage2D from another scene.
    pub copy: Option<CopyCfg>,
    /// generate (default when the min filter needs them) | none.
    pub mipmaps: Option<Mipmaps>,
    /// Base internal format (default rgba).
    pub format: BaseFormat,
    /// sRGB-encoded file (default false).
    pub srgb: bool,
    /// Make the picture's bottom row t = 0 (default false: its top row, the file's first, is
    /// t = 0; for `copy`, true keeps glCopyTexImage2D's own bottom-up order).
    pub flip_y: bool,
    /// TEXTURE_WRAP_S (default repeat, GL's).
    pub wrap_s: Wrap,
    /// TEXTURE_WRAP_T (default repeat).
    pub wrap_t: Wrap,
    /// TEXTURE_WRAP_R (default repeat).
    pub wrap_r: Wrap,
    /// TEXTURE_MIN_FILTER (default nearest_mipmap_linear, GL's).
    pub min_filter: MinFilter,
    /// TEXTURE_MAG_FILTER (default linear, GL's).
    pub mag_filter: MagFilter,
    /// TEXTURE_BORDER_COLOR.
    #[serde(deserialize_with = "exact")]
    pub border_color: V4,
    /// TEXTURE_MAX_ANISOTROPY.
    pub max_anisotropy: f32,
    /// TEXTURE_LOD_BIAS.
    pub lod_bias: f32,
    /// TEXTURE_MIN_LOD.
    pub min_lod: f32,
    /// TEXTURE_MAX_LOD.
    pub max_lod: f32,
    /// TEXTURE_BASE_LEVEL.
    pub base_level: u32,
    /// TEXTURE_MAX_LEVEL.
    pub max_level: u32,
    /// Seamless cube filtering (default true).
    pub seamless: bool,
    /// 2d (default) or 1d (glTexImage1D: one row of texels, read by s alone).
    pub target: TargetCfg,
    /// How the texels cover the sphere of directions: 2d (default: an ordinary texture) |
    /// cube (the default of a `cube` table and of `capture`) | sphere_map | latlong |
    /// paraboloid. A unit without texgen looks an environment layout up by direction.
    pub layout: Option<Layout>,
    /// The layout of the `image` file when it differs from `layout`: the image is converted
    /// at load (solid-angle filtering) to `layout` at `size`.
    pub image_layout: Option<Layout>,
    /// The `size` of a converted or captured environment (a cube face's edge, a sphere
    /// map's, a paraboloid half's, a lat-long map's width; default 256).
    pub size: Option<i64>,
    /// Rendered from the scene itself: the other objects seen from a point.
    pub capture: Option<CaptureCfg>,
    /// Baked on load: an object's light map ([`crate::bake`]).
    pub bake: Option<BakeCfg>,
    /// Made tileable on load ([`crate::texture::tiling`]): blend | mirror | poisson | quilt
    /// (default: as it is).
    pub tileable: Option<TileMethod>,
    /// How lookups tile the plane ([`crate::texture::Tiling`]): repeat (default: GL's wrap
    /// modes) | stochastic (histogram-preserving blending of three randomly offset lookups,
    /// Heitz and Neyret 2018) | wang (16 Wang tiles quilted from the picture, laid by a hash,
    /// one per unit of s and t). Both replace the wrap modes by an endless, non-repeating
    /// tiling.
    pub tiling: TilingMode,
    /// The seed of the stochastic offsets or of the Wang tiles and their layout (default 0).
    pub tiling_seed: u32,
}

/// `bake`: a light map baked when the scene loads, the irradiance over one object's
/// light-map coordinates (texture coordinate set 1), as `textura bake` computes it.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BakeCfg {
    /// The object whose light map this is, by name (one: each object has its own map).
    pub objects: Vec<String>,
    /// Width and height (default 256).
    pub size: i64,
    /// Paths per texel for the bounced light (default 64).
    pub samples: i64,
    /// Bounces (default 2; 0 for direct light and shadows only).
    pub bounces: i64,
    /// Texels of dilation around the charts (default 4).
    pub margin: i64,
    /// Keep the result next to the scene (`.textura-cache/`), named by a hash of the scene
    /// and the files it reads, so that a second render does not bake again (default true).
    pub cache: bool,
}

impl Default for BakeCfg {
    fn default() -> Self {
        BakeCfg {
            objects: Vec::new(),
            size: 256,
            samples: 64,
            bounces: 2,
            margin: 4,
            cache: true,
        }
    }
}

/// `capture`: an environment rendered from the scene (the lecture's "eye at the centre of
/// the object"): six 90° views from `position`, converted to the texture's layout.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CaptureCfg {
    /// Where the eye is (default the origin).
    #[serde(deserialize_with = "exact")]
    pub position: [f32; 3],
    /// The edge of each face (default 256).
    pub size: i64,
    /// The layout of the result (default the texture's `layout`, else cube).
    pub layout: Option<Layout>,
    /// Names of objects left out (objects that use this texture always are).
    pub exclude: Vec<String>,
    /// Near and far planes of the six views (default 0.05 and 100).
    pub near: f32,
    /// Far plane.
    pub far: f32,
}

impl Default for CaptureCfg {
    fn default() -> Self {
        CaptureCfg {
            position: [0.0; 3],
            size: 256,
            layout: None,
            exclude: Vec::new(),
            near: 0.05,
            far: 100.0,
        }
    }
}

impl Default for TextureCfg {
    fn default() -> Self {
        TextureCfg {
            name: String::new(),
            image: None,
            procedural: None,
            levels: None,
            cube: None,
            copy: None,
            mipmaps: None,
            format: BaseFormat::default(),
            srgb: false,
            flip_y: false,
            wrap_s: Wrap::default(),
            wrap_t: Wrap::default(),
            wrap_r: Wrap::default(),
            min_filter: MinFilter::default(),
            mag_filter: MagFilter::default(),
            border_color: [0.0; 4],
            max_anisotropy: 1.0,
            lod_bias: 0.0,
            min_lod: -1000.0,
            max_lod: 1000.0,
            base_level: 0,
            max_level: 1000,
            seamless: true,
            target: TargetCfg::default(),
            layout: None,
            image_layout: None,
            size: None,
            capture: None,
            bake: None,
            tileable: None,
            tiling: TilingMode::Repeat,
            tiling_seed: 0,
        }
    }
}

/// A built-in primitive (`primitive = { kind = "sphere", slices = 64, stacks = 32 }`).
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PrimitiveCfg {
    /// quad (default) | plane | cube | sphere | cylinder | cone | torus | teapot.
    pub kind: PrimitiveKind,
    /// Segments around (default 48).
    pub slices: u32,
    /// Segments along (default 24).
    pub stacks: u32,
    /// Plane texture repeats (default 1).
    pub repeat: f32,
    /// Size (quad/plane/cube edge, default 2) or radius (sphere, cylinder, cone; default 1).
    pub size: f32,
    /// Height of cylinder and cone (default 2).
    pub height: f32,
    /// Torus tube radius (default 0.35).
    pub minor_radius: f32,
    /// Teapot patch subdivisions (default 10).
    pub subdivisions: u32,
}

impl Default for PrimitiveCfg {
    fn default() -> Self {
        PrimitiveCfg {
            kind: PrimitiveKind::default(),
            slices: 48,
            stacks: 24,
            repeat: 1.0,
            size: 0.0,
            height: 2.0,
            minor_radius: 0.35,
            subdivisions: 10,
        }
    }
}

/// `transform = { translate, rotate = [x, y, z, degrees], scale }` or `{ matrix = [16] }`.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TransformCfg {
    /// glTranslate.
    #[serde(deserialize_with = "exact")]
    pub translate: V3,
    /// glRotate(angle, x, y, z) as [x, y, z, degrees].
    #[serde(deserialize_with = "exact")]
    pub rotate: V4,
    /// glScale.
    #[serde(deserialize_with = "exact")]
    pub scale: V3,
    /// A column-major matrix, replacing the above.
    pub matrix: Option<Vec<f32>>,
}

impl Default for TransformCfg {
    fn default() -> Self {
        TransformCfg {
            translate: [0.0; 3],
            rotate: [0.0, 1.0, 0.0, 0.0],
            scale: [1.0; 3],
            matrix: None,
        }
    }
}

/// `material = { ... }` (glMaterial).
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialCfg {
    /// Ambient (default (0.2, 0.2, 0.2, 1)).
    #[serde(deserialize_with = "exact")]
    pub ambient: V4,
    /// Diffuse (default (0.8, 0.8, 0.8, 1)).
    #[serde(deserialize_with = "exact")]
    pub diffuse: V4,
    /// Specular (default (0,0,0,1)).
    #[serde(deserialize_with = "exact")]
    pub specular: V4,
    /// Emission (default (0,0,0,1)).
    #[serde(deserialize_with = "exact")]
    pub emission: V4,
    /// Shininess 0..128 (default 0).
    pub shininess: f32,
}

impl Default for MaterialCfg {
    fn default() -> Self {
        MaterialCfg {
            ambient: [0.2, 0.2, 0.2, 1.0],
            diffuse: [0.8, 0.8, 0.8, 1.0],
            specular: [0.0, 0.0, 0.0, 1.0],
            emission: [0.0, 0.0, 0.0, 1.0],
            shininess: 0.0,
        }
    }
}

/// One texgen coordinate: `{ mode = "object_linear", plane = [a, b, c, d] }`.
#[derive(Clone, Debug, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct GenCfg {
    /// object_linear | eye_linear (default, GL's) | sphere_map | reflection_map | normal_map.
    pub mode: GenMode,
    /// The plane for the linear modes.
    #[serde(default, deserialize_with = "exact_opt")]
    pub plane: Option<V4>,
}

/// `texgen = { s = ..., t = ..., r = ..., q = ... }`.
#[derive(Clone, Debug, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct TexGenCfg {
    /// s
    pub s: Option<GenCfg>,
    /// t
    pub t: Option<GenCfg>,
    /// r
    pub r: Option<GenCfg>,
    /// q
    pub q: Option<GenCfg>,
}

/// `[[object.unit]]`: a texture unit.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct UnitCfg {
    /// The texture's name.
    pub texture: String,
    /// replace | modulate (default, GL's) | decal | blend | add | combine.
    pub env: EnvName,
    /// TEXTURE_ENV_COLOR.
    #[serde(deserialize_with = "exact")]
    pub env_color: V4,
    /// Which vertex texcoord set feeds this unit.
    pub texcoord: i64,
    /// Texture-coordinate generation.
    pub texgen: Option<TexGenCfg>,
    /// The texture matrix, column-major.
    pub texture_matrix: Option<Vec<f32>>,
    /// Automatic coordinates by two-stage mapping (replacing the vertex's coordinates and
    /// texgen).
    pub mapping: Option<MappingCfg>,
    /// The unit's LOD bias (TEXTURE_FILTER_CONTROL).
    pub lod_bias: f32,
    /// COMBINE_RGB (default modulate).
    pub combine_rgb: CombineFn,
    /// COMBINE_ALPHA (default modulate; not the dot3 functions).
    pub combine_alpha: CombineFn,
    /// SRC0..2_RGB: texture | textureN | constant | primary_color | previous (default
    /// texture, previous, constant).
    pub sources: Vec<SourceCfg>,
    /// SRC0..2_ALPHA (default texture, previous, constant).
    pub sources_alpha: Vec<SourceCfg>,
    /// OPERAND0..2_RGB: src_color | one_minus_src_color | src_alpha | one_minus_src_alpha
    /// (default src_color, src_color, src_alpha).
    pub operands: Vec<Operand>,
    /// OPERAND0..2_ALPHA: src_alpha | one_minus_src_alpha (default src_alpha three times).
    pub operands_alpha: Vec<Operand>,
    /// RGB_SCALE (1, 2, 4).
    pub rgb_scale: f32,
    /// ALPHA_SCALE (1, 2, 4).
    pub alpha_scale: f32,
    /// An environment texture's lookup direction: reflection (default) | normal | view |
    /// refraction.
    pub direction: Option<Direction>,
    /// Where the direction is computed: fragment (default) | vertex.
    pub per: Option<Per>,
    /// The direction's space: world (default) | eye | object.
    pub space: Option<Space>,
    /// Refraction's index ratio n1 / n2 (default 1 / 1.5, air into glass).
    pub eta: Option<f32>,
    /// The level of detail of a 2D layout: analytic (default: the chain rule) | quad (GL's
    /// differences of (s, t), with their seam line).
    pub footprint: Option<EnvFootprint>,
}

impl Default for UnitCfg {
    fn default() -> Self {
        UnitCfg {
            texture: String::new(),
            env: EnvName::default(),
            env_color: [0.0; 4],
            texcoord: 0,
            texgen: None,
            texture_matrix: None,
            mapping: None,
            lod_bias: 0.0,
            combine_rgb: Combine::default().rgb,
            combine_alpha: Combine::default().alpha,
            sources: Combine::default().src_rgb.map(SourceCfg).to_vec(),
            sources_alpha: Combine::default().src_alpha.map(SourceCfg).to_vec(),
            operands: Combine::default().op_rgb.to_vec(),
            operands_alpha: Combine::default().op_alpha.to_vec(),
            rgb_scale: 1.0,
            alpha_scale: 1.0,
            direction: None,
            per: None,
            space: None,
            eta: None,
            footprint: None,
        }
    }
}

/// `mapping = { surface = "sphere", via = "centroid", ... }`: the lecture's two-stage mapping
/// ([`crate::mapping`]).
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MappingCfg {
    /// plane (default) | cylinder | sphere | box.
    pub surface: Surface,
    /// intermediate_normal | object_normal | centroid (default) | reflection.
    pub via: Via,
    /// The mapping frame's origin (default the origin).
    #[serde(deserialize_with = "exact")]
    pub center: V3,
    /// Up: the cylinder's and the sphere's axis (default +y).
    #[serde(deserialize_with = "exact")]
    pub axis: V3,
    /// Front: what the plane faces and where s = 1/2 is on the cylinder and sphere (default +z).
    #[serde(deserialize_with = "exact")]
    pub front: V3,
    /// Radius of the cylinder and the sphere, half-size of the box, distance of the plane in
    /// front of the centre (default 1).
    pub radius: f32,
    /// Width over s of the plane and each box face (default 2).
    pub width: f32,
    /// Height over t of the plane, the box faces and the cylinder (default 2).
    pub height: f32,
    /// Box only: cross-fade between faces near the edges, 0 to 1 (default 0).
    pub blend: f32,
    /// fragment (default) | vertex.
    pub per: Per,
    /// object (default) | world | eye.
    pub space: Space,
    /// textura (default: t = 0 at the picture's top) | lecture (its parametric formulas).
    pub convention: Convention,
}

impl Default for MappingCfg {
    fn default() -> Self {
        let m = crate::mapping::Mapping::default();
        MappingCfg {
            surface: m.surface,
            via: m.via,
            center: [0.0; 3],
            axis: [0.0, 1.0, 0.0],
            front: [0.0, 0.0, 1.0],
            radius: m.radius,
            width: m.width,
            height: m.height,
            blend: m.blend,
            per: Per::default(),
            space: Space::default(),
            convention: m.convention,
        }
    }
}

/// `alpha_test = { func = "greater", ref = 0.5 }`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlphaTestCfg {
    /// The comparison (glAlphaFunc).
    pub func: CompareFunc,
    /// The reference value.
    #[serde(rename = "ref")]
    pub reference: f32,
}

/// `[[object]]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObjectCfg {
    /// A name other keys refer to (`capture.exclude`); default `object<index>`.
    pub name: Option<String>,
    /// An OBJ or glTF file.
    pub mesh: Option<String>,
    /// A built-in primitive.
    pub primitive: Option<PrimitiveCfg>,
    /// Vertices given inline, as glBegin/glVertex would give them.
    pub vertices: Option<Vec<VertexCfg>>,
    /// How the inline vertices make faces: polygon (default: one convex polygon,
    /// GL_POLYGON) | quads (GL_QUADS) | triangles (GL_TRIANGLES).
    pub faces: FacesCfg,
    /// OBJ: t = 1 - v (default true).
    pub flip_v: bool,
    /// Model transform.
    pub transform: TransformCfg,
    /// GL_LIGHTING (default true).
    pub lighting: bool,
    /// flat | gouraud (default, GL's smooth) | phong.
    pub shading: Shading,
    /// Primary colour when lighting is off.
    #[serde(deserialize_with = "exact")]
    pub color: V4,
    /// The material.
    pub material: MaterialCfg,
    /// none (default) | back | front.
    pub cull: Cull,
    /// none (default) | alpha (SRC_ALPHA, ONE_MINUS_SRC_ALPHA) | add (ONE, ONE) | multiply
    /// (DST_COLOR, ZERO).
    pub blend: BlendCfg,
    /// A depth function (default less, GL's), or "none" to disable the test.
    pub depth_test: DepthTestCfg,
    /// glDepthMask (default true).
    pub depth_write: bool,
    /// The alpha test.
    pub alpha_test: Option<AlphaTestCfg>,
    /// PERSPECTIVE_CORRECTION_HINT: nicest (default: perspective-correct interpolation) |
    /// fastest (affine in window space, as old hardware did).
    pub perspective_correction: HintCfg,
    /// Texture units, unit 0 first.
    pub unit: Vec<UnitCfg>,
    /// Generate light-map coordinates (set 1) by unwrapping the mesh into charts
    /// ([`crate::scene::unwrap`]; default false: the mesh's own set 1).
    pub unwrap: bool,
    /// Blinn bump mapping by a height texture.
    pub bump: Option<BumpCfg>,
    /// A normal map.
    pub normal_map: Option<NormalMapCfg>,
}

/// `bump`: Blinn bump mapping (the lecture's five steps, with the derived signs).
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BumpCfg {
    /// The height texture: its red channel (or luminance) in [0, 1].
    pub texture: String,
    /// The displacement of a height of 1 along the normal, in object units (default 0.05).
    pub scale: f32,
    /// The texture-coordinate set the height is addressed by, and whose derivatives give the
    /// tangents S_u, S_v (default 0).
    pub texcoord: i64,
    /// derived (default: N' = N + B_u (N x S_v) - B_v (N x S_u)) | lecture (the slide's step
    /// 5, with both cross-product terms' signs flipped: the bumps look lit from the other side).
    pub signs: Signs,
}

impl Default for BumpCfg {
    fn default() -> Self {
        BumpCfg {
            texture: String::new(),
            scale: 0.05,
            texcoord: 0,
            signs: Signs::Derived,
        }
    }
}

/// `bump.signs`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Signs {
    /// From the derivation (default).
    #[default]
    Derived,
    /// The lecture's step 5 as printed.
    Lecture,
}
named!(Signs, "bump signs", {
    Derived => "derived",
    Lecture => "lecture",
});

/// `normal_map`: a normal per texel.
#[derive(Clone, Debug, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NormalMapCfg {
    /// The normal map texture (RGB = 0.5 + 0.5 n).
    pub texture: String,
    /// glTF's normalTexture.scale: the normal's x and y are multiplied by it (default 1).
    pub scale: f32,
    /// The texture-coordinate set (default 0); tangent-space maps use its MikkTSpace tangents
    /// (or the mesh file's own).
    pub texcoord: i64,
    /// tangent (default) | object.
    pub space: NormalSpace,
    /// up (default: OpenGL, glTF) | down (DirectX): where the green channel points.
    pub green: Green,
}

impl Default for NormalMapCfg {
    fn default() -> Self {
        NormalMapCfg {
            texture: String::new(),
            scale: 1.0,
            texcoord: 0,
            space: NormalSpace::Tangent,
            green: Green::Up,
        }
    }
}

/// `normal_map.space`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum NormalSpace {
    /// Relative to the surface's tangent frame (default).
    #[default]
    Tangent,
    /// The object's own axes.
    Object,
}
named!(NormalSpace, "normal map space", {
    Tangent => "tangent",
    Object => "object",
});

/// `normal_map.green`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Green {
    /// Green points up the picture (OpenGL, glTF) (default).
    #[default]
    Up,
    /// Green points down the picture (DirectX).
    Down,
}
named!(Green, "green convention", {
    Up => "up",
    Down => "down",
});

impl Default for ObjectCfg {
    fn default() -> Self {
        ObjectCfg {
            name: None,
            mesh: None,
            primitive: None,
            vertices: None,
            faces: FacesCfg::default(),
            flip_v: true,
            transform: TransformCfg::default(),
            lighting: true,
            shading: Shading::default(),
            color: [1.0; 4],
            material: MaterialCfg::default(),
            cull: Cull::default(),
            blend: BlendCfg::default(),
            depth_test: DepthTestCfg::default(),
            depth_write: true,
            alpha_test: None,
            perspective_correction: HintCfg::default(),
            unit: Vec::new(),
            unwrap: false,
            bump: None,
            normal_map: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pipeline::{DrawState, EnvMode};
    use crate::sampler::SamplerState;

    #[test]
    fn every_scene_default_is_the_gl_default_it_names() {
        // Texture parameters: GL's sampler object defaults (Table 23.23).
        let t = TextureCfg::default();
        let gl = SamplerState::default();
        assert_eq!(
            (t.wrap_s, t.wrap_t, t.wrap_r),
            (gl.wrap_s, gl.wrap_t, gl.wrap_r)
        );
        assert_eq!(t.min_filter, MinFilter::NearestMipmapLinear);
        assert_eq!((t.min_filter, t.mag_filter), (gl.min_filter, gl.mag_filter));
        assert_eq!(
            Vec::from(t.border_color),
            gl.border_color.to_array().to_vec()
        );
        assert_eq!((t.min_lod, t.max_lod), (gl.min_lod, gl.max_lod));
        assert_eq!(
            (t.lod_bias, t.max_anisotropy),
            (gl.lod_bias, gl.max_anisotropy)
        );
        assert_eq!((t.base_level, t.max_level), (0, 1000));
        assert_eq!(t.format, BaseFormat::Rgba);
        // Texture environment: MODULATE and GL's COMBINE state.
        let u = UnitCfg::default();
        assert_eq!(u.env, EnvName::Modulate);
        let cb = Combine::default();
        assert_eq!((u.combine_rgb, u.combine_alpha), (cb.rgb, cb.alpha));
        assert_eq!(
            u.sources.iter().map(|s| s.0).collect::<Vec<_>>(),
            cb.src_rgb
        );
        assert_eq!(
            u.sources_alpha.iter().map(|s| s.0).collect::<Vec<_>>(),
            cb.src_alpha
        );
        assert_eq!(u.operands, cb.op_rgb);
        assert_eq!(u.operands_alpha, cb.op_alpha);
        assert_eq!((u.rgb_scale, u.alpha_scale), (cb.rgb_scale, cb.alpha_scale));
        assert_eq!(u.env_color, [0.0; 4]);
        assert!(matches!(EnvMode::default(), EnvMode::Modulate));
        // TEXTURE_GEN_MODE's initial value is EYE_LINEAR.
        assert_eq!(GenCfg::default().mode, GenMode::EyeLinear);
        // Per-object state: what a fresh GL context has (depth test LESS when enabled,
        // depth writes on, smooth shading, no culling, no blending).
        let o = ObjectCfg::default();
        let st = DrawState::new(1, 1);
        assert_eq!(o.depth_test.0, Some(CompareFunc::Less));
        assert_eq!(o.depth_write, st.depth_write);
        assert_eq!(o.shading, st.shading);
        assert_eq!(o.cull, st.cull);
        assert_eq!(o.blend, BlendCfg::None);
        assert_eq!(st.blend, None);
        // Material and lights: glMaterial's and light 0's initial values.
        let m = MaterialCfg::default();
        assert_eq!(
            (m.ambient, m.diffuse, m.specular, m.emission, m.shininess),
            (
                [0.2, 0.2, 0.2, 1.0],
                [0.8, 0.8, 0.8, 1.0],
                [0.0, 0.0, 0.0, 1.0],
                [0.0, 0.0, 0.0, 1.0],
                0.0
            )
        );
        let l = LightCfg::default();
        assert_eq!(
            (l.spot_cutoff, l.spot_exponent, l.constant_attenuation),
            (180.0, 0.0, 1.0)
        );
        assert_eq!(LightModel::default().global_ambient, [0.2, 0.2, 0.2, 1.0]);
    }
}
