//! From a parsed scene file to pixels: textures, meshes and render state are built once
//! ([`Prepared`]), then [`Prepared::render`] draws every object in order.
//!
//! One file per thing built: the camera and the lights (`camera`), the textures with their
//! samplers (`textures`), the texture units of an object (`units`) and the objects with
//! their meshes and per-object state (`objects`).

mod camera;
mod capture;
mod lightmap;
mod objects;
mod textures;
mod units;

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec4};

use super::parse::{parse_file, Parsed};
use crate::error::{Error, Result, Warning};
use crate::pipeline::{self, Clear, Cull, DrawState, Framebuffer, Lighting, TextureUnit};
use crate::scene::config::FramebufferCfg;

pub use textures::MAX_OUTPUT;

use objects::PreparedObject;

/// What a scene may make textura allocate and compute, checked before allocating: a byte
/// budget for everything it builds (output, textures, meshes, the scenes copied into its
/// textures) and a bound on the copies' total work.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Budget {
    /// Bytes (default 4 GiB; the CLI's `--max-memory`).
    pub max_bytes: u64,
    /// Scenes rendered for `copy` textures, counted over every level of nesting (default 64).
    pub max_copies: usize,
}

impl Default for Budget {
    fn default() -> Self {
        Budget {
            max_bytes: 4 << 30,
            max_copies: 64,
        }
    }
}

/// What building a scene has used of its [`Budget`], shared with the scenes it copies.
struct Ctx {
    budget: Budget,
    used: u64,
    copies: usize,
    depth: usize,
    inputs: Vec<PathBuf>,
}

impl Ctx {
    /// Counts `bytes` for `what` (at `field`), or refuses them if they would go over the
    /// budget.
    fn charge(&mut self, p: &Parsed, field: &str, what: &str, bytes: u64) -> Result<()> {
        let total = self.used.saturating_add(bytes);
        if total > self.budget.max_bytes {
            let mib = |b: u64| b.div_ceil(1 << 20);
            return Err(p.error(
                field,
                format!(
                    "{what} would take {} MiB, which with the {} MiB already used is over the memory budget of {} MiB (raise it with --max-memory)",
                    mib(bytes),
                    mib(self.used),
                    mib(self.budget.max_bytes)
                ),
            ));
        }
        self.used = total;
        Ok(())
    }

    /// Notes a file the scene reads (so an output can be refused if it is one of them).
    fn input(&mut self, path: PathBuf) {
        if !self.inputs.contains(&path) {
            self.inputs.push(path);
        }
    }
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
    pub warnings: Vec<Warning>,
    /// Every file the scene read: itself, its images and meshes, the scenes it copies.
    pub inputs: Vec<PathBuf>,
    /// The bytes it was charged against its [`Budget`].
    pub bytes: u64,
    /// Whether its PNG keeps the colour buffer's alpha (`[output] alpha`).
    pub alpha: bool,
    /// What a PNG shows of the colour buffer: its values times this (`[output] exposure`).
    pub exposure: f32,
    /// Whether the colour buffer is RGBA32F (`[output] framebuffer`).
    pub hdr: bool,
    /// The environment drawn behind everything (`[output] background_texture`).
    background_env: Option<Background>,
}

/// Where a render looks from: the projection, the view, and the lights as that view sees
/// them (GL's lights are placed in eye space when they are given).
struct Eye<'a> {
    projection: Mat4,
    view: Mat4,
    lighting: &'a Lighting,
}

/// One draw of [`Prepared::draw_list`]: a part of an object with its state.
pub struct DrawItem<'a> {
    /// The object's index in the scene (`object[i]`).
    pub object: usize,
    /// The object's name.
    pub name: &'a str,
    /// The part's mesh.
    pub mesh: &'a crate::pipeline::Mesh,
    /// Its draw state (no clear: the list's clear colour goes first).
    pub state: DrawState<'a>,
}

/// An environment texture drawn through the camera before the objects.
#[derive(Clone, Debug)]
struct Background {
    texture: std::sync::Arc<crate::texture::Texture>,
    sampler: crate::sampler::SamplerState,
    layout: crate::environment::Layout,
}

/// Loads the scene file at `path` with `--set` overrides and prepares it, within the default
/// [`Budget`].
pub fn load(path: &Path, overrides: &[String]) -> Result<Prepared> {
    load_with(path, overrides, &Budget::default())
}

/// A mesh file (OBJ, glTF, GLB) shown on its own ([`super::mesh_view`]), with `--set`
/// overrides, within `budget`.
pub fn load_mesh(path: &Path, overrides: &[String], budget: &Budget) -> Result<Prepared> {
    let text = super::mesh_view::mesh_scene(path)?;
    let parsed = super::parse::parse_str(&text, path, overrides)?;
    prepared_within(&parsed, budget)
}

/// Scene text (as if read from `path`, against whose folder relative paths resolve) with
/// overrides, prepared within `budget`.
pub fn load_str(src: &str, path: &Path, overrides: &[String], budget: &Budget) -> Result<Prepared> {
    prepared_within(&super::parse::parse_str(src, path, overrides)?, budget)
}

/// [`load`] within `budget`.
pub fn load_with(path: &Path, overrides: &[String], budget: &Budget) -> Result<Prepared> {
    prepared_within(&parse_file(path, overrides)?, budget)
}

/// A parsed scene prepared within `budget`, with its inputs and bytes noted.
fn prepared_within(p: &Parsed, budget: &Budget) -> Result<Prepared> {
    let mut ctx = Ctx {
        budget: *budget,
        used: 0,
        copies: 0,
        depth: 0,
        inputs: Vec::new(),
    };
    let mut prepared = prepare(p, &mut ctx)?;
    prepared.inputs = ctx.inputs;
    prepared.bytes = ctx.used;
    Ok(prepared)
}

/// `rel` resolved against the scene file's folder.
fn file(p: &Parsed, rel: &str) -> PathBuf {
    let path = Path::new(rel);
    if path.is_absolute() {
        path.to_path_buf()
    } else {
        p.dir().join(path)
    }
}

/// The numbers of `v`, if they are all finite.
fn finite<const N: usize>(p: &Parsed, field: &str, v: [f32; N]) -> Result<[f32; N]> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(v)
    } else {
        Err(p.error(field, "must be finite numbers"))
    }
}

/// A column-major matrix of 16 finite numbers.
fn mat16(p: &Parsed, field: &str, m: &[f32]) -> Result<Mat4> {
    if m.len() != 16 || m.iter().any(|x| !x.is_finite()) {
        return Err(p.error(
            field,
            format!("needs 16 finite numbers (column-major), got {}", m.len()),
        ));
    }
    Ok(Mat4::from_cols_slice(m))
}

/// Builds everything a render needs, charging `ctx` (whose depth counts the scenes copied
/// into textures above this one).
fn prepare(p: &Parsed, ctx: &mut Ctx) -> Result<Prepared> {
    ctx.input(p.path.clone());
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
    // The framebuffer (RGBA8 and depth) and the PNG bytes written from it.
    ctx.charge(p, "output", "the output", width as u64 * height as u64 * 12)?;
    let projection = camera::projection(p, width, height)?;
    let view = camera::view(p)?;
    let lighting = camera::lighting(p, view)?;
    let textures = textures::build_all(p, ctx)?;
    let exposure = s.output.exposure;
    if !(exposure.is_finite() && exposure >= 0.0) {
        return Err(p.error(
            "output.exposure",
            format!("{exposure} is not a finite number >= 0"),
        ));
    }
    let hdr = match s.output.framebuffer {
        FramebufferCfg::Rgba8 => false,
        FramebufferCfg::Rgba32f => true,
        FramebufferCfg::Auto => textures
            .iter()
            .any(|t| t.texture.values_encoding() == crate::texture::Encoding::Float32),
    };
    if hdr {
        // The float colour plane besides the RGBA8 one.
        ctx.charge(
            p,
            "output.framebuffer",
            "the float colour buffer",
            width as u64 * height as u64 * 16,
        )?;
    }
    let background_env = match &s.output.background_texture {
        None => None,
        Some(name) => {
            let t = textures.iter().find(|t| &t.name == name).ok_or_else(|| {
                p.error(
                    "output.background_texture",
                    format!("no texture named \"{name}\""),
                )
            })?;
            if !t.layout.is_environment() {
                return Err(p.error(
                    "output.background_texture",
                    format!(
                        "\"{name}\" is not an environment (give it a layout: cube, sphere_map, latlong, paraboloid)"
                    ),
                ));
            }
            Some(Background {
                texture: t.texture.clone(),
                sampler: t.sampler,
                layout: t.layout,
            })
        }
    };
    let mut warnings = Vec::new();
    let objects = s
        .object
        .iter()
        .enumerate()
        .map(|(o, obj)| objects::build(p, o, obj, &textures, &mut warnings, ctx))
        .collect::<Result<Vec<_>>>()?;
    for (o, obj) in objects.iter().enumerate() {
        if objects[..o].iter().any(|b| b.name == obj.name) {
            return Err(p.error(
                &format!("object[{o}].name"),
                format!("\"{}\" is used twice", obj.name),
            ));
        }
    }
    let mut prepared = Prepared {
        width,
        height,
        background: Vec4::from(finite(p, "output.background", s.output.background)?),
        projection,
        view,
        lighting,
        objects,
        warnings,
        inputs: Vec::new(),
        bytes: 0,
        alpha: s.output.alpha,
        exposure,
        hdr,
        background_env,
    };
    capture::run_all(p, &textures, &mut prepared)?;
    lightmap::bake_all(p, &textures, &ctx.inputs, &mut prepared)?;
    Ok(prepared)
}

impl Prepared {
    /// Renders the scene: clear, then every object in order. Returns the framebuffer and the
    /// warnings (incomplete textures, unsupported mesh features).
    pub fn render(&self) -> Result<(Framebuffer, Vec<Warning>)> {
        let mut fb = if self.hdr {
            Framebuffer::new_hdr(self.width, self.height)?
        } else {
            Framebuffer::new(self.width, self.height)?
        };
        let warnings = self.render_into(&mut fb)?;
        Ok((fb, warnings))
    }

    /// [`Prepared::render`] into an existing framebuffer of the scene's size (as a GL context
    /// draws every frame into its default framebuffer): glClear, then every object.
    pub fn render_into(&self, fb: &mut Framebuffer) -> Result<Vec<Warning>> {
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
        let eye = Eye {
            projection: self.projection,
            view: self.view,
            lighting: &self.lighting,
        };
        let mut warnings = self.warnings.clone();
        warnings.extend(self.draw_scene(fb, &eye, &|_| false)?);
        warnings.dedup();
        Ok(warnings)
    }

    /// Clears `fb` and draws the background and every object not `skip`ped, seen by `eye`.
    fn draw_scene(
        &self,
        fb: &mut Framebuffer,
        eye: &Eye<'_>,
        skip: &dyn Fn(usize) -> bool,
    ) -> Result<Vec<Warning>> {
        // The clear goes with the first draw, band by band (DrawState::clear).
        let mut clear = Some(Clear {
            color: self.background,
            depth: 1.0,
        });
        let mut warnings = Vec::new();
        if let Some(bg) = &self.background_env {
            self.draw_background(fb, eye, bg, clear.take())?;
        }
        for (o, obj) in self.objects.iter().enumerate() {
            if skip(o) {
                continue;
            }
            for part in &obj.parts {
                let mut st = self.part_state(eye, obj, part, fb.width(), fb.height())?;
                st.clear = clear.take();
                let report = pipeline::draw(fb, &part.mesh, &st)?;
                warnings.extend(report.warnings.into_iter().map(|w| Warning::Object {
                    object: o,
                    warning: Box::new(w),
                }));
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

    /// The draw state of one part of an object seen by `eye` (everything but the clear).
    fn part_state<'a>(
        &'a self,
        eye: &Eye<'_>,
        obj: &'a objects::PreparedObject,
        part: &'a objects::PreparedPart,
        width: u32,
        height: u32,
    ) -> Result<DrawState<'a>> {
        let mut st = DrawState::new(width, height);
        st.clip_from_eye = eye.projection;
        st.eye_from_object = eye.view * obj.model;
        st.world_from_object = obj.model;
        st.lighting = obj.lighting.then(|| eye.lighting.clone());
        st.material = part.material;
        st.shading = obj.shading;
        st.color = Some(obj.color);
        st.cull = obj.cull;
        // glTF materials say whether they have a back (3.9.6): a single-sided one is
        // culled unless the scene culls otherwise; a double-sided one is drawn and
        // lit from both sides.
        match part.double_sided {
            Some(false) if obj.cull == Cull::None => st.cull = Cull::Back,
            Some(true) => {
                st.cull = Cull::None;
                if let Some(l) = st.lighting.as_mut() {
                    l.two_side = true;
                }
            }
            _ => {}
        }
        st.blend = obj.blend;
        st.depth_test = obj.depth_test;
        st.depth_write = obj.depth_write;
        st.alpha_test = obj.alpha_test;
        st.perspective_correct = obj.perspective_correct;
        if let Some(sf) = &part.surface {
            st.surface = Some(crate::pipeline::SurfaceMap {
                texture: sf.sampler.bind(&sf.texture)?,
                kind: sf.kind,
                texcoord: sf.texcoord,
            });
        }
        for u in &part.units {
            let mut unit = TextureUnit::new(u.sampler.bind(&u.texture)?);
            unit.env = u.env;
            unit.env_color = u.env_color;
            unit.texcoord = u.texcoord;
            unit.texgen = u.texgen;
            unit.matrix = u.matrix;
            unit.lod_bias = u.lod_bias;
            unit.mapping = u.mapping;
            unit.environment = u.environment;
            st.units.push(unit);
        }
        Ok(st)
    }

    /// The scene as a GL program draws it from its camera: the clear colour, then every
    /// object's parts in order, each a mesh and its draw state (what `textura export-gl`
    /// writes out). An error for a background environment, which no fixed-function state
    /// draws.
    pub fn draw_list(&self) -> Result<(Vec4, Vec<DrawItem<'_>>)> {
        let eye = Eye {
            projection: self.projection,
            view: self.view,
            lighting: &self.lighting,
        };
        if self.background_env.is_some() {
            return Err(Error::invalid(
                "output.background_texture",
                "an environment drawn behind the scene is looked up per fragment by the view ray, which fixed-function GL cannot do",
            ));
        }
        let mut items = Vec::new();
        for (o, obj) in self.objects.iter().enumerate() {
            for part in &obj.parts {
                items.push(DrawItem {
                    object: o,
                    name: &obj.name,
                    mesh: &part.mesh,
                    state: self.part_state(&eye, obj, part, self.width, self.height)?,
                });
            }
        }
        Ok((self.background, items))
    }

    /// Puts `tex` wherever the scene uses `stand_in` (a capture's or a bake's placeholder,
    /// built before the objects it is made from existed), with the stand-in's level range.
    fn replace_texture(
        &mut self,
        stand_in: &std::sync::Arc<crate::texture::Texture>,
        tex: crate::texture::Texture,
    ) {
        use std::sync::Arc;
        let mut tex = tex;
        tex.set_level_range(stand_in.base_level(), stand_in.max_level());
        let tex = Arc::new(tex);
        let units = self
            .objects
            .iter_mut()
            .flat_map(|o| o.parts.iter_mut())
            .flat_map(|p| p.units.iter_mut());
        for u in units.filter(|u| Arc::ptr_eq(&u.texture, stand_in)) {
            u.texture = tex.clone();
        }
        if let Some(bg) = self
            .background_env
            .as_mut()
            .filter(|bg| Arc::ptr_eq(&bg.texture, stand_in))
        {
            bg.texture = tex;
        }
    }

    /// Draws the background environment: a quad over the whole view at one eye-space depth
    /// (so that its eye positions interpolate exactly), each fragment looking its view ray up
    /// in world space, with REPLACE and no depth test or write.
    fn draw_background(
        &self,
        fb: &mut Framebuffer,
        eye: &Eye<'_>,
        bg: &Background,
        clear: Option<Clear>,
    ) -> Result<()> {
        use crate::environment::{Direction, EnvLookup};
        use crate::pipeline::{EnvMode, Mesh, Vertex};
        let inv = eye.projection.inverse();
        let corner = |x: f32, y: f32| {
            let v = inv * glam::Vec4::new(x, y, 0.0, 1.0);
            Vertex {
                position: v.truncate() / v.w,
                ..Vertex::default()
            }
        };
        let mesh = Mesh {
            vertices: vec![
                corner(-1.0, -1.0),
                corner(1.0, -1.0),
                corner(1.0, 1.0),
                corner(-1.0, 1.0),
            ],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        };
        let mut st = DrawState::new(fb.width(), fb.height());
        st.clip_from_eye = eye.projection;
        st.eye_from_object = Mat4::IDENTITY;
        st.world_from_object = eye.view.inverse();
        st.lighting = None;
        st.cull = Cull::None;
        st.depth_test = None;
        st.depth_write = false;
        st.clear = clear;
        let mut unit = TextureUnit::new(bg.sampler.bind(&bg.texture)?);
        unit.env = EnvMode::Replace;
        unit.environment = Some(EnvLookup {
            layout: bg.layout,
            direction: Direction::View,
            ..EnvLookup::default()
        });
        st.units.push(unit);
        pipeline::draw(fb, &mesh, &st)?;
        Ok(())
    }
}
