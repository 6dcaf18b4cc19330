//! From a parsed scene file to pixels: textures, meshes and render state are built once
//! ([`Prepared`]), then [`Prepared::render`] draws every object in order.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec3, Vec4, Vec4Swizzles};

use super::config::*;
use super::meshes::{self, FileUnit};
use super::parse::{parse_file, Parsed};
use super::primitives;
use crate::error::{Error, Result};
use crate::pipeline::{
    self, transform, BlendFactor, Clear, Combine, CombineFn, CompareFunc, Cull, DrawState, EnvMode,
    Framebuffer, Light, Lighting, Material, Mesh, Operand, Shading, Source, TexGen, TextureUnit,
};
use crate::sampler::{MagFilter, MinFilter, SamplerState, Wrap};
use crate::texture::{self, procedural::Procedural, BaseFormat, Encoding, LoadOptions, Texture};

/// Largest output side.
pub const MAX_OUTPUT: i64 = 16384;

/// A texture unit ready to bind.
#[derive(Clone, Debug)]
struct UnitSpec {
    texture: Arc<Texture>,
    sampler: SamplerState,
    env: EnvMode,
    env_color: Vec4,
    texcoord: usize,
    texgen: [Option<TexGen>; 4],
    matrix: Mat4,
    lod_bias: f32,
}

#[derive(Clone, Debug)]
struct PreparedPart {
    mesh: Mesh,
    material: Material,
    units: Vec<UnitSpec>,
}

#[derive(Clone, Debug)]
struct PreparedObject {
    parts: Vec<PreparedPart>,
    model: Mat4,
    lighting: bool,
    shading: Shading,
    color: Vec4,
    cull: Cull,
    blend: Option<(BlendFactor, BlendFactor)>,
    depth_test: Option<CompareFunc>,
    depth_write: bool,
    alpha_test: Option<(CompareFunc, f32)>,
}

/// A scene with its files loaded: render it as often as needed.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// Output width.
    pub width: u32,
    /// Output height.
    pub height: u32,
    background: Vec4,
    projection: Mat4,
    view: Mat4,
    lighting: Lighting,
    objects: Vec<PreparedObject>,
    /// Warnings found while loading (unsupported mesh features and such).
    pub warnings: Vec<String>,
}

fn choose<T: Copy>(p: &Parsed, field: &str, value: &str, table: &[(&str, T)]) -> Result<T> {
    table
        .iter()
        .find(|(n, _)| *n == value)
        .map(|(_, v)| *v)
        .ok_or_else(|| {
            let names: Vec<&str> = table.iter().map(|(n, _)| *n).collect();
            p.error(
                field,
                format!(
                    "unknown value \"{value}\" (use one of: {})",
                    names.join(", ")
                ),
            )
        })
}

fn wrap(p: &Parsed, field: &str, v: &str) -> Result<Wrap> {
    let t: Vec<(&str, Wrap)> = Wrap::ALL.iter().map(|w| (w.name(), *w)).collect();
    choose(p, field, v, &t)
}

fn mat16(p: &Parsed, field: &str, m: &[f32]) -> Result<Mat4> {
    if m.len() != 16 || m.iter().any(|x| !x.is_finite()) {
        return Err(p.error(
            field,
            format!("needs 16 finite numbers (column-major), got {}", m.len()),
        ));
    }
    Ok(Mat4::from_cols_slice(m))
}

fn finite<const N: usize>(p: &Parsed, field: &str, v: [f32; N]) -> Result<[f32; N]> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        Err(p.error(field, "must be finite numbers"))
    }
}

fn procedural(p: &Parsed, field: &str, c: &ProceduralCfg) -> Result<texture::Image> {
    let a = Vec4::from(finite(p, &format!("{field}.color_a"), c.color_a)?);
    let b = Vec4::from(finite(p, &format!("{field}.color_b"), c.color_b)?);
    let proc = match c.kind.as_str() {
        "random" => Procedural::Random { seed: c.seed },
        "checker" => Procedural::Checker { checks: c.checks, a, b },
        "stripes" => Procedural::Stripes { count: c.count, a, b },
        "gradient" => Procedural::Gradient { a, b, vertical: c.vertical },
        "uv_grid" => Procedural::UvGrid { cells: c.cells },
        "bricks" => Procedural::Bricks { rows: c.rows, columns: c.columns, mortar: c.mortar, brick: a, mortar_color: b, seed: c.seed },
        "value_noise" => Procedural::ValueNoise { frequency: c.frequency, octaves: c.octaves, seed: c.seed },
        "perlin" => Procedural::Perlin { frequency: c.frequency, octaves: c.octaves, seed: c.seed },
        "spot" => Procedural::Spot { a, b, radius: c.radius, center: c.center },
        "bench" => Procedural::BenchPattern { seed: c.seed },
        k => {
            return Err(p.error(&format!("{field}.kind"), format!("unknown procedural kind \"{k}\" (use random, checker, stripes, gradient, uv_grid, bricks, value_noise, perlin, spot, bench)")))
        }
    };
    let w = c.width.unwrap_or(c.size);
    let h = c.height.unwrap_or(c.size);
    if !(1..=MAX_OUTPUT).contains(&w) || !(1..=MAX_OUTPUT).contains(&h) {
        return Err(p.error(
            &format!("{field}.size"),
            format!("{w}x{h} is outside 1..={MAX_OUTPUT}"),
        ));
    }
    proc.generate(w as u32, h as u32)
        .map_err(|e| p.error(field, e))
}

fn file(p: &Parsed, rel: &str) -> PathBuf {
    let path = Path::new(rel);
    if path.is_absolute() {
        path.to_path_buf()
    } else {
        p.dir().join(path)
    }
}

/// Loads the scene file at `path` with `--set` overrides and prepares it.
pub fn load(path: &Path, overrides: &[String]) -> Result<Prepared> {
    prepare(&parse_file(path, overrides)?, 0)
}

fn build_texture(
    p: &Parsed,
    i: usize,
    t: &TextureCfg,
    depth: usize,
) -> Result<(Arc<Texture>, SamplerState)> {
    let f = |k: &str| format!("texture[{i}].{k}");
    let min_filter = choose(
        p,
        &f("min_filter"),
        &t.min_filter,
        &MinFilter::ALL.map(|m| (m.name(), m)),
    )?;
    let mag_filter = choose(
        p,
        &f("mag_filter"),
        &t.mag_filter,
        &[
            ("nearest", MagFilter::Nearest),
            ("linear", MagFilter::Linear),
        ],
    )?;
    let sampler = SamplerState {
        wrap_s: wrap(p, &f("wrap_s"), &t.wrap_s)?,
        wrap_t: wrap(p, &f("wrap_t"), &t.wrap_t)?,
        wrap_r: wrap(p, &f("wrap_r"), &t.wrap_r)?,
        min_filter,
        mag_filter,
        border_color: Vec4::from(finite(p, &f("border_color"), t.border_color)?),
        min_lod: t.min_lod,
        max_lod: t.max_lod,
        lod_bias: t.lod_bias,
        max_anisotropy: t.max_anisotropy,
        cube_seamless: t.seamless,
    };
    sampler
        .validate()
        .map_err(|e| p.error(&format!("texture[{i}]"), e))?;
    let format = choose(
        p,
        &f("format"),
        &t.format,
        &BaseFormat::ALL.map(|b| (b.name(), b)),
    )?;
    let mipmaps = match t.mipmaps.as_deref() {
        None => min_filter.uses_mipmaps(),
        Some("generate") => true,
        Some("none") => false,
        Some(other) => {
            return Err(p.error(
                &f("mipmaps"),
                format!("unknown value \"{other}\" (use generate or none)"),
            ))
        }
    };
    let opts = LoadOptions {
        srgb: t.srgb,
        flip_y: t.flip_y,
        base_format: Some(format),
        ..LoadOptions::default()
    };
    let sources = [
        t.image.is_some(),
        t.procedural.is_some(),
        t.levels.is_some(),
        t.cube.is_some(),
        t.copy.is_some(),
    ]
    .iter()
    .filter(|&&b| b)
    .count();
    if sources != 1 {
        return Err(p.error(
            &format!("texture[{i}]"),
            "give exactly one of image, procedural, levels, cube, copy",
        ));
    }
    let at = |e: Error| p.error(&format!("texture[{i}]"), e);
    let expand = |img: texture::Image| {
        texture::Image::from_fn(img.width(), img.height(), |x, y| {
            format.expand(img.texel(x, y))
        })
        .map_err(at)
    };
    let chain = |img: texture::Image, enc: Encoding| {
        if mipmaps {
            texture::mipmap::generate(img, enc)
        } else {
            vec![img]
        }
    };
    let mut tex = if let Some(img) = &t.image {
        texture::load_texture(&texture::Source::Image(file(p, img)), &opts, mipmaps).map_err(at)?
    } else if let Some(levels) = &t.levels {
        texture::load_texture(
            &texture::Source::Levels(levels.iter().map(|l| file(p, l)).collect()),
            &opts,
            false,
        )
        .map_err(at)?
    } else if let Some(c) = &t.procedural {
        let img = expand(procedural(p, &f("procedural"), c)?)?;
        Texture::new_2d(chain(img, Encoding::Unorm8), format, Encoding::Unorm8).map_err(at)?
    } else if let Some(c) = &t.cube {
        let faces = [
            ("px", &c.px),
            ("nx", &c.nx),
            ("py", &c.py),
            ("ny", &c.ny),
            ("pz", &c.pz),
            ("nz", &c.nz),
        ];
        let mut chains = Vec::new();
        let mut enc = Encoding::Unorm8;
        for (name, face) in faces {
            let (img, e) = match face {
                FaceCfg::File(path) => {
                    let l = texture::load_image(&file(p, path), &opts)
                        .map_err(|e| p.error(&f(&format!("cube.{name}")), e))?;
                    (l.image, l.encoding)
                }
                FaceCfg::Procedural(c) => (
                    expand(procedural(p, &f(&format!("cube.{name}")), c)?)?,
                    Encoding::Unorm8,
                ),
            };
            enc = e;
            chains.push(chain(img, e));
        }
        let chains: [Vec<texture::Image>; 6] = chains
            .try_into()
            .map_err(|_| p.error(&f("cube"), "needs six faces"))?;
        Texture::new_cube(chains, format, enc).map_err(|e| p.error(&f("cube"), e))?
    } else {
        let c = t
            .copy
            .as_ref()
            .ok_or_else(|| p.error(&format!("texture[{i}]"), "no source"))?;
        if depth >= 4 {
            return Err(p.error(
                &f("copy.scene"),
                "scenes copied into textures nest more than 4 deep (a cycle?)",
            ));
        }
        let inner =
            parse_file(&file(p, &c.scene), &[]).map_err(|e| p.error(&f("copy.scene"), e))?;
        let (fb, _) = prepare(&inner, depth + 1)?.render()?;
        let (w, h) = (
            c.width.unwrap_or(fb.width()),
            c.height.unwrap_or(fb.height()),
        );
        let img = fb
            .copy_to_image(c.x, c.y, w, h)
            .map_err(|e| p.error(&f("copy"), e))?;
        // glCopyTexImage2D puts the bottom row at t = 0; textura's convention for every source
        // is t = 0 at the picture's top unless flip_y, so the copy is flipped by default.
        let img = if t.flip_y { img } else { img.flipped_rows() };
        Texture::new_2d(
            chain(expand(img)?, Encoding::Unorm8),
            format,
            Encoding::Unorm8,
        )
        .map_err(at)?
    };
    tex.set_level_range(t.base_level, t.max_level);
    Ok((Arc::new(tex), sampler))
}

fn parse_gen(p: &Parsed, field: &str, g: &GenCfg) -> Result<TexGen> {
    let plane = |d: [f32; 4]| -> Result<Vec4> {
        Ok(Vec4::from(finite(
            p,
            &format!("{field}.plane"),
            g.plane.unwrap_or(d),
        )?))
    };
    let default_plane = match field.chars().last() {
        Some('s') => [1.0, 0.0, 0.0, 0.0],
        Some('t') => [0.0, 1.0, 0.0, 0.0],
        _ => [0.0; 4],
    };
    Ok(match g.mode.as_str() {
        "object_linear" => TexGen::ObjectLinear(plane(default_plane)?),
        "eye_linear" => TexGen::EyeLinear(plane(default_plane)?),
        "sphere_map" => TexGen::SphereMap,
        "reflection_map" => TexGen::ReflectionMap,
        "normal_map" => TexGen::NormalMap,
        m => return Err(p.error(&format!("{field}.mode"), format!("unknown texgen mode \"{m}\" (use object_linear, eye_linear, sphere_map, reflection_map, normal_map)"))),
    })
}

fn parse_source(p: &Parsed, field: &str, s: &str) -> Result<Source> {
    Ok(match s {
        "texture" => Source::Texture,
        "constant" => Source::Constant,
        "primary_color" => Source::PrimaryColor,
        "previous" => Source::Previous,
        t if t.starts_with("texture") => Source::TextureUnit(
            t[7..]
                .parse()
                .map_err(|_| p.error(field, format!("unknown source \"{s}\"")))?,
        ),
        _ => {
            return Err(p.error(
                field,
                format!(
                "unknown source \"{s}\" (use texture, textureN, constant, primary_color, previous)"
            ),
            ))
        }
    })
}

fn parse_unit(
    p: &Parsed,
    o: usize,
    u: usize,
    cfg: &UnitCfg,
    textures: &[(String, Arc<Texture>, SamplerState)],
) -> Result<UnitSpec> {
    let f = |k: &str| format!("object[{o}].unit[{u}].{k}");
    let Some((_, tex, sampler)) = textures.iter().find(|(n, _, _)| *n == cfg.texture) else {
        let names: Vec<&str> = textures.iter().map(|(n, _, _)| n.as_str()).collect();
        return Err(p.error(
            &f("texture"),
            format!(
                "no texture named \"{}\" (textures: {})",
                cfg.texture,
                if names.is_empty() {
                    "none".into()
                } else {
                    names.join(", ")
                }
            ),
        ));
    };
    let fns = [
        ("replace", CombineFn::Replace),
        ("modulate", CombineFn::Modulate),
        ("add", CombineFn::Add),
        ("add_signed", CombineFn::AddSigned),
        ("interpolate", CombineFn::Interpolate),
        ("subtract", CombineFn::Subtract),
        ("dot3_rgb", CombineFn::Dot3Rgb),
        ("dot3_rgba", CombineFn::Dot3Rgba),
    ];
    let ops = [
        ("src_color", Operand::SrcColor),
        ("one_minus_src_color", Operand::OneMinusSrcColor),
        ("src_alpha", Operand::SrcAlpha),
        ("one_minus_src_alpha", Operand::OneMinusSrcAlpha),
    ];
    let three = |v: &[String], k: &str| -> Result<[String; 3]> {
        v.to_vec().try_into().map_err(|v: Vec<String>| {
            p.error(&f(k), format!("needs three entries, got {}", v.len()))
        })
    };
    let env = match cfg.env.as_str() {
        "replace" => EnvMode::Replace,
        "modulate" => EnvMode::Modulate,
        "decal" => EnvMode::Decal,
        "blend" => EnvMode::Blend,
        "add" => EnvMode::Add,
        "combine" => {
            let mut c = Combine {
                rgb: choose(p, &f("combine_rgb"), &cfg.combine_rgb, &fns)?,
                alpha: choose(p, &f("combine_alpha"), &cfg.combine_alpha, &fns[..6])?,
                rgb_scale: cfg.rgb_scale,
                alpha_scale: cfg.alpha_scale,
                ..Combine::default()
            };
            for (k, s) in three(&cfg.sources, "sources")?.iter().enumerate() {
                c.src_rgb[k] = parse_source(p, &f(&format!("sources[{k}]")), s)?;
            }
            for (k, s) in three(&cfg.sources_alpha, "sources_alpha")?
                .iter()
                .enumerate()
            {
                c.src_alpha[k] = parse_source(p, &f(&format!("sources_alpha[{k}]")), s)?;
            }
            for (k, s) in three(&cfg.operands, "operands")?.iter().enumerate() {
                c.op_rgb[k] = choose(p, &f(&format!("operands[{k}]")), s, &ops)?;
            }
            for (k, s) in three(&cfg.operands_alpha, "operands_alpha")?
                .iter()
                .enumerate()
            {
                c.op_alpha[k] = choose(p, &f(&format!("operands_alpha[{k}]")), s, &ops[2..])?;
            }
            for (k, s) in [("rgb_scale", c.rgb_scale), ("alpha_scale", c.alpha_scale)] {
                if ![1.0, 2.0, 4.0].contains(&s) {
                    return Err(p.error(&f(k), format!("{s} is not 1, 2 or 4")));
                }
            }
            EnvMode::Combine(c)
        }
        e => {
            return Err(p.error(
                &f("env"),
                format!(
                    "unknown value \"{e}\" (use replace, modulate, decal, blend, add, combine)"
                ),
            ))
        }
    };
    if !(0..pipeline::geometry::MAX_TEXCOORDS as i64).contains(&cfg.texcoord) {
        return Err(p.error(
            &f("texcoord"),
            format!(
                "{} is out of range (sets 0..{})",
                cfg.texcoord,
                pipeline::geometry::MAX_TEXCOORDS
            ),
        ));
    }
    let mut texgen = [None; 4];
    if let Some(g) = &cfg.texgen {
        for (k, (name, gc)) in [("s", &g.s), ("t", &g.t), ("r", &g.r), ("q", &g.q)]
            .into_iter()
            .enumerate()
        {
            if let Some(gc) = gc {
                let field = f(&format!("texgen.{name}"));
                let gen = parse_gen(p, &field, gc)?;
                let coord = [
                    pipeline::texgen::Coord::S,
                    pipeline::texgen::Coord::T,
                    pipeline::texgen::Coord::R,
                    pipeline::texgen::Coord::Q,
                ][k];
                if !gen.allowed_for(coord) {
                    return Err(p.error(&field, format!("mode \"{}\" is not allowed for {name} (GL: sphere_map on s, t only; reflection/normal maps not on q)", gc.mode)));
                }
                texgen[k] = Some(gen);
            }
        }
    }
    let matrix = match &cfg.texture_matrix {
        Some(m) => mat16(p, &f("texture_matrix"), m)?,
        None => Mat4::IDENTITY,
    };
    Ok(UnitSpec {
        texture: tex.clone(),
        sampler: *sampler,
        env,
        env_color: Vec4::from(finite(p, &f("env_color"), cfg.env_color)?),
        texcoord: cfg.texcoord as usize,
        texgen,
        matrix,
        lod_bias: cfg.lod_bias,
    })
}

fn primitive(p: &Parsed, o: usize, c: &PrimitiveCfg) -> Result<Mesh> {
    let f = format!("object[{o}].primitive");
    let size = |d: f32| if c.size > 0.0 { c.size } else { d };
    if c.slices < 3 || c.stacks < 1 || c.slices > 4096 || c.stacks > 4096 {
        return Err(p.error(
            &f,
            format!(
                "slices {} / stacks {} out of range (3..=4096 / 1..=4096)",
                c.slices, c.stacks
            ),
        ));
    }
    Ok(match c.kind.as_str() {
        "quad" => primitives::quad(size(2.0)),
        "plane" => primitives::plane(size(2.0), c.repeat),
        "cube" => primitives::cube(size(2.0)),
        "sphere" => primitives::sphere(size(1.0), c.slices, c.stacks),
        "cylinder" => primitives::cylinder(size(1.0), c.height, c.slices),
        "cone" => primitives::cone(size(1.0), c.height, c.slices),
        "torus" => primitives::torus(size(1.0), c.minor_radius, c.slices, c.stacks),
        "teapot" => primitives::teapot(c.subdivisions.clamp(1, 64)).map_err(|e| p.error(&f, e))?,
        k => return Err(p.error(&format!("{f}.kind"), format!("unknown primitive \"{k}\" (use quad, plane, cube, sphere, cylinder, cone, torus, teapot)"))),
    })
}

fn prepare(p: &Parsed, depth: usize) -> Result<Prepared> {
    let s = &p.scene;
    for (k, v) in [
        ("output.width", s.output.width),
        ("output.height", s.output.height),
    ] {
        if !(1..=MAX_OUTPUT).contains(&v) {
            return Err(p.error(k, format!("{v} is outside 1..={MAX_OUTPUT}")));
        }
    }
    let (width, height) = (s.output.width as u32, s.output.height as u32);
    let cam = &s.camera;
    let projection = match &cam.projection_matrix {
        Some(m) => mat16(p, "camera.projection_matrix", m)?,
        None => match cam.projection.as_str() {
            "perspective" => {
                if !(cam.near > 0.0 && cam.far > cam.near && cam.fovy > 0.0 && cam.fovy < 180.0) {
                    return Err(p.error("camera", format!("perspective needs 0 < near < far and 0 < fovy < 180 (near {}, far {}, fovy {})", cam.near, cam.far, cam.fovy)));
                }
                transform::perspective(
                    cam.fovy,
                    cam.aspect.unwrap_or(width as f32 / height as f32),
                    cam.near,
                    cam.far,
                )
            }
            "ortho" => {
                if cam.left == cam.right || cam.bottom == cam.top || cam.near == cam.far {
                    return Err(p.error(
                        "camera",
                        "ortho needs left != right, bottom != top, near != far",
                    ));
                }
                transform::ortho(cam.left, cam.right, cam.bottom, cam.top, cam.near, cam.far)
            }
            other => {
                return Err(p.error(
                    "camera.projection",
                    format!("unknown value \"{other}\" (use perspective or ortho)"),
                ))
            }
        },
    };
    let view = match &cam.view_matrix {
        Some(m) => mat16(p, "camera.view_matrix", m)?,
        None => {
            let (e, c, u) = (
                Vec3::from(cam.eye),
                Vec3::from(cam.center),
                Vec3::from(cam.up),
            );
            if (c - e).length_squared() == 0.0 || (c - e).cross(u).length_squared() == 0.0 {
                return Err(p.error(
                    "camera",
                    "eye, center and up must give a view direction not parallel to up",
                ));
            }
            transform::look_at(e, c, u)
        }
    };
    // Lights are given in world space and stored in eye space (as glLight does with the
    // modelview current at the time: the view matrix).
    let lights = s
        .light
        .iter()
        .enumerate()
        .map(|(i, l)| -> Result<Light> {
            let pos = Vec4::from(finite(p, &format!("light[{i}].position"), l.position)?);
            Ok(Light {
                position: view * pos,
                ambient: Vec4::from(l.ambient),
                diffuse: Vec4::from(l.diffuse),
                specular: Vec4::from(l.specular),
                spot_direction: (view * Vec3::from(l.spot_direction).extend(0.0)).xyz(),
                spot_exponent: l.spot_exponent,
                spot_cutoff: l.spot_cutoff,
                constant_attenuation: l.constant_attenuation,
                linear_attenuation: l.linear_attenuation,
                quadratic_attenuation: l.quadratic_attenuation,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let lighting = Lighting {
        global_ambient: Vec4::from(s.lighting.global_ambient),
        local_viewer: s.lighting.local_viewer,
        separate_specular: s.lighting.separate_specular,
        two_side: s.lighting.two_side,
        lights,
    };
    let mut textures: Vec<(String, Arc<Texture>, SamplerState)> = Vec::new();
    for (i, t) in s.texture.iter().enumerate() {
        if t.name.is_empty() {
            return Err(p.error(&format!("texture[{i}].name"), "every texture needs a name"));
        }
        if textures.iter().any(|(n, _, _)| *n == t.name) {
            return Err(p.error(
                &format!("texture[{i}].name"),
                format!("\"{}\" is used twice", t.name),
            ));
        }
        let (tex, sampler) = build_texture(p, i, t, depth)?;
        textures.push((t.name.clone(), tex, sampler));
    }
    let mut warnings = Vec::new();
    let mut objects = Vec::new();
    for (o, obj) in s.object.iter().enumerate() {
        let f = |k: &str| format!("object[{o}].{k}");
        let material = Material {
            ambient: Vec4::from(obj.material.ambient),
            diffuse: Vec4::from(obj.material.diffuse),
            specular: Vec4::from(obj.material.specular),
            emission: Vec4::from(obj.material.emission),
            shininess: obj.material.shininess,
        };
        if !(0.0..=128.0).contains(&material.shininess) {
            return Err(p.error(
                &f("material.shininess"),
                format!("{} is outside 0..=128", material.shininess),
            ));
        }
        let units = obj
            .unit
            .iter()
            .enumerate()
            .map(|(u, c)| parse_unit(p, o, u, c, &textures))
            .collect::<Result<Vec<_>>>()?;
        if units.len() > pipeline::MAX_UNITS {
            return Err(p.error(
                &f("unit"),
                format!("{} units, at most {}", units.len(), pipeline::MAX_UNITS),
            ));
        }
        let parts = match (&obj.mesh, &obj.primitive) {
            (Some(m), None) => {
                let path = file(p, m);
                let ext = path
                    .extension()
                    .and_then(|e| e.to_str())
                    .unwrap_or("")
                    .to_ascii_lowercase();
                let loaded = match ext.as_str() {
                    "obj" => meshes::load_obj(&path, obj.flip_v),
                    "gltf" | "glb" => meshes::load_gltf(&path),
                    _ => {
                        return Err(p.error(
                            &f("mesh"),
                            format!(
                                "{}: unknown mesh format (use .obj, .gltf or .glb)",
                                path.display()
                            ),
                        ))
                    }
                }
                .map_err(|e| p.error(&f("mesh"), e))?;
                warnings.extend(loaded.warnings);
                loaded
                    .parts
                    .into_iter()
                    .map(|part| {
                        part.mesh
                            .validate()
                            .map_err(|e| p.error(&f("mesh"), format!("{}: {e}", path.display())))?;
                        // Scene units come after the file's own (map_Kd, baseColorTexture).
                        let mut us: Vec<UnitSpec> = part.units.iter().map(file_unit).collect();
                        us.extend(units.iter().cloned());
                        us.truncate(pipeline::MAX_UNITS);
                        Ok(PreparedPart {
                            mesh: part.mesh,
                            material: part.material.unwrap_or(material),
                            units: us,
                        })
                    })
                    .collect::<Result<Vec<_>>>()?
            }
            (None, Some(pc)) => vec![PreparedPart {
                mesh: primitive(p, o, pc)?,
                material,
                units,
            }],
            _ => {
                return Err(p.error(
                    &format!("object[{o}]"),
                    "give exactly one of mesh or primitive",
                ))
            }
        };
        let tr = &obj.transform;
        let model = match &tr.matrix {
            Some(m) => mat16(p, &f("transform.matrix"), m)?,
            None => {
                let axis = Vec3::new(tr.rotate[0], tr.rotate[1], tr.rotate[2]);
                let r = if tr.rotate[3] == 0.0 {
                    Mat4::IDENTITY
                } else {
                    Mat4::from_axis_angle(
                        axis.try_normalize().ok_or_else(|| {
                            p.error(&f("transform.rotate"), "the rotation axis is zero")
                        })?,
                        tr.rotate[3].to_radians(),
                    )
                };
                Mat4::from_translation(Vec3::from(finite(
                    p,
                    &f("transform.translate"),
                    tr.translate,
                )?)) * r
                    * Mat4::from_scale(Vec3::from(finite(p, &f("transform.scale"), tr.scale)?))
            }
        };
        let cmp = [
            ("never", CompareFunc::Never),
            ("less", CompareFunc::Less),
            ("equal", CompareFunc::Equal),
            ("lequal", CompareFunc::LEqual),
            ("greater", CompareFunc::Greater),
            ("notequal", CompareFunc::NotEqual),
            ("gequal", CompareFunc::GEqual),
            ("always", CompareFunc::Always),
        ];
        let depth_test = if obj.depth_test == "none" {
            None
        } else {
            Some(choose(p, &f("depth_test"), &obj.depth_test, &cmp)?)
        };
        let alpha_test = match &obj.alpha_test {
            Some(a) => Some((
                choose(p, &f("alpha_test.func"), &a.func, &cmp)?,
                a.reference,
            )),
            None => None,
        };
        objects.push(PreparedObject {
            parts,
            model,
            lighting: obj.lighting,
            shading: choose(
                p,
                &f("shading"),
                &obj.shading,
                &[
                    ("flat", Shading::Flat),
                    ("gouraud", Shading::Gouraud),
                    ("phong", Shading::Phong),
                ],
            )?,
            color: Vec4::from(finite(p, &f("color"), obj.color)?),
            cull: choose(
                p,
                &f("cull"),
                &obj.cull,
                &[
                    ("none", Cull::None),
                    ("back", Cull::Back),
                    ("front", Cull::Front),
                ],
            )?,
            blend: choose(
                p,
                &f("blend"),
                &obj.blend,
                &[
                    ("none", None),
                    (
                        "alpha",
                        Some((BlendFactor::SrcAlpha, BlendFactor::OneMinusSrcAlpha)),
                    ),
                    ("add", Some((BlendFactor::One, BlendFactor::One))),
                    ("multiply", Some((BlendFactor::DstColor, BlendFactor::Zero))),
                ],
            )?,
            depth_test,
            depth_write: obj.depth_write,
            alpha_test,
        });
    }
    Ok(Prepared {
        width,
        height,
        background: Vec4::from(finite(p, "output.background", s.output.background)?),
        projection,
        view,
        lighting,
        objects,
        warnings,
    })
}

fn file_unit(u: &FileUnit) -> UnitSpec {
    UnitSpec {
        texture: u.texture.clone(),
        sampler: u.sampler,
        env: u.env,
        env_color: Vec4::ZERO,
        texcoord: u.texcoord,
        texgen: [None; 4],
        matrix: u.matrix,
        lod_bias: 0.0,
    }
}

impl Prepared {
    /// Renders the scene: clear, then every object in order. Returns the framebuffer and the
    /// warnings (incomplete textures, unsupported mesh features).
    pub fn render(&self) -> Result<(Framebuffer, Vec<String>)> {
        let mut fb = Framebuffer::new(self.width, self.height)?;
        let warnings = self.render_into(&mut fb)?;
        Ok((fb, warnings))
    }

    /// [`Prepared::render`] into an existing framebuffer of the scene's size (as a GL context
    /// draws every frame into its default framebuffer): glClear, then every object.
    pub fn render_into(&self, fb: &mut Framebuffer) -> Result<Vec<String>> {
        if (fb.width(), fb.height()) != (self.width, self.height) {
            return Err(Error::invalid(
                "framebuffer",
                format!(
                    "{}x{} does not match the scene's {}x{}",
                    fb.width(),
                    fb.height(),
                    self.width,
                    self.height
                ),
            ));
        }
        // The clear goes with the first draw, band by band (DrawState::clear).
        let mut clear = Some(Clear {
            color: self.background,
            depth: 1.0,
        });
        let mut warnings = self.warnings.clone();
        for (o, obj) in self.objects.iter().enumerate() {
            for part in &obj.parts {
                let mut st = DrawState::new(self.width, self.height);
                st.clip_from_eye = self.projection;
                st.eye_from_object = self.view * obj.model;
                st.lighting = obj.lighting.then(|| self.lighting.clone());
                st.material = part.material;
                st.shading = obj.shading;
                st.color = Some(obj.color);
                st.cull = obj.cull;
                st.blend = obj.blend;
                st.depth_test = obj.depth_test;
                st.depth_write = obj.depth_write;
                st.alpha_test = obj.alpha_test;
                st.clear = clear.take();
                for u in &part.units {
                    let mut unit = TextureUnit::new(u.sampler.bind(&u.texture)?);
                    unit.env = u.env;
                    unit.env_color = u.env_color;
                    unit.texcoord = u.texcoord;
                    unit.texgen = u.texgen;
                    unit.matrix = u.matrix;
                    unit.lod_bias = u.lod_bias;
                    st.units.push(unit);
                }
                let report = pipeline::draw(fb, &part.mesh, &st)?;
                warnings.extend(
                    report
                        .warnings
                        .into_iter()
                        .map(|w| format!("object[{o}]: {w}")),
                );
            }
        }
        if let Some(c) = clear {
            // Nothing was drawn: clear on its own.
            fb.clear_color(c.color);
            fb.clear_depth(c.depth);
        }
        warnings.dedup();
        Ok(warnings)
    }
}
