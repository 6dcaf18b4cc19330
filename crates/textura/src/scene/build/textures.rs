//! The `[[texture]]` tables: each texture's images (a file, explicit levels, a procedural
//! pattern, six cube faces, or a copy of another scene's colour buffer), its mipmaps and its
//! sampler state.

use std::sync::Arc;

use glam::Vec4;

use super::{file, finite, prepare, Ctx};
use crate::environment::{self, EnvMap, Layout};
use crate::error::Result;
use crate::names::Named as _;
use crate::sampler::SamplerState;
use crate::scene::config::{
    BakeCfg, CaptureCfg, FaceCfg, Mipmaps, ProceduralCfg, ProceduralKind, TargetCfg, TextureCfg,
};
use crate::scene::parse::{parse_file, Parsed};
use crate::texture::{
    self, procedural::Procedural, Encoding, Image, LoadOptions, Texture, TilingMode,
};

/// Largest output side, and largest side of a procedural texture.
pub const MAX_OUTPUT: i64 = 16384;

/// Scenes copied into textures nest at most this deep.
const MAX_COPY_DEPTH: usize = 4;

/// Bytes per texel that building a texture takes at its peak: the decoded or generated
/// linear image (16), its expansion to the base format (16), the stored chain of levels
/// (up to 16 x 4/3 for float textures).
const TEXEL_BYTES: u64 = 56;

/// A named texture with the sampler state its table gives.
pub(super) struct Named {
    pub(super) name: String,
    pub(super) texture: Arc<Texture>,
    pub(super) sampler: SamplerState,
    /// How its texels cover the directions (`2d` for an ordinary texture).
    pub(super) layout: Layout,
    /// What a capture renders into it, once the objects exist ([`super::capture`]), and
    /// whether it then generates mipmaps.
    pub(super) capture: Option<(CaptureCfg, bool)>,
    /// What bake makes of it, once the objects exist ([`super::lightmap`]), and whether it
    /// then generates mipmaps.
    pub(super) bake: Option<(BakeCfg, bool)>,
}

/// Every texture of the scene, in order, names checked.
pub(super) fn build_all(p: &Parsed, ctx: &mut Ctx) -> Result<Vec<Named>> {
    let mut textures: Vec<Named> = Vec::new();
    for (i, t) in p.scene.texture.iter().enumerate() {
        if t.name.is_empty() {
            return Err(p.error(&format!("texture[{i}].name"), "every texture needs a name"));
        }
        if textures.iter().any(|n| n.name == t.name) {
            return Err(p.error(
                &format!("texture[{i}].name"),
                format!("\"{}\" is used twice", t.name),
            ));
        }
        let (texture, sampler, layout) = build(p, i, t, ctx)?;
        let mipmaps = match t.mipmaps {
            None => t.min_filter.uses_mipmaps(),
            Some(m) => m == Mipmaps::Generate,
        };
        textures.push(Named {
            name: t.name.clone(),
            texture,
            sampler,
            layout,
            capture: t.capture.clone().map(|c| (c, mipmaps)),
            bake: t.bake.clone().map(|c| (c, mipmaps)),
        });
    }
    Ok(textures)
}

/// Charges `ctx` for a `w x h` texture named at `field`.
fn charge(p: &Parsed, ctx: &mut Ctx, field: &str, w: u64, h: u64) -> Result<()> {
    ctx.charge(
        p,
        field,
        &format!("a {w}x{h} texture"),
        w.saturating_mul(h).saturating_mul(TEXEL_BYTES),
    )
}

/// Reads an image file's header, notes it as an input and charges its texels.
fn probe(
    p: &Parsed,
    ctx: &mut Ctx,
    field: &str,
    path: &std::path::Path,
    opts: &LoadOptions,
) -> Result<()> {
    let pr = texture::probe_image(path, opts).map_err(|e| p.at(field, e))?;
    ctx.input(path.to_path_buf());
    charge(p, ctx, field, pr.width as u64, pr.height as u64)
}

/// The keys each procedural kind reads, besides `kind`, `size`, `width` and `height`.
fn procedural_keys(kind: ProceduralKind) -> &'static [&'static str] {
    match kind {
        ProceduralKind::Random | ProceduralKind::Bench => &["seed"],
        ProceduralKind::Checker => &["checks", "color_a", "color_b"],
        ProceduralKind::Stripes => &["count", "color_a", "color_b"],
        ProceduralKind::Gradient => &["color_a", "color_b", "vertical"],
        ProceduralKind::UvGrid => &["cells"],
        ProceduralKind::Bricks => &["rows", "columns", "mortar", "color_a", "color_b", "seed"],
        ProceduralKind::ValueNoise | ProceduralKind::Perlin => &["frequency", "octaves", "seed"],
        ProceduralKind::Spot => &["color_a", "color_b", "radius", "center"],
        ProceduralKind::Room => &["lamp"],
        ProceduralKind::Dimples => &["cells", "seed"],
    }
}

/// Every key of a procedural table.
const PROCEDURAL_KEYS: [&str; 15] = [
    "lamp",
    "checks",
    "count",
    "cells",
    "rows",
    "columns",
    "mortar",
    "frequency",
    "octaves",
    "seed",
    "color_a",
    "color_b",
    "vertical",
    "radius",
    "center",
];

/// The image of a procedural table.
fn procedural(p: &Parsed, ctx: &mut Ctx, field: &str, c: &ProceduralCfg) -> Result<Image> {
    // A key the kind does not read would be silently ignored: it is an error.
    let reads = procedural_keys(c.kind);
    for k in PROCEDURAL_KEYS {
        if !reads.contains(&k) && p.present(&format!("{field}.{k}")) {
            return Err(p.error(
                &format!("{field}.{k}"),
                format!(
                    "has no effect on kind \"{}\" (it reads size, width, height{}{})",
                    c.kind.name(),
                    if reads.is_empty() { "" } else { ", " },
                    reads.join(", ")
                ),
            ));
        }
    }
    let a = Vec4::from(finite(p, &format!("{field}.color_a"), c.color_a)?);
    let b = Vec4::from(finite(p, &format!("{field}.color_b"), c.color_b)?);
    let proc = match c.kind {
        ProceduralKind::Random => Procedural::Random { seed: c.seed },
        ProceduralKind::Checker => Procedural::Checker {
            checks: c.checks,
            a,
            b,
        },
        ProceduralKind::Stripes => Procedural::Stripes {
            count: c.count,
            a,
            b,
        },
        ProceduralKind::Gradient => Procedural::Gradient {
            a,
            b,
            vertical: c.vertical,
        },
        ProceduralKind::UvGrid => Procedural::UvGrid { cells: c.cells },
        ProceduralKind::Bricks => Procedural::Bricks {
            rows: c.rows,
            columns: c.columns,
            mortar: c.mortar,
            brick: a,
            mortar_color: b,
            seed: c.seed,
        },
        ProceduralKind::ValueNoise => Procedural::ValueNoise {
            frequency: c.frequency,
            octaves: c.octaves,
            seed: c.seed,
        },
        ProceduralKind::Perlin => Procedural::Perlin {
            frequency: c.frequency,
            octaves: c.octaves,
            seed: c.seed,
        },
        ProceduralKind::Spot => Procedural::Spot {
            a,
            b,
            radius: c.radius,
            center: c.center,
        },
        ProceduralKind::Bench => Procedural::BenchPattern { seed: c.seed },
        ProceduralKind::Dimples => Procedural::Dimples {
            cells: c.cells,
            seed: c.seed,
        },
        ProceduralKind::Room => {
            return Err(p.error(
                &format!("{field}.kind"),
                "\"room\" is an environment seen from its centre: give the texture a layout (cube, sphere_map, latlong, paraboloid)",
            ))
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
    charge(p, ctx, field, w as u64, h as u64)?;
    proc.generate(w as u32, h as u32)
        .map_err(|e| p.at(field, e))
}

/// Texture `i`: its levels in its format and encoding, and its sampler state.
fn build(
    p: &Parsed,
    i: usize,
    t: &TextureCfg,
    ctx: &mut Ctx,
) -> Result<(Arc<Texture>, SamplerState, Layout)> {
    let f = |k: &str| format!("texture[{i}].{k}");
    let here = format!("texture[{i}]");
    let layout = layout_of(p, i, t)?;
    let mut sampler = SamplerState {
        wrap_s: t.wrap_s,
        wrap_t: t.wrap_t,
        wrap_r: t.wrap_r,
        min_filter: t.min_filter,
        mag_filter: t.mag_filter,
        border_color: Vec4::from(finite(p, &f("border_color"), t.border_color)?),
        min_lod: t.min_lod,
        max_lod: t.max_lod,
        lod_bias: t.lod_bias,
        max_anisotropy: t.max_anisotropy,
        cube_seamless: t.seamless,
    };
    // An environment layout filters with its own wraps unless the table sets them.
    if layout.is_environment() && layout != Layout::Cube {
        let (ws, wt) = layout.wrap();
        if !p.present(&f("wrap_s")) {
            sampler.wrap_s = ws;
        }
        if !p.present(&f("wrap_t")) {
            sampler.wrap_t = wt;
        }
    }
    sampler.validate().map_err(|e| p.at(&here, e))?;
    // Keys that only some sources read.
    if layout != Layout::Cube && p.present(&f("seamless")) {
        return Err(p.error(
            &f("seamless"),
            "has no effect: only cube maps filter across faces",
        ));
    }
    if (t.procedural.is_some() || t.copy.is_some()) && p.present(&f("srgb")) {
        return Err(p.error(
            &f("srgb"),
            "has no effect on a procedural or copied texture (it tells how an image file's 8-bit colours are encoded)",
        ));
    }
    let format = t.format;
    let mipmaps = match t.mipmaps {
        None => t.min_filter.uses_mipmaps(),
        Some(Mipmaps::Generate) => true,
        Some(Mipmaps::None) => false,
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
        t.capture.is_some(),
        t.bake.is_some(),
    ]
    .iter()
    .filter(|&&b| b)
    .count();
    if sources != 1 {
        return Err(p.error(
            &here,
            "give exactly one of image, procedural, levels, cube, copy, capture, bake",
        ));
    }
    if let Some(b) = &t.bake {
        // A stand-in until the objects exist to be baked ([`super::lightmap`]).
        if layout.is_environment() {
            return Err(p.error(&f("layout"), "a light map is a 2D texture"));
        }
        if b.objects.len() != 1 {
            return Err(p.error(
                &f("bake.objects"),
                format!(
                    "names {} objects; a light map is one object's (give one name, a texture per object)",
                    b.objects.len()
                ),
            ));
        }
        let lim = crate::bake::MAX_SIZE as i64;
        for (k, v, lo, hi) in [
            ("size", b.size, 1, lim),
            ("samples", b.samples, 0, 1 << 16),
            ("bounces", b.bounces, 0, 64),
            ("margin", b.margin, 0, 64),
        ] {
            if !(lo..=hi).contains(&v) {
                return Err(p.error(
                    &f(&format!("bake.{k}")),
                    format!("{v} is outside {lo}..={hi}"),
                ));
            }
        }
        charge(p, ctx, &f("bake"), b.size as u64, b.size as u64)?;
        let tex = Texture::new_2d(
            vec![Image::filled(1, 1, Vec4::ONE).map_err(|e| p.at(&here, e))?],
            texture::BaseFormat::Rgba,
            Encoding::Float32,
        )
        .map_err(|e| p.at(&here, e))?;
        return Ok((Arc::new(tex), sampler, layout));
    }
    if let Some(tex) = environment_texture(p, i, t, layout, mipmaps, &opts, ctx)? {
        let mut tex = tex;
        tex.set_level_range(t.base_level, t.max_level);
        return Ok((Arc::new(tex), sampler, layout));
    }
    let expand = |img: Image| {
        Image::from_fn(img.width(), img.height(), |x, y| {
            format.expand(img.texel(x, y))
        })
        .map_err(|e| p.at(&here, e))
    };
    // flip_y for a generated picture, as for a file: its last row becomes t = 0.
    let flip = |img: Image| if t.flip_y { img.flipped_rows() } else { img };
    let chain = |img: Image, enc: Encoding| {
        if mipmaps {
            texture::mipmap::generate(img, enc)
        } else {
            vec![img]
        }
    };
    if t.tileable.is_some() && t.image.is_none() && t.procedural.is_none() {
        return Err(p.error(
            &f("tileable"),
            "has no effect: it makes an image or a procedural texture tileable",
        ));
    }
    // Level 0 made tileable before its mipmaps (mirror doubles it: charged again, 3 more).
    let tile = |img: Image, ctx: &mut Ctx| -> Result<Image> {
        match t.tileable {
            None => Ok(img),
            Some(m) => {
                if m == texture::tiling::TileMethod::Mirror {
                    charge(
                        p,
                        ctx,
                        &f("tileable"),
                        img.width() as u64 * 3,
                        img.height() as u64,
                    )?;
                }
                texture::tiling::make_tileable(&img, m).map_err(|e| p.at(&f("tileable"), e))
            }
        }
    };
    let mut tex = if let Some(img) = &t.image {
        let path = file(p, img);
        probe(p, ctx, &f("image"), &path, &opts)?;
        if t.tileable.is_some() {
            let l = texture::load_image(&path, &opts).map_err(|e| p.at(&f("image"), e))?;
            let (fmt, enc) = (l.base_format, l.encoding);
            Texture::new_2d(chain(tile(l.image, ctx)?, enc), fmt, enc)
                .map_err(|e| p.at(&here, e))?
        } else {
            texture::load_texture(&texture::Source::Image(path), &opts, mipmaps)
                .map_err(|e| p.at(&f("image"), e))?
        }
    } else if let Some(levels) = &t.levels {
        let paths: Vec<_> = levels.iter().map(|l| file(p, l)).collect();
        for (k, path) in paths.iter().enumerate() {
            probe(p, ctx, &f(&format!("levels[{k}]")), path, &opts)?;
        }
        texture::load_texture(&texture::Source::Levels(paths), &opts, false)
            .map_err(|e| p.at(&f("levels"), e))?
    } else if let Some(c) = &t.procedural {
        let img = flip(expand(procedural(p, ctx, &f("procedural"), c)?)?);
        let img = tile(img, ctx)?;
        Texture::new_2d(chain(img, Encoding::Unorm8), format, Encoding::Unorm8)
            .map_err(|e| p.at(&here, e))?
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
            let field = f(&format!("cube.{name}"));
            let (img, e) = match face {
                FaceCfg::File(path) => {
                    let path = file(p, path);
                    probe(p, ctx, &field, &path, &opts)?;
                    let l = texture::load_image(&path, &opts).map_err(|e| p.at(&field, e))?;
                    (l.image, l.encoding)
                }
                FaceCfg::Procedural(c) => {
                    (expand(procedural(p, ctx, &field, c)?)?, Encoding::Unorm8)
                }
            };
            if !chains.is_empty() && e != enc {
                return Err(p.error(
                    &field,
                    format!(
                        "is {e:?} but the faces before it are {enc:?}: a cube map's faces share one format"
                    ),
                ));
            }
            enc = e;
            chains.push(chain(img, e));
        }
        let chains: [Vec<Image>; 6] = chains
            .try_into()
            .map_err(|_| p.error(&f("cube"), "needs six faces"))?;
        Texture::new_cube(chains, format, enc).map_err(|e| p.at(&f("cube"), e))?
    } else {
        let c = t.copy.as_ref().ok_or_else(|| p.error(&here, "no source"))?;
        if ctx.depth >= MAX_COPY_DEPTH {
            return Err(p.error(
                &f("copy.scene"),
                format!(
                    "scenes copied into textures nest more than {MAX_COPY_DEPTH} deep (a cycle?)"
                ),
            ));
        }
        ctx.copies += 1;
        if ctx.copies > ctx.budget.max_copies {
            return Err(p.error(
                &f("copy.scene"),
                format!(
                    "more than {} scenes rendered for copy textures in all (nested copies multiply)",
                    ctx.budget.max_copies
                ),
            ));
        }
        let inner = parse_file(&file(p, &c.scene), &[]).map_err(|e| p.at(&f("copy.scene"), e))?;
        ctx.depth += 1;
        let prepared = prepare(&inner, ctx);
        ctx.depth -= 1;
        let (fb, _) = prepared?.render()?;
        charge(p, ctx, &f("copy"), fb.width() as u64, fb.height() as u64)?;
        let (w, h) = (
            c.width.unwrap_or(fb.width()),
            c.height.unwrap_or(fb.height()),
        );
        let img = fb
            .copy_to_image(c.x, c.y, w, h)
            .map_err(|e| p.at(&f("copy"), e))?;
        // glCopyTexImage2D puts the bottom row at t = 0; textura's convention for every source
        // is t = 0 at the picture's top unless flip_y, so the copy is flipped by default.
        let img = if t.flip_y { img } else { img.flipped_rows() };
        Texture::new_2d(
            chain(expand(img)?, Encoding::Unorm8),
            format,
            Encoding::Unorm8,
        )
        .map_err(|e| p.at(&here, e))?
    };
    if t.tiling != TilingMode::Repeat {
        tex = tiled(p, i, t, ctx, &tex, mipmaps)?;
    }
    if t.target == TargetCfg::Texture1D {
        if t.cube.is_some() {
            return Err(p.error(&f("target"), "a cube map is not a 1D texture"));
        }
        let levels = tex.levels(0).to_vec();
        if levels[0].height() != 1 {
            return Err(p.error(
                &f("target"),
                format!(
                    "a 1D texture is one row of texels; this image is {} tall (give height = 1)",
                    levels[0].height()
                ),
            ));
        }
        tex = Texture::new_1d(levels, format, tex.encoding()).map_err(|e| p.at(&here, e))?;
    }
    tex.set_level_range(t.base_level, t.max_level);
    Ok((Arc::new(tex), sampler, layout))
}

/// Texture `i` (a 2D picture, `tex`) rebuilt to tile without repetition by its `tiling` key
/// ([`Texture::tiled`]) from its level 0.
fn tiled(
    p: &Parsed,
    i: usize,
    t: &TextureCfg,
    ctx: &mut Ctx,
    tex: &Texture,
    mipmaps: bool,
) -> Result<Texture> {
    let f = |k: &str| format!("texture[{i}].{k}");
    let mode = t.tiling.name();
    if t.levels.is_some() || t.target == TargetCfg::Texture1D {
        return Err(p.error(
            &f("tiling"),
            format!("\"{mode}\" builds its own levels from one 2D picture (give an image, a procedural or a copy)"),
        ));
    }
    for k in ["wrap_s", "wrap_t"] {
        if p.present(&f(k)) {
            return Err(p.error(
                &f(k),
                format!("has no effect with tiling = \"{mode}\", which tiles the plane endlessly by itself"),
            ));
        }
    }
    let l0 = tex.levels(0)[0].clone();
    if t.tiling == TilingMode::Wang {
        let sz = crate::texture::wang::Tiles::for_exemplar(l0.width(), l0.height())
            .map_err(|e| p.at(&f("tiling"), e))?;
        let n = (sz.tile * crate::texture::wang::ATLAS) as u64;
        charge(p, ctx, &f("tiling"), n, n)?;
    } else {
        // The float Gaussianised levels besides the picture's.
        charge(
            p,
            ctx,
            &f("tiling"),
            l0.width() as u64 * 4,
            l0.height() as u64,
        )?;
    }
    Texture::tiled(
        l0,
        tex.base_format(),
        tex.encoding(),
        mipmaps,
        t.tiling,
        t.tiling_seed,
    )
    .map_err(|e| p.at(&f("tiling"), e))
}

/// Texture `i`'s layout: its `layout` key, else `capture.layout`, else cube for a `cube`
/// table or a capture and `2d` otherwise; the keys that only environments read are checked.
fn layout_of(p: &Parsed, i: usize, t: &TextureCfg) -> Result<Layout> {
    let f = |k: &str| format!("texture[{i}].{k}");
    let cl = t.capture.as_ref().and_then(|c| c.layout);
    if let (Some(a), Some(b)) = (t.layout, cl) {
        if a != b {
            return Err(p.error(
                &f("capture.layout"),
                format!(
                    "is \"{}\" but the texture's layout is \"{}\": give one",
                    b.name(),
                    a.name()
                ),
            ));
        }
    }
    let default = if t.cube.is_some() || t.capture.is_some() {
        Layout::Cube
    } else {
        Layout::Flat
    };
    let layout = t.layout.or(cl).unwrap_or(default);
    let bad = |k: &str, why: &str| Err(p.error(&f(k), why.to_string()));
    if t.cube.is_some() && layout != Layout::Cube {
        return bad(
            "layout",
            "a cube table makes a cube map: its layout is cube",
        );
    }
    if t.tileable.is_some() && layout.is_environment() {
        return bad(
            "tileable",
            "makes a 2D picture tileable; an environment has no wrap seams to fix",
        );
    }
    if t.tiling != TilingMode::Repeat && layout.is_environment() {
        return bad(
            "tiling",
            "tiles a 2D picture across the plane; an environment is looked up by direction",
        );
    }
    if t.capture.is_some() && !layout.is_environment() {
        return bad(
            "layout",
            "a capture is an environment: cube, sphere_map, latlong or paraboloid",
        );
    }
    if layout.is_environment() {
        if t.levels.is_some() || t.copy.is_some() {
            return bad("layout", "an environment comes from an image, a cube table, a room procedural or a capture (not levels or a copy)");
        }
        if t.target == TargetCfg::Texture1D {
            return bad("target", "an environment is not a 1D texture");
        }
    }
    if t.image_layout.is_some() && (t.image.is_none() || !layout.is_environment()) {
        return bad(
            "image_layout",
            "has no effect: it converts an environment image to the texture's layout",
        );
    }
    if t.size.is_some() && t.image_layout.is_none() {
        return bad("size", "has no effect: it is the size of an environment converted from image_layout (a capture has capture.size, a procedural its own size)");
    }
    Ok(layout)
}

/// The texture of an environment source (an image in a layout, converted or not; the room
/// procedural; a capture's stand-in until [`super::capture`] renders it), or None when the
/// texture is no environment or comes from a source built as any texture (a cube table, a
/// procedural pattern in a 2D layout).
#[allow(clippy::too_many_arguments)]
fn environment_texture(
    p: &Parsed,
    i: usize,
    t: &TextureCfg,
    layout: Layout,
    mipmaps: bool,
    opts: &LoadOptions,
    ctx: &mut Ctx,
) -> Result<Option<Texture>> {
    let f = |k: &str| format!("texture[{i}].{k}");
    if !layout.is_environment() {
        return Ok(None);
    }
    let size_of = |field: &str, v: i64| -> Result<u32> {
        if !(1..=environment::convert::MAX_SIZE as i64).contains(&v) {
            return Err(p.error(
                field,
                format!("{v} is outside 1..={}", environment::convert::MAX_SIZE),
            ));
        }
        Ok(v as u32)
    };
    let charge_map = |ctx: &mut Ctx, field: &str, l: Layout, n: u32| {
        let (w, h) = l.image_size(n);
        charge(p, ctx, field, w as u64, h as u64 * l.faces() as u64)
    };
    let room = t
        .procedural
        .as_ref()
        .is_some_and(|c| c.kind == ProceduralKind::Room);
    if (t.image.is_some() || room || t.capture.is_some()) && t.format != texture::BaseFormat::Rgba {
        return Err(p.error(
            &f("format"),
            "an environment image, room or capture is rgba (format is for a cube table or a 2D pattern)",
        ));
    }
    let map = if let Some(img) = &t.image {
        let path = file(p, img);
        let from = t.image_layout.unwrap_or(layout);
        if !path.is_dir() {
            probe(p, ctx, &f("image"), &path, opts)?;
        } else {
            ctx.input(path.clone());
        }
        let m = environment::io::load(&path, from, opts).map_err(|e| p.at(&f("image"), e))?;
        if from == layout {
            m
        } else {
            let n = size_of(&f("size"), t.size.unwrap_or(256))?;
            charge_map(ctx, &f("size"), layout, n)?;
            m.convert(layout, n)
                .map_err(|e| p.at(&f("image_layout"), e))?
        }
    } else if let Some(c) = t
        .procedural
        .as_ref()
        .filter(|c| c.kind == ProceduralKind::Room)
    {
        let field = f("procedural");
        for k in PROCEDURAL_KEYS.iter().filter(|k| **k != "lamp") {
            if p.present(&format!("{field}.{k}")) {
                return Err(p.error(
                    &format!("{field}.{k}"),
                    "has no effect on kind \"room\" (it reads size and lamp)",
                ));
            }
        }
        let lamp = finite(p, &format!("{field}.lamp"), [c.lamp])?[0];
        let n = size_of(&format!("{field}.size"), c.size)?;
        charge_map(ctx, &field, layout, n)?;
        let enc = if lamp > 1.0 {
            Encoding::Float32
        } else {
            Encoding::Unorm8
        };
        EnvMap::from_fn(layout, n, enc, 4, |d| environment::room::room(d, lamp))
            .map_err(|e| p.at(&field, e))?
    } else if let Some(c) = &t.capture {
        // A stand-in (six black texels) until the scene's objects exist to be rendered.
        let n = size_of(&f("capture.size"), c.size)?;
        charge_map(ctx, &f("capture"), layout, n)?;
        charge(p, ctx, &f("capture"), n as u64, 6 * n as u64)?;
        let black = || vec![Image::filled(1, 1, Vec4::new(0.0, 0.0, 0.0, 1.0)).expect("1x1")];
        let tex = if layout == Layout::Cube {
            Texture::new_cube(std::array::from_fn(|_| black()), t.format, Encoding::Unorm8)
        } else {
            Texture::new_2d(black(), t.format, Encoding::Unorm8)
        };
        return tex.map(Some).map_err(|e| p.at(&f("capture"), e));
    } else {
        return Ok(None);
    };
    map.texture(mipmaps)
        .map(Some)
        .map_err(|e| p.at(&format!("texture[{i}]"), e))
}
