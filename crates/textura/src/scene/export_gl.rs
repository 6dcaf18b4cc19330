//! `textura export-gl`: a scene as the standalone C program that draws it with legacy OpenGL
//! (the calls the lecture teaches) into an OSMesa context, writes the frame and times it.
//!
//! The program is made from the scene's draw list ([`Prepared::draw_list`]), the very states
//! textura renders, so every GL call has a textura field behind it: glTexImage2D for every
//! level of every face (the texels as stored: RGBA8, sRGB8 or float, rows from t = 0, which
//! is GL's order too), glTexParameter for the sampler, glTexEnv (with COMBINE's sources and
//! operands), glTexGen (eye planes given under an identity modelview, as textura holds them in
//! eye space), the texture matrix, glLight (positions in eye space: identity modelview) and
//! glMaterial, the modelview and projection matrices (glLoadMatrixf: glam is column-major like
//! GL), depth, blending, alpha test, culling, scissor, and one vertex array per part drawn with
//! glDrawElements. The data (vertices, indices, texels) is one byte array in the program,
//! little-endian, read in place.
//!
//! What fixed-function GL cannot express is refused by name: per-fragment lighting (`shading =
//! "phong"`), bump and normal maps, two-stage mappings and environment lookups by direction
//! (textura's per-fragment features), tiled textures, a background environment, an RGBA32F
//! colour buffer.
//!
//! The program: `./scene [frames] [out.ppm]` renders one warm-up frame and `frames` timed ones
//! (default 20; each glClear + the draws + glFinish, as `textura bench render` times them),
//! prints `<ms> ms/frame` (the median) last, and writes the last frame as a binary PPM (top row
//! first) when given a path. Build it with `cc -O2 scene.c -o scene -lOSMesa -lGL`.

use std::fmt::Write as _;

use glam::{Mat4, Vec4};

use super::{DrawItem, Prepared};
use crate::error::{Error, Result};
use crate::pipeline::{
    BlendFactor, CombineFn, CompareFunc, Cull, DrawState, EnvMode, Operand, Shading, Source, TexGen,
};
use crate::sampler::{MagFilter, MinFilter, Wrap};
use crate::texture::{BaseFormat, Encoding, Target, Texture};

/// The C program that renders `scene` with OpenGL through OSMesa (see the module's
/// introduction); `title` names it in its first comment.
pub fn export_gl(scene: &Prepared, title: &str) -> Result<String> {
    if scene.hdr {
        return Err(Error::invalid(
            "output.framebuffer",
            "the scene renders into an RGBA32F colour buffer; the exported program's OSMesa buffer is RGBA8 (set output.framebuffer = \"rgba8\" to export it)",
        ));
    }
    let (clear, items) = scene.draw_list()?;
    for it in &items {
        expressible(it)?;
    }
    let mut blob = Blob::default();
    // Textures, each once, in order of first use.
    let mut textures: Vec<&Texture> = Vec::new();
    let mut tex_code = String::new();
    for it in &items {
        for u in &it.state.units {
            let t = u.texture.texture();
            if !textures.iter().any(|x| std::ptr::eq(*x, t)) {
                let k = textures.len();
                textures.push(t);
                upload(&mut tex_code, &mut blob, k, t);
            }
        }
    }
    let mut draw_code = String::new();
    let c = clear;
    let _ = writeln!(
        draw_code,
        "    glClearColor({}, {}, {}, {});\n    glClearDepth(1.0);\n    glDepthMask(GL_TRUE);\n    glDisable(GL_SCISSOR_TEST);\n    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);",
        f(c.x),
        f(c.y),
        f(c.z),
        f(c.w)
    );
    for it in &items {
        draw(&mut draw_code, &mut blob, it, &textures);
    }
    let mut out = String::new();
    let _ = write!(
        out,
        "/* {title}: exported by textura export-gl. The scene drawn with legacy OpenGL into an\n * OSMesa context ({w}x{h}, RGBA8, 24-bit depth, no stencil).\n *\n *   cc -O2 scene.c -o scene -lOSMesa -lGL\n *   LP_NUM_THREADS=2 ./scene [frames] [out.ppm]\n *\n * Prints \"<ms> ms/frame\" (the median of the timed frames after one warm-up frame) last. */\n",
        w = scene.width,
        h = scene.height
    );
    out.push_str(PRELUDE);
    blob.write_c(&mut out);
    let _ = write!(
        out,
        "\nstatic GLuint tex[{n}];\n\nstatic void setup(void) {{\n    glGenTextures({n}, tex);\n{tex_code}    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);\n    glEnable(GL_NORMALIZE);\n}}\n\nstatic void frame(void) {{\n{draw_code}}}\n",
        n = textures.len().max(1),
    );
    let _ = write!(out, "{}", main_fn(scene.width, scene.height));
    Ok(out)
}

/// Refuses what fixed-function GL cannot draw, naming the object and why.
fn expressible(it: &DrawItem<'_>) -> Result<()> {
    let o = it.object;
    let st = &it.state;
    let mut refusals = vec![
        (
            st.shading == Shading::Phong && st.lighting.is_some(),
            format!("object[{o}].shading"),
            "\"phong\" lights every fragment; fixed-function GL lights the vertices (use \"gouraud\")",
        ),
        (
            st.surface.is_some(),
            format!("object[{o}]"),
            "a bump or normal map perturbs the normal per fragment, which fixed-function GL cannot do",
        ),
    ];
    for (k, u) in st.units.iter().enumerate() {
        let field = format!("object[{o}].unit[{k}]");
        refusals.extend([
            (
                u.mapping.is_some(),
                format!("{field}.mapping"),
                "two-stage mapping is textura's; GL has texgen (object_linear, eye_linear, sphere_map, reflection_map, normal_map)",
            ),
            (
                u.environment.is_some(),
                format!("{field}.texture"),
                "an environment looked up by direction is textura's; GL addresses cube and sphere maps through texgen (reflection_map, sphere_map)",
            ),
            (
                u.texture.texture().tiling().is_some(),
                format!("{field}.texture"),
                "a tiled texture (tiling = stochastic | wang) blends or remaps its lookups, which fixed-function GL cannot do",
            ),
        ]);
    }
    match refusals.into_iter().find(|r| r.0) {
        Some((_, field, why)) => Err(Error::invalid(field, why)),
        None => Ok(()),
    }
}

/// The C texts every program shares: headers, the clock, the median.
const PRELUDE: &str = r#"#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#ifndef GL_MIRROR_CLAMP_TO_EDGE
#define GL_MIRROR_CLAMP_TO_EDGE 0x8743
#endif
#ifndef GL_TEXTURE_MAX_ANISOTROPY_EXT
#define GL_TEXTURE_MAX_ANISOTROPY_EXT 0x84FE
#endif

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec + t.tv_nsec * 1e-9;
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Little-endian data, read in place: vertex arrays, indices, texels. */
#define AT(off) ((const void *)(blob + (off)))
"#;

fn main_fn(w: u32, h: u32) -> String {
    format!(
        r#"
int main(int argc, char **argv) {{
    int frames = argc > 1 ? atoi(argv[1]) : 20;
    const char *out = argc > 2 ? argv[2] : NULL;
    if (frames < 1) frames = 1;
    OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    unsigned char *buf = malloc((size_t){w} * {h} * 4);
    if (!ctx || !buf || !OSMesaMakeCurrent(ctx, buf, GL_UNSIGNED_BYTE, {w}, {h})) {{
        fprintf(stderr, "cannot create an OSMesa context\n");
        return 1;
    }}
    fprintf(stderr, "GL_RENDERER: %s\n", glGetString(GL_RENDERER));
    setup();
    double *times = malloc(sizeof(double) * (frames + 1));
    for (int f = 0; f <= frames; f++) {{
        double t0 = now();
        frame();
        glFinish();
        times[f] = now() - t0;
    }}
    GLenum e = glGetError();
    if (e != GL_NO_ERROR) fprintf(stderr, "GL error 0x%x\n", e);
    qsort(times + 1, frames, sizeof(double), cmp);
    if (out) {{
        FILE *fp = fopen(out, "wb");
        if (!fp) {{
            fprintf(stderr, "cannot write %s\n", out);
            return 1;
        }}
        fprintf(fp, "P6\n%d %d\n255\n", {w}, {h});
        for (int y = {h} - 1; y >= 0; y--)
            for (int x = 0; x < {w}; x++) fwrite(buf + 4 * ((size_t)y * {w} + x), 1, 3, fp);
        fclose(fp);
    }}
    printf("%.3f ms/frame\n", times[1 + frames / 2] * 1e3);
    OSMesaDestroyContext(ctx);
    return e != GL_NO_ERROR;
}}
"#
    )
}

/// The program's data: one byte array, each piece 16-byte aligned.
#[derive(Default)]
struct Blob {
    bytes: Vec<u8>,
}

impl Blob {
    fn push(&mut self, data: &[u8]) -> usize {
        while !self.bytes.len().is_multiple_of(16) {
            self.bytes.push(0);
        }
        let at = self.bytes.len();
        self.bytes.extend_from_slice(data);
        at
    }

    fn floats(&mut self, v: impl IntoIterator<Item = f32>) -> usize {
        let b: Vec<u8> = v.into_iter().flat_map(f32::to_le_bytes).collect();
        self.push(&b)
    }

    fn write_c(&self, out: &mut String) {
        let _ = writeln!(
            out,
            "\nstatic const _Alignas(16) unsigned char blob[{}] = {{",
            self.bytes.len().max(1)
        );
        for line in self.bytes.chunks(24) {
            out.push_str("   ");
            for b in line {
                let _ = write!(out, " {b},");
            }
            out.push('\n');
        }
        if self.bytes.is_empty() {
            out.push_str("    0\n");
        }
        out.push_str("};\n");
    }
}

/// A float as C reads it back exactly.
fn f(v: f32) -> String {
    let s = format!("{v:?}");
    if s.contains('.') || s.contains('e') || s.contains("inf") || s.contains("NaN") {
        format!("{s}f")
    } else {
        format!("{s}.0f")
    }
}

fn v4(v: Vec4) -> String {
    format!("{{{}, {}, {}, {}}}", f(v.x), f(v.y), f(v.z), f(v.w))
}

fn mat(m: &Mat4) -> String {
    let a = m.to_cols_array();
    let items: Vec<String> = a.iter().map(|&x| f(x)).collect();
    format!("{{{}}}", items.join(", "))
}

fn wrap(w: Wrap) -> &'static str {
    match w {
        Wrap::Repeat => "GL_REPEAT",
        Wrap::MirroredRepeat => "GL_MIRRORED_REPEAT",
        Wrap::ClampToEdge => "GL_CLAMP_TO_EDGE",
        Wrap::ClampToBorder => "GL_CLAMP_TO_BORDER",
        Wrap::MirrorClampToEdge => "GL_MIRROR_CLAMP_TO_EDGE",
        Wrap::Clamp => "GL_CLAMP",
    }
}

fn min_filter(m: MinFilter) -> &'static str {
    match m {
        MinFilter::Nearest => "GL_NEAREST",
        MinFilter::Linear => "GL_LINEAR",
        MinFilter::NearestMipmapNearest => "GL_NEAREST_MIPMAP_NEAREST",
        MinFilter::LinearMipmapNearest => "GL_LINEAR_MIPMAP_NEAREST",
        MinFilter::NearestMipmapLinear => "GL_NEAREST_MIPMAP_LINEAR",
        MinFilter::LinearMipmapLinear => "GL_LINEAR_MIPMAP_LINEAR",
    }
}

/// The sized internal format of a texture (its base format in its encoding).
fn internal_format(b: BaseFormat, e: Encoding) -> &'static str {
    match (e, b) {
        (Encoding::Unorm8, BaseFormat::Alpha) => "GL_ALPHA8",
        (Encoding::Unorm8, BaseFormat::Luminance) => "GL_LUMINANCE8",
        (Encoding::Unorm8, BaseFormat::LuminanceAlpha) => "GL_LUMINANCE8_ALPHA8",
        (Encoding::Unorm8, BaseFormat::Intensity) => "GL_INTENSITY8",
        (Encoding::Unorm8, BaseFormat::Red) => "GL_R8",
        (Encoding::Unorm8, BaseFormat::Rg) => "GL_RG8",
        (Encoding::Unorm8, BaseFormat::Rgb) => "GL_RGB8",
        (Encoding::Unorm8, BaseFormat::Rgba) => "GL_RGBA8",
        (Encoding::Srgb8, BaseFormat::Luminance) => "GL_SLUMINANCE8",
        (Encoding::Srgb8, BaseFormat::LuminanceAlpha) => "GL_SLUMINANCE8_ALPHA8",
        (Encoding::Srgb8, BaseFormat::Rgb) => "GL_SRGB8",
        (Encoding::Srgb8, _) => "GL_SRGB8_ALPHA8",
        (Encoding::Float32, BaseFormat::Alpha) => "GL_ALPHA32F_ARB",
        (Encoding::Float32, BaseFormat::Luminance) => "GL_LUMINANCE32F_ARB",
        (Encoding::Float32, BaseFormat::LuminanceAlpha) => "GL_LUMINANCE_ALPHA32F_ARB",
        (Encoding::Float32, BaseFormat::Intensity) => "GL_INTENSITY32F_ARB",
        (Encoding::Float32, BaseFormat::Red) => "GL_R32F",
        (Encoding::Float32, BaseFormat::Rg) => "GL_RG32F",
        (Encoding::Float32, BaseFormat::Rgb) => "GL_RGB32F",
        (Encoding::Float32, BaseFormat::Rgba) => "GL_RGBA32F",
    }
}

fn target(t: Target) -> &'static str {
    match t {
        Target::Texture1D => "GL_TEXTURE_1D",
        Target::Texture2D => "GL_TEXTURE_2D",
        Target::CubeMap => "GL_TEXTURE_CUBE_MAP",
    }
}

/// glTexImage for every level of every face of texture `k`.
fn upload(code: &mut String, blob: &mut Blob, k: usize, t: &Texture) {
    let tg = target(t.target());
    let _ = writeln!(code, "    glBindTexture({tg}, tex[{k}]);");
    let fmt = internal_format(t.base_format(), t.encoding());
    for face in 0..t.face_count() {
        let img_target = match t.target() {
            Target::CubeMap => format!("GL_TEXTURE_CUBE_MAP_POSITIVE_X + {face}"),
            _ => tg.to_string(),
        };
        for (level, img) in t.levels(face).iter().enumerate() {
            let (at, ty) = match img.stored_bytes() {
                Some(b) => (blob.push(b.as_flattened()), "GL_UNSIGNED_BYTE"),
                None => (
                    blob.floats(img.texels().iter().flat_map(|c| c.to_array())),
                    "GL_FLOAT",
                ),
            };
            let (w, h) = (img.width(), img.height());
            if t.target() == Target::Texture1D {
                let _ = writeln!(
                    code,
                    "    glTexImage1D(GL_TEXTURE_1D, {level}, {fmt}, {w}, 0, GL_RGBA, {ty}, AT({at}));"
                );
            } else {
                let _ = writeln!(
                    code,
                    "    glTexImage2D({img_target}, {level}, {fmt}, {w}, {h}, 0, GL_RGBA, {ty}, AT({at}));"
                );
            }
        }
    }
    let _ = writeln!(
        code,
        "    glTexParameteri({tg}, GL_TEXTURE_BASE_LEVEL, {});\n    glTexParameteri({tg}, GL_TEXTURE_MAX_LEVEL, {});",
        t.base_level(),
        t.max_level()
    );
}

/// The sampler state of texture `k` (GL keeps it in the texture object: set at each bind, as
/// two units may bind one texture with the same state).
fn sampler(code: &mut String, tg: &str, s: &crate::sampler::SamplerState) {
    let _ = writeln!(
        code,
        "    glTexParameteri({tg}, GL_TEXTURE_WRAP_S, {});\n    glTexParameteri({tg}, GL_TEXTURE_WRAP_T, {});\n    glTexParameteri({tg}, GL_TEXTURE_WRAP_R, {});",
        wrap(s.wrap_s),
        wrap(s.wrap_t),
        wrap(s.wrap_r)
    );
    let mag = match s.mag_filter {
        MagFilter::Nearest => "GL_NEAREST",
        MagFilter::Linear => "GL_LINEAR",
    };
    let _ = writeln!(
        code,
        "    glTexParameteri({tg}, GL_TEXTURE_MIN_FILTER, {});\n    glTexParameteri({tg}, GL_TEXTURE_MAG_FILTER, {mag});",
        min_filter(s.min_filter)
    );
    let _ = writeln!(
        code,
        "    {{ static const GLfloat b[4] = {}; glTexParameterfv({tg}, GL_TEXTURE_BORDER_COLOR, b); }}",
        v4(s.border_color)
    );
    let _ = writeln!(
        code,
        "    glTexParameterf({tg}, GL_TEXTURE_MIN_LOD, {});\n    glTexParameterf({tg}, GL_TEXTURE_MAX_LOD, {});\n    glTexParameterf({tg}, GL_TEXTURE_LOD_BIAS, {});\n    glTexParameterf({tg}, GL_TEXTURE_MAX_ANISOTROPY_EXT, {});",
        f(s.min_lod),
        f(s.max_lod),
        f(s.lod_bias),
        f(s.max_anisotropy)
    );
    if tg == "GL_TEXTURE_CUBE_MAP" {
        let on = if s.cube_seamless {
            "glEnable"
        } else {
            "glDisable"
        };
        let _ = writeln!(code, "    {on}(GL_TEXTURE_CUBE_MAP_SEAMLESS);");
    }
}

fn compare(c: CompareFunc) -> &'static str {
    match c {
        CompareFunc::Never => "GL_NEVER",
        CompareFunc::Less => "GL_LESS",
        CompareFunc::Equal => "GL_EQUAL",
        CompareFunc::LEqual => "GL_LEQUAL",
        CompareFunc::Greater => "GL_GREATER",
        CompareFunc::NotEqual => "GL_NOTEQUAL",
        CompareFunc::GEqual => "GL_GEQUAL",
        CompareFunc::Always => "GL_ALWAYS",
    }
}

fn blend_factor(b: BlendFactor) -> &'static str {
    match b {
        BlendFactor::Zero => "GL_ZERO",
        BlendFactor::One => "GL_ONE",
        BlendFactor::SrcColor => "GL_SRC_COLOR",
        BlendFactor::OneMinusSrcColor => "GL_ONE_MINUS_SRC_COLOR",
        BlendFactor::DstColor => "GL_DST_COLOR",
        BlendFactor::OneMinusDstColor => "GL_ONE_MINUS_DST_COLOR",
        BlendFactor::SrcAlpha => "GL_SRC_ALPHA",
        BlendFactor::OneMinusSrcAlpha => "GL_ONE_MINUS_SRC_ALPHA",
        BlendFactor::DstAlpha => "GL_DST_ALPHA",
        BlendFactor::OneMinusDstAlpha => "GL_ONE_MINUS_DST_ALPHA",
    }
}

fn combine_fn(c: CombineFn) -> &'static str {
    match c {
        CombineFn::Replace => "GL_REPLACE",
        CombineFn::Modulate => "GL_MODULATE",
        CombineFn::Add => "GL_ADD",
        CombineFn::AddSigned => "GL_ADD_SIGNED",
        CombineFn::Interpolate => "GL_INTERPOLATE",
        CombineFn::Subtract => "GL_SUBTRACT",
        CombineFn::Dot3Rgb => "GL_DOT3_RGB",
        CombineFn::Dot3Rgba => "GL_DOT3_RGBA",
    }
}

fn source(s: Source) -> String {
    match s {
        Source::Texture => "GL_TEXTURE".into(),
        Source::TextureUnit(n) => format!("GL_TEXTURE0 + {n}"),
        Source::Constant => "GL_CONSTANT".into(),
        Source::PrimaryColor => "GL_PRIMARY_COLOR".into(),
        Source::Previous => "GL_PREVIOUS".into(),
    }
}

fn operand(o: Operand) -> &'static str {
    match o {
        Operand::SrcColor => "GL_SRC_COLOR",
        Operand::OneMinusSrcColor => "GL_ONE_MINUS_SRC_COLOR",
        Operand::SrcAlpha => "GL_SRC_ALPHA",
        Operand::OneMinusSrcAlpha => "GL_ONE_MINUS_SRC_ALPHA",
    }
}

fn on(code: &mut String, cap: &str, enabled: bool) {
    let verb = if enabled { "glEnable" } else { "glDisable" };
    let _ = writeln!(code, "    {verb}({cap});");
}

/// The GL state of one draw and the draw itself.
fn draw(code: &mut String, blob: &mut Blob, it: &DrawItem<'_>, textures: &[&Texture]) {
    let st: &DrawState<'_> = &it.state;
    let _ = writeln!(code, "    /* object[{}] \"{}\" */", it.object, it.name);
    let vp = st.viewport;
    let _ = writeln!(
        code,
        "    glViewport({}, {}, {}, {});\n    glDepthRange({}, {});",
        vp.x as i32, vp.y as i32, vp.width as i32, vp.height as i32, vp.depth_near, vp.depth_far
    );
    let _ = writeln!(
        code,
        "    {{ static const GLfloat m[16] = {}; glMatrixMode(GL_PROJECTION); glLoadMatrixf(m); }}",
        mat(&st.clip_from_eye)
    );
    // Lights and eye planes are in eye space: given under an identity modelview.
    let _ = writeln!(
        code,
        "    glMatrixMode(GL_MODELVIEW);\n    glLoadIdentity();"
    );
    match &st.lighting {
        Some(l) => {
            on(code, "GL_LIGHTING", true);
            let _ = writeln!(
                code,
                "    {{ static const GLfloat a[4] = {}; glLightModelfv(GL_LIGHT_MODEL_AMBIENT, a); }}\n    glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, {});\n    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, {});\n    glLightModeli(GL_LIGHT_MODEL_COLOR_CONTROL, {});",
                v4(l.global_ambient),
                l.local_viewer as u8,
                l.two_side as u8,
                if l.separate_specular { "GL_SEPARATE_SPECULAR_COLOR" } else { "GL_SINGLE_COLOR" }
            );
            for i in 0..8 {
                let cap = format!("GL_LIGHT{i}");
                match l.lights.get(i) {
                    Some(li) => {
                        on(code, &cap, true);
                        for (name, v) in [
                            ("GL_AMBIENT", li.ambient),
                            ("GL_DIFFUSE", li.diffuse),
                            ("GL_SPECULAR", li.specular),
                            ("GL_POSITION", li.position),
                            ("GL_SPOT_DIRECTION", li.spot_direction.extend(0.0)),
                        ] {
                            let _ = writeln!(
                                code,
                                "    {{ static const GLfloat v[4] = {}; glLightfv({cap}, {name}, v); }}",
                                v4(v)
                            );
                        }
                        for (name, v) in [
                            ("GL_SPOT_EXPONENT", li.spot_exponent),
                            ("GL_SPOT_CUTOFF", li.spot_cutoff),
                            ("GL_CONSTANT_ATTENUATION", li.constant_attenuation),
                            ("GL_LINEAR_ATTENUATION", li.linear_attenuation),
                            ("GL_QUADRATIC_ATTENUATION", li.quadratic_attenuation),
                        ] {
                            let _ = writeln!(code, "    glLightf({cap}, {name}, {});", f(v));
                        }
                    }
                    None => on(code, &cap, false),
                }
            }
            let mut mats = vec![("GL_FRONT", st.material)];
            mats.push(("GL_BACK", st.back_material.unwrap_or(st.material)));
            for (face, m) in mats {
                for (name, v) in [
                    ("GL_AMBIENT", m.ambient),
                    ("GL_DIFFUSE", m.diffuse),
                    ("GL_SPECULAR", m.specular),
                    ("GL_EMISSION", m.emission),
                ] {
                    let _ = writeln!(
                        code,
                        "    {{ static const GLfloat v[4] = {}; glMaterialfv({face}, {name}, v); }}",
                        v4(v)
                    );
                }
                let _ = writeln!(
                    code,
                    "    glMaterialf({face}, GL_SHININESS, {});",
                    f(m.shininess)
                );
            }
        }
        None => on(code, "GL_LIGHTING", false),
    }
    let shade = if st.shading == Shading::Flat {
        "GL_FLAT"
    } else {
        "GL_SMOOTH"
    };
    let _ = writeln!(code, "    glShadeModel({shade});");
    let hint = if st.perspective_correct {
        "GL_NICEST"
    } else {
        "GL_FASTEST"
    };
    let _ = writeln!(code, "    glHint(GL_PERSPECTIVE_CORRECTION_HINT, {hint});");
    // Per-fragment operations.
    match st.cull {
        Cull::None => on(code, "GL_CULL_FACE", false),
        c => {
            on(code, "GL_CULL_FACE", true);
            let face = if c == Cull::Back {
                "GL_BACK"
            } else {
                "GL_FRONT"
            };
            let _ = writeln!(code, "    glCullFace({face});\n    glFrontFace(GL_CCW);");
        }
    }
    match st.depth_test {
        Some(func) => {
            on(code, "GL_DEPTH_TEST", true);
            let _ = writeln!(code, "    glDepthFunc({});", compare(func));
        }
        None => on(code, "GL_DEPTH_TEST", false),
    }
    let _ = writeln!(
        code,
        "    glDepthMask({});",
        if st.depth_write {
            "GL_TRUE"
        } else {
            "GL_FALSE"
        }
    );
    match st.blend {
        Some((s, d)) => {
            on(code, "GL_BLEND", true);
            let _ = writeln!(
                code,
                "    glBlendFunc({}, {});",
                blend_factor(s),
                blend_factor(d)
            );
        }
        None => on(code, "GL_BLEND", false),
    }
    match st.alpha_test {
        Some((func, r)) => {
            on(code, "GL_ALPHA_TEST", true);
            let _ = writeln!(code, "    glAlphaFunc({}, {});", compare(func), f(r));
        }
        None => on(code, "GL_ALPHA_TEST", false),
    }
    match st.scissor {
        Some([x, y, w, h]) => {
            on(code, "GL_SCISSOR_TEST", true);
            let _ = writeln!(code, "    glScissor({x}, {y}, {w}, {h});");
        }
        None => on(code, "GL_SCISSOR_TEST", false),
    }
    // Texture units.
    for k in 0..8usize {
        let _ = writeln!(code, "    glActiveTexture(GL_TEXTURE0 + {k});");
        for cap in ["GL_TEXTURE_1D", "GL_TEXTURE_2D", "GL_TEXTURE_CUBE_MAP"] {
            on(code, cap, false);
        }
        for c in [
            "GL_TEXTURE_GEN_S",
            "GL_TEXTURE_GEN_T",
            "GL_TEXTURE_GEN_R",
            "GL_TEXTURE_GEN_Q",
        ] {
            on(code, c, false);
        }
        let Some(u) = st.units.get(k) else {
            continue;
        };
        let t = u.texture.texture();
        let idx = textures
            .iter()
            .position(|x| std::ptr::eq(*x, t))
            .unwrap_or(0);
        let tg = target(t.target());
        on(code, tg, true);
        let _ = writeln!(code, "    glBindTexture({tg}, tex[{idx}]);");
        sampler(code, tg, u.texture.state());
        let _ = writeln!(
            code,
            "    glTexEnvf(GL_TEXTURE_FILTER_CONTROL, GL_TEXTURE_LOD_BIAS, {});",
            f(u.lod_bias)
        );
        let _ = writeln!(
            code,
            "    {{ static const GLfloat c[4] = {}; glTexEnvfv(GL_TEXTURE_ENV, GL_TEXTURE_ENV_COLOR, c); }}",
            v4(u.env_color)
        );
        let mode = match u.env {
            EnvMode::Replace => "GL_REPLACE",
            EnvMode::Modulate => "GL_MODULATE",
            EnvMode::Decal => "GL_DECAL",
            EnvMode::Blend => "GL_BLEND",
            EnvMode::Add => "GL_ADD",
            EnvMode::Combine(_) => "GL_COMBINE",
        };
        let _ = writeln!(
            code,
            "    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, {mode});"
        );
        if let EnvMode::Combine(c) = u.env {
            let _ = writeln!(
                code,
                "    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_RGB, {});\n    glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_ALPHA, {});\n    glTexEnvf(GL_TEXTURE_ENV, GL_RGB_SCALE, {});\n    glTexEnvf(GL_TEXTURE_ENV, GL_ALPHA_SCALE, {});",
                combine_fn(c.rgb),
                combine_fn(c.alpha),
                f(c.rgb_scale),
                f(c.alpha_scale)
            );
            for i in 0..3 {
                let _ = writeln!(
                    code,
                    "    glTexEnvi(GL_TEXTURE_ENV, GL_SRC{i}_RGB, {});\n    glTexEnvi(GL_TEXTURE_ENV, GL_SRC{i}_ALPHA, {});\n    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND{i}_RGB, {});\n    glTexEnvi(GL_TEXTURE_ENV, GL_OPERAND{i}_ALPHA, {});",
                    source(c.src_rgb[i]),
                    source(c.src_alpha[i]),
                    operand(c.op_rgb[i]),
                    operand(c.op_alpha[i])
                );
            }
        }
        for (i, g) in u.texgen.iter().enumerate() {
            let Some(g) = g else { continue };
            let coord = ["GL_S", "GL_T", "GL_R", "GL_Q"][i];
            let cap = [
                "GL_TEXTURE_GEN_S",
                "GL_TEXTURE_GEN_T",
                "GL_TEXTURE_GEN_R",
                "GL_TEXTURE_GEN_Q",
            ][i];
            let (gmode, plane) = match g {
                TexGen::ObjectLinear(p) => ("GL_OBJECT_LINEAR", Some(("GL_OBJECT_PLANE", *p))),
                TexGen::EyeLinear(p) => ("GL_EYE_LINEAR", Some(("GL_EYE_PLANE", *p))),
                TexGen::SphereMap => ("GL_SPHERE_MAP", None),
                TexGen::ReflectionMap => ("GL_REFLECTION_MAP", None),
                TexGen::NormalMap => ("GL_NORMAL_MAP", None),
            };
            let _ = writeln!(
                code,
                "    glTexGeni({coord}, GL_TEXTURE_GEN_MODE, {gmode});"
            );
            if let Some((pname, p)) = plane {
                let _ = writeln!(
                    code,
                    "    {{ static const GLfloat p[4] = {}; glTexGenfv({coord}, {pname}, p); }}",
                    v4(p)
                );
            }
            on(code, cap, true);
        }
        let _ = writeln!(
            code,
            "    {{ static const GLfloat m[16] = {}; glMatrixMode(GL_TEXTURE); glLoadMatrixf(m); glMatrixMode(GL_MODELVIEW); }}",
            mat(&u.matrix)
        );
    }
    // The modelview after the eye-space state, then the arrays and the draw.
    let _ = writeln!(
        code,
        "    {{ static const GLfloat m[16] = {}; glLoadMatrixf(m); }}",
        mat(&st.eye_from_object)
    );
    let c = st.color.unwrap_or(Vec4::ONE);
    let _ = writeln!(
        code,
        "    glColor4f({}, {}, {}, {});",
        f(c.x),
        f(c.y),
        f(c.z),
        f(c.w)
    );
    let m = it.mesh;
    let pos = blob.floats(m.vertices.iter().flat_map(|v| v.position.to_array()));
    let nor = blob.floats(m.vertices.iter().flat_map(|v| v.normal.to_array()));
    let idx = blob.push(
        &m.triangles
            .iter()
            .flat_map(|t| t.iter().flat_map(|i| i.to_le_bytes()))
            .collect::<Vec<u8>>(),
    );
    let _ = writeln!(
        code,
        "    glEnableClientState(GL_VERTEX_ARRAY);\n    glVertexPointer(3, GL_FLOAT, 0, AT({pos}));\n    glEnableClientState(GL_NORMAL_ARRAY);\n    glNormalPointer(GL_FLOAT, 0, AT({nor}));\n    glDisableClientState(GL_COLOR_ARRAY);"
    );
    for k in 0..8usize {
        let _ = writeln!(code, "    glClientActiveTexture(GL_TEXTURE0 + {k});");
        match st.units.get(k) {
            Some(u) => {
                let set = u.texcoord;
                let tc = blob.floats(m.vertices.iter().flat_map(|v| v.texcoords[set].to_array()));
                let _ = writeln!(
                    code,
                    "    glEnableClientState(GL_TEXTURE_COORD_ARRAY);\n    glTexCoordPointer(4, GL_FLOAT, 0, AT({tc}));"
                );
            }
            None => {
                let _ = writeln!(code, "    glDisableClientState(GL_TEXTURE_COORD_ARRAY);");
            }
        }
    }
    let _ = writeln!(
        code,
        "    glDrawElements(GL_TRIANGLES, {}, GL_UNSIGNED_INT, AT({idx}));",
        m.triangles.len() * 3
    );
}
