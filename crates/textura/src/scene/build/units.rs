//! The `[[object.unit]]` tables: texture units (glActiveTexture) with their texture, texture
//! environment (glTexEnv), coordinate set, texgen (glTexGen) and texture matrix.

use std::sync::Arc;

use glam::{Mat4, Vec3, Vec4};

use super::textures::Named as NamedTexture;
use super::{finite, mat16};
use crate::environment::{Direction, EnvLookup, Layout};
use crate::error::Result;
use crate::mapping::{Frame, Mapping, Surface, UnitMapping};
use crate::names::Named;
use crate::pipeline::texgen::Coord;
use crate::pipeline::{geometry, CombineFn, EnvMode, TexGen};
use crate::sampler::SamplerState;
use crate::scene::config::{EnvName, GenCfg, GenMode, MappingCfg, UnitCfg};
use crate::scene::meshes::FileUnit;
use crate::scene::parse::Parsed;
use crate::texture::Texture;

/// A texture unit ready to bind.
#[derive(Clone, Debug)]
pub(super) struct UnitSpec {
    pub(super) texture: Arc<Texture>,
    pub(super) sampler: SamplerState,
    pub(super) env: EnvMode,
    pub(super) env_color: Vec4,
    pub(super) texcoord: usize,
    pub(super) texgen: [Option<TexGen>; 4],
    pub(super) matrix: Mat4,
    pub(super) lod_bias: f32,
    pub(super) mapping: Option<UnitMapping>,
    pub(super) environment: Option<EnvLookup>,
}

impl UnitSpec {
    /// A unit a mesh file asks for (OBJ's map_Kd, glTF's textures): GL's defaults besides
    /// what the file gives.
    pub(super) fn from_file(u: &FileUnit) -> UnitSpec {
        UnitSpec {
            texture: u.texture.clone(),
            sampler: u.sampler,
            env: u.env,
            env_color: Vec4::ZERO,
            texcoord: u.texcoord,
            texgen: [None; 4],
            matrix: u.matrix,
            lod_bias: 0.0,
            mapping: None,
            environment: None,
        }
    }
}

/// One texgen coordinate's function (section 12.1.3), with GL's default planes: (1, 0, 0, 0)
/// for s, (0, 1, 0, 0) for t, zero for r and q.
fn texgen(p: &Parsed, field: &str, coord: Coord, g: &GenCfg) -> Result<TexGen> {
    let default_plane = match coord {
        Coord::S => [1.0, 0.0, 0.0, 0.0],
        Coord::T => [0.0, 1.0, 0.0, 0.0],
        _ => [0.0; 4],
    };
    let plane = || -> Result<Vec4> {
        Ok(Vec4::from(finite(
            p,
            &format!("{field}.plane"),
            g.plane.unwrap_or(default_plane),
        )?))
    };
    let gen = match g.mode {
        GenMode::ObjectLinear => TexGen::ObjectLinear(plane()?),
        GenMode::EyeLinear => TexGen::EyeLinear(plane()?),
        GenMode::SphereMap => TexGen::SphereMap,
        GenMode::ReflectionMap => TexGen::ReflectionMap,
        GenMode::NormalMap => TexGen::NormalMap,
    };
    if !gen.allowed_for(coord) {
        return Err(p.error(
            field,
            format!(
                "mode \"{}\" is not allowed for {} (GL: sphere_map on s, t only; reflection/normal maps not on q)",
                g.mode.name(),
                field.rsplit('.').next().unwrap_or("")
            ),
        ));
    }
    Ok(gen)
}

/// The texture environment of a unit (TEXTURE_ENV_MODE, and COMBINE's state).
fn env(p: &Parsed, f: &dyn Fn(&str) -> String, cfg: &UnitCfg) -> Result<EnvMode> {
    Ok(match cfg.env {
        EnvName::Replace => EnvMode::Replace,
        EnvName::Modulate => EnvMode::Modulate,
        EnvName::Decal => EnvMode::Decal,
        EnvName::Blend => EnvMode::Blend,
        EnvName::Add => EnvMode::Add,
        EnvName::Combine => {
            let three = |n: usize, k: &str| {
                if n == 3 {
                    Ok(())
                } else {
                    Err(p.error(&f(k), format!("needs three entries, got {n}")))
                }
            };
            three(cfg.sources.len(), "sources")?;
            three(cfg.sources_alpha.len(), "sources_alpha")?;
            three(cfg.operands.len(), "operands")?;
            three(cfg.operands_alpha.len(), "operands_alpha")?;
            if matches!(cfg.combine_alpha, CombineFn::Dot3Rgb | CombineFn::Dot3Rgba) {
                return Err(p.error(
                    &f("combine_alpha"),
                    format!(
                        "\"{}\" is an RGB function only (COMBINE_ALPHA takes replace, modulate, add, add_signed, interpolate, subtract)",
                        cfg.combine_alpha.name()
                    ),
                ));
            }
            for (k, op) in cfg.operands_alpha.iter().enumerate() {
                if op.name().ends_with("color") {
                    return Err(p.error(
                        &f(&format!("operands_alpha[{k}]")),
                        format!(
                            "\"{}\" is not an alpha operand (use src_alpha or one_minus_src_alpha)",
                            op.name()
                        ),
                    ));
                }
            }
            for (k, s) in [
                ("rgb_scale", cfg.rgb_scale),
                ("alpha_scale", cfg.alpha_scale),
            ] {
                if ![1.0, 2.0, 4.0].contains(&s) {
                    return Err(p.error(&f(k), format!("{s} is not 1, 2 or 4")));
                }
            }
            let mut c = crate::pipeline::Combine {
                rgb: cfg.combine_rgb,
                alpha: cfg.combine_alpha,
                rgb_scale: cfg.rgb_scale,
                alpha_scale: cfg.alpha_scale,
                ..Default::default()
            };
            for k in 0..3 {
                c.src_rgb[k] = cfg.sources[k].0;
                c.src_alpha[k] = cfg.sources_alpha[k].0;
                c.op_rgb[k] = cfg.operands[k];
                c.op_alpha[k] = cfg.operands_alpha[k];
            }
            EnvMode::Combine(c)
        }
    })
}

/// Unit `u` of object `o`.
pub(super) fn build(
    p: &Parsed,
    o: usize,
    u: usize,
    cfg: &UnitCfg,
    textures: &[NamedTexture],
) -> Result<UnitSpec> {
    let f = |k: &str| format!("object[{o}].unit[{u}].{k}");
    let Some(tex) = textures.iter().find(|t| t.name == cfg.texture) else {
        let names: Vec<&str> = textures.iter().map(|t| t.name.as_str()).collect();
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
    let env = env(p, &f, cfg)?;
    if !(0..geometry::MAX_TEXCOORDS as i64).contains(&cfg.texcoord) {
        return Err(p.error(
            &f("texcoord"),
            format!(
                "{} is out of range (sets 0..{})",
                cfg.texcoord,
                geometry::MAX_TEXCOORDS
            ),
        ));
    }
    let mut gens = [None; 4];
    if let Some(g) = &cfg.texgen {
        let coords = [
            ("s", Coord::S, &g.s),
            ("t", Coord::T, &g.t),
            ("r", Coord::R, &g.r),
            ("q", Coord::Q, &g.q),
        ];
        for (k, (name, coord, gc)) in coords.into_iter().enumerate() {
            if let Some(gc) = gc {
                gens[k] = Some(texgen(p, &f(&format!("texgen.{name}")), coord, gc)?);
            }
        }
    }
    let matrix = match &cfg.texture_matrix {
        Some(m) => mat16(p, &f("texture_matrix"), m)?,
        None => Mat4::IDENTITY,
    };
    let environment = environment(p, &f, cfg, tex.layout)?;
    Ok(UnitSpec {
        environment,
        texture: tex.texture.clone(),
        sampler: tex.sampler,
        env,
        env_color: Vec4::from(finite(p, &f("env_color"), cfg.env_color)?),
        texcoord: cfg.texcoord as usize,
        texgen: gens,
        matrix,
        lod_bias: cfg.lod_bias,
        mapping: match &cfg.mapping {
            Some(m) => Some(mapping(p, &f("mapping"), m)?),
            None => None,
        },
    })
}

/// A unit's lookup by direction when its texture has an environment layout and it has no
/// texgen (with texgen, GL's coordinates address the texture as GL does); the direction keys
/// are errors anywhere else.
fn environment(
    p: &Parsed,
    f: &dyn Fn(&str) -> String,
    cfg: &UnitCfg,
    layout: Layout,
) -> Result<Option<EnvLookup>> {
    let keys = ["direction", "per", "space", "eta", "footprint"];
    let by_direction = layout.is_environment() && cfg.texgen.is_none() && cfg.mapping.is_none();
    if !by_direction {
        if let Some(k) = keys.iter().find(|k| p.present(&f(k))) {
            let why = if layout.is_environment() {
                "has no effect: this unit's texgen or mapping gives its coordinates (drop them to look the environment up by direction)"
            } else {
                "has no effect: the unit's texture is not an environment (give the texture a layout: cube, sphere_map, latlong, paraboloid)"
            };
            return Err(p.error(&f(k), why));
        }
        return Ok(None);
    }
    let d = EnvLookup::default();
    let direction = cfg.direction.unwrap_or(d.direction);
    let eta = cfg.eta.unwrap_or(d.eta);
    if cfg.eta.is_some() && direction != Direction::Refraction {
        return Err(p.error(
            &f("eta"),
            "has no effect: only direction = \"refraction\" reads it",
        ));
    }
    if !(eta.is_finite() && eta > 0.0) {
        return Err(p.error(
            &f("eta"),
            format!("{eta} is not a positive finite index ratio"),
        ));
    }
    if cfg.footprint.is_some() && layout == Layout::Cube {
        return Err(p.error(
            &f("footprint"),
            "has no effect on a cube map (its level of detail always follows the direction's derivatives, section 8.13)",
        ));
    }
    Ok(Some(EnvLookup {
        layout,
        direction,
        per: cfg.per.unwrap_or(d.per),
        space: cfg.space.unwrap_or(d.space),
        eta,
        footprint: cfg.footprint.unwrap_or(d.footprint),
    }))
}

/// A unit's two-stage mapping, checked: a frame whose axis and front are neither zero nor
/// parallel, positive finite sizes, a blend in [0, 1].
fn mapping(p: &Parsed, field: &str, m: &MappingCfg) -> Result<UnitMapping> {
    let f = |k: &str| format!("{field}.{k}");
    let center = Vec3::from(finite(p, &f("center"), m.center)?);
    let axis = Vec3::from(finite(p, &f("axis"), m.axis)?);
    let front = Vec3::from(finite(p, &f("front"), m.front)?);
    let frame = Frame::new(center, axis, front).ok_or_else(|| {
        p.error(
            &f("front"),
            "axis and front must be non-zero and not parallel",
        )
    })?;
    for (k, v) in [
        ("radius", m.radius),
        ("width", m.width),
        ("height", m.height),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(p.error(&f(k), format!("{v} is not a positive finite number")));
        }
    }
    if !(0.0..=1.0).contains(&m.blend) {
        return Err(p.error(&f("blend"), format!("{} is not in 0..=1", m.blend)));
    }
    if m.blend > 0.0 && m.surface != Surface::Box {
        return Err(p.error(
            &f("blend"),
            format!(
                "blends the faces of a box; surface \"{}\" has none",
                m.surface.name()
            ),
        ));
    }
    Ok(UnitMapping {
        mapping: Mapping {
            surface: m.surface,
            via: m.via,
            frame,
            radius: m.radius,
            width: m.width,
            height: m.height,
            blend: m.blend,
            convention: m.convention,
        },
        per: m.per,
        space: m.space,
    })
}
