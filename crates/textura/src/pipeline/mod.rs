//! The rendering pipeline: OpenGL's fixed-function texturing pipeline in software.
//!
//! One draw runs these stages, in this order ([`draw`] calls them one after the other), each
//! in its own file:
//!
//! 1. vertex: transform, lighting per vertex, texgen, texture matrix ([`vertex`]);
//! 2. clip: against the view volume in homogeneous coordinates ([`clip`]);
//! 3. setup: snap to sub-pixels, orient, cull, bound ([`raster::Setup`]);
//! 4. raster: 2x2 quads with the top-left rule, two at a time as eight lanes, in horizontal
//!    bands over a thread pool ([`raster`]);
//! 5. interpolate: barycentrics, perspective-correct attributes, window depth (`interpolate`);
//! 6. shade: Phong lighting, texture units and their environments, colour sum (`fragment`);
//! 7. output: alpha test, depth test, blending, writes (`output`), into the [`framebuffer`].
//!
//! Each band of rows belongs to one thread and sees the triangles in submission order, so
//! the image is the same bit for bit for any number of threads; a draw touches no global state.

pub mod clip;
mod fragment;
pub mod framebuffer;
pub mod geometry;
mod interpolate;
pub mod lighting;
mod mapped;
mod output;
pub mod raster;
pub mod state;
pub mod surface;
pub mod texenv;
pub mod texgen;
pub mod transform;
pub mod vertex;

pub use framebuffer::Framebuffer;
pub use geometry::{Mesh, Vertex};
pub use lighting::{Light, Lighting, Material};
pub use state::{
    BlendFactor, Clear, CompareFunc, Cull, DrawState, Shading, TextureUnit, MAX_UNITS,
};
pub use surface::{SurfaceKind, SurfaceMap};
pub use texenv::{Combine, CombineFn, EnvMode, Operand, Source};
pub use texgen::TexGen;
pub use transform::Viewport;

use rayon::prelude::*;

use crate::error::{Error, Result, Warning};
use fragment::{Plan, Primary};
use framebuffer::SetupList;
use interpolate::Block;
use raster::{Band, Setup};

/// Rows per band: the unit of parallel work (even, so quads never straddle two bands).
pub const BAND_ROWS: usize = 16;

/// Rows per band for a draw of at most [`FEW_TRIANGLES`] triangles (quads, planes: a few
/// triangles over much of the frame), and for every draw into a frame of fewer than
/// [`MIN_BANDS`] bands of [`BAND_ROWS`]. A band is the smallest piece of work a thread can take
/// while the other finishes, so thin bands balance the threads (a frame of 192 rows is 12
/// bands of 16, 24 of 8); but each band walks each of its triangles, which costs a mesh of
/// small triangles more the thinner the bands (lecture_shaded's teapot, 256 rows: 7% slower in
/// bands of 8; the lit sphere at 192 rows: 6% faster).
pub const THIN_BAND_ROWS: usize = 8;

/// At most this many triangles in a draw take [`THIN_BAND_ROWS`].
pub const FEW_TRIANGLES: usize = 64;

/// A frame of fewer bands of [`BAND_ROWS`] than this (fewer than 256 rows) takes
/// [`THIN_BAND_ROWS`] for every draw.
pub const MIN_BANDS: usize = 16;

/// What a draw reports besides the pixels.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawReport {
    /// Warnings the caller should show (incomplete textures, which GL silently ignores).
    pub warnings: Vec<Warning>,
    /// Triangles that reached rasterisation (after clipping, culling and degenerate removal).
    pub triangles: usize,
}

/// Draws `mesh` into `fb` with `state` (glDrawElements of triangles): the stages in order.
pub fn draw(fb: &mut Framebuffer, mesh: &Mesh, state: &DrawState<'_>) -> Result<DrawReport> {
    let mut report = check(mesh, state)?;
    // 1. Vertex stage.
    let processed = vertex_stage(mesh, state);
    // 2-7, a chunk of triangles at a time, so that a draw's working memory does not grow
    // with the mesh: clip, set up and cull in submission order (2-3), then rasterise,
    // interpolate, shade and write, one band of rows per task (4-7). Every band sees the
    // chunks in order, so the image is the one an unchunked draw makes.
    let plan = Plan::new(state, fb.is_hdr(), Primary::of(state, &processed));
    let mut clear = state.clear;
    let mut list = std::mem::take(&mut fb.setups.0);
    for chunk in mesh.triangles.chunks(TRIANGLE_CHUNK) {
        let size = (fb.width(), fb.height());
        let tris = setup_stage(chunk, state, &plan, &processed, size, list);
        report.triangles += tris.len();
        raster_stage(fb, state, &plan, clear.take(), &tris);
        list = tris.all;
    }
    if list.len() > SetupList::KEEP {
        list.truncate(SetupList::KEEP);
        list.shrink_to_fit();
    }
    fb.setups.0 = list;
    if let Some(c) = clear {
        // No triangle: the clear on its own.
        fb.clear_color(c.color);
        fb.clear_depth(c.depth);
    }
    Ok(report)
}

/// Triangles set up at once (about 1 KiB each): a bound on a draw's working memory beyond
/// its vertices, whatever the mesh.
pub const TRIANGLE_CHUNK: usize = 1 << 16;

/// Validates the draw's inputs; the report holds the warnings about its units.
fn check(mesh: &Mesh, state: &DrawState<'_>) -> Result<DrawReport> {
    mesh.validate()?;
    if state.units.len() > MAX_UNITS {
        return Err(Error::invalid(
            "texture units",
            format!("{} given, at most {MAX_UNITS}", state.units.len()),
        ));
    }
    let mut report = DrawReport::default();
    for (u, unit) in state.units.iter().enumerate() {
        if let Some(i) = unit.texture.incomplete() {
            report.warnings.push(Warning::IncompleteTexture {
                unit: u,
                reason: i.clone(),
            });
        }
        if let Some(e) = &unit.environment {
            let cube = unit.texture.texture().target() == crate::texture::Target::CubeMap;
            let why = if !e.layout.is_environment() {
                Some("the \"2d\" layout is not looked up by direction")
            } else if (e.layout == crate::environment::Layout::Cube) != cube {
                Some("a cube layout needs a cube-map texture, the other layouts a 2D one")
            } else if unit.mapping.is_some() {
                Some("a unit has either a mapping or an environment lookup, not both")
            } else {
                None
            };
            if let Some(why) = why {
                return Err(Error::invalid(format!("unit {u} environment"), why));
            }
        }
        if unit.texcoord >= geometry::MAX_TEXCOORDS {
            return Err(Error::invalid(
                format!("unit {u} texcoord"),
                format!(
                    "set {} does not exist (0..{})",
                    unit.texcoord,
                    geometry::MAX_TEXCOORDS
                ),
            ));
        }
    }
    Ok(report)
}

/// Stage 1, in parallel (each vertex is independent).
fn vertex_stage(mesh: &Mesh, state: &DrawState<'_>) -> Vec<vertex::Processed> {
    let pd = vertex::PerDraw::new(state);
    let process = |v| vertex::process(state, &pd, v);
    if mesh.vertices.len() <= SERIAL_VERTICES {
        mesh.vertices.iter().map(process).collect()
    } else {
        mesh.vertices.par_iter().map(process).collect()
    }
}

/// Meshes of at most this many vertices are transformed and lit on the drawing thread: a
/// quad's four vertices sent to the pool cost more in waking its threads than they take.
const SERIAL_VERTICES: usize = 256;

/// Triangles one set-up task takes ([`setup_stage`]).
const SETUP_TASK: usize = 256;

/// A chunk's set-up triangles in submission order: run `r`'s (triangles
/// `r * SETUP_TASK..` of the chunk) are `all[r * SETUP_TASK..][..used]`, then its `extra`
/// (the pieces of clipped triangles beyond one per triangle).
struct SetUp {
    all: Vec<Setup>,
    runs: Vec<(usize, Vec<Setup>)>,
}

impl SetUp {
    /// How many triangles it holds.
    fn len(&self) -> usize {
        self.runs
            .iter()
            .map(|(used, extra)| used + extra.len())
            .sum()
    }

    /// The triangles in submission order.
    fn iter(&self) -> impl Iterator<Item = &Setup> {
        self.runs
            .iter()
            .enumerate()
            .flat_map(|(r, (used, extra))| self.all[r * SETUP_TASK..][..*used].iter().chain(extra))
    }
}

/// Stages 2-3: each triangle clipped, its pieces set up, culled or kept, in submission order:
/// runs of [`SETUP_TASK`] triangles in parallel (each triangle's set-up is its own, so the
/// runs, kept in order, are the same whatever the thread count). A tessellated mesh's
/// set-up was a tenth of its frame, run on one thread while the others waited.
///
/// The runs write into one list, `all` (the framebuffer's [`SetupList`]), a slot per
/// triangle, grown here on the drawing thread where it is too short (lists allocated per
/// run on the pool's threads went back to the system and came back page-faulted every
/// frame).
fn setup_stage(
    triangles: &[[u32; 3]],
    state: &DrawState<'_>,
    plan: &Plan,
    processed: &[vertex::Processed],
    size: (u32, u32),
    mut all: Vec<Setup>,
) -> SetUp {
    let draw = SetupDraw::new(state, plan, size);
    // Each vertex's window position once (the triangles inside the view volume take them
    // from here; clipped ones form their new vertices' own).
    let windowed: Vec<Option<raster::Windowed>> = processed
        .par_iter()
        .with_min_len(SETUP_TASK)
        .map(|v| raster::Windowed::of(v, &state.viewport))
        .collect();
    let n = triangles.len();
    if all.len() < n {
        all.resize(n, Setup::ZERO);
    }
    let runs = all[..n]
        .par_chunks_mut(SETUP_TASK)
        .zip(triangles.par_chunks(SETUP_TASK))
        .map(|(slots, run)| setup_run(run, state, &draw, processed, &windowed, slots))
        .collect();
    SetUp { all, runs }
}

/// What every triangle of a draw is set up with, found once per draw ([`setup_stage`]).
struct SetupDraw {
    /// Two-sided per-vertex lighting: back faces take the back colours (Phong lights each
    /// fragment with the facing it has, in `fragment::shade_block`).
    back_colors: bool,
    /// The attribute slots the draw reads (bit `c` for slot `c`): the shader's, unit 0's
    /// coordinates for the direct path, the back colours that replace the front ones and
    /// the periodic coordinates whose seams are resolved.
    attrs: u64,
    /// Per-vertex mappings with a periodic coordinate (atan2's seam): the slots to resolve.
    seams: Vec<usize>,
    /// The framebuffer's size.
    size: (u32, u32),
}

impl SetupDraw {
    /// The parameters of a draw with `state` and `plan` into a framebuffer of `size`.
    fn new(state: &DrawState<'_>, plan: &Plan, size: (u32, u32)) -> SetupDraw {
        let back_colors = state.lighting.as_ref().is_some_and(|l| l.two_side)
            && matches!(state.shading, Shading::Flat | Shading::Gouraud);
        let mut attrs = plan.used;
        if plan.direct.is_some() {
            attrs |= vertex::slot_range(vertex::TEX, vertex::TEX + 4);
        }
        if back_colors {
            attrs |= vertex::slot_range(vertex::BACK_PRIMARY, vertex::BACK_SECONDARY + 4);
        }
        let seams = state
            .units
            .iter()
            .enumerate()
            .filter_map(|(u, unit)| {
                let um = unit
                    .mapping
                    .filter(|m| m.per == crate::mapping::Per::Vertex)?;
                Some(vertex::TEX + 4 * u + um.periodic()?)
            })
            .collect::<Vec<_>>();
        for &c in &seams {
            attrs |= 1 << c;
        }
        SetupDraw {
            back_colors,
            attrs,
            seams,
            size,
        }
    }
}

/// [`setup_stage`] of one run of triangles, in order: the first `used` of `slots` (the
/// returned count), then the returned extra triangles. The slots past `used` keep what they
/// held.
fn setup_run(
    triangles: &[[u32; 3]],
    state: &DrawState<'_>,
    draw: &SetupDraw,
    processed: &[vertex::Processed],
    windowed: &[Option<raster::Windowed>],
    slots: &mut [Setup],
) -> (usize, Vec<Setup>) {
    let SetupDraw {
        back_colors,
        attrs,
        ref seams,
        size,
    } = *draw;
    let mut poly = Vec::with_capacity(9);
    let (mut used, mut extra) = (0, Vec::new());
    let n_slots = slots.len();
    // Set up one triangle of clipped vertices: cull, back colours, affine. In place (see
    // `Setup::set_up`) in the next free slot, or at the end of `extra` once the slots are
    // full, which is kept only if it is neither degenerate nor culled.
    let mut push = |tri: [&vertex::Processed; 3],
                    win: Option<[raster::Windowed; 3]>,
                    provoking: &vertex::Processed| {
        let in_slots = used < n_slots;
        let s = if in_slots {
            &mut slots[used]
        } else {
            extra.push(Setup::ZERO);
            let Some(s) = extra.last_mut() else {
                return;
            };
            s
        };
        let set = match win {
            Some(win) => s.set_up_windowed(tri, win, provoking, size, attrs),
            None => s.set_up(tri, provoking, &state.viewport, size, attrs),
        };
        let kept = set
            && match state.cull {
                Cull::None => true,
                Cull::Back => s.front,
                Cull::Front => !s.front,
            };
        if !kept {
            if !in_slots {
                extra.pop();
            }
            return;
        }
        if back_colors && !s.front {
            s.use_back_colors();
        }
        if !state.perspective_correct {
            s.make_affine(attrs);
        }
        used += usize::from(in_slots);
    };
    for t in triangles {
        // Most triangles are wholly inside the view volume: set up from the vertices where
        // they are (clipping would hand back the same three).
        let r = t.map(|i| &processed[i as usize]);
        if seams.is_empty() && r.iter().all(|v| clip::inside(v.clip)) {
            // (A vertex without a window position, `w_c <= 0` or not finite, drops the
            // triangle, as `Setup::set_up` would.)
            if let [Some(a), Some(b), Some(c)] = t.map(|i| windowed[i as usize]) {
                push(r, Some([a, b, c]), r[2]);
            }
            continue;
        }
        let v = t.map(|i| processed[i as usize]);
        let provoking = if seams.is_empty() {
            let provoking = v[2];
            clip::clip_triangle(v, &mut poly);
            provoking
        } else {
            let mut v = v;
            for &c in seams {
                unwrap_seam(&mut v, c);
            }
            let provoking = v[2];
            clip::clip_triangle(v, &mut poly);
            provoking
        };
        for k in 1..poly.len().saturating_sub(1) {
            push([&poly[0], &poly[k], &poly[k + 1]], None, &provoking);
        }
    }
    (used, extra)
}

/// Resolves the seam of the periodic coordinate in slot `c` ([`crate::mapping::unwrap_periodic`]).
fn unwrap_seam(v: &mut [vertex::Processed; 3], c: usize) {
    let [a, b, d] = v;
    crate::mapping::unwrap_periodic(
        [&mut a.attrs[c], &mut b.attrs[c], &mut d.attrs[c]],
        [false; 3],
    );
}

/// Stages 4-7 over bands of [`BAND_ROWS`] rows ([`THIN_BAND_ROWS`] for a draw of a few
/// triangles or a frame of few bands), one task each: every band sees the triangles in
/// submission order (so the image depends neither on the thread count nor on the bands), and
/// clears itself first when given the draw's clear.
fn raster_stage(
    fb: &mut Framebuffer,
    state: &DrawState<'_>,
    plan: &Plan,
    clear: Option<Clear>,
    tris: &SetUp,
) {
    let wu = fb.width() as usize;
    let thin = tris.len() <= FEW_TRIANGLES || (fb.height() as usize) < MIN_BANDS * BAND_ROWS;
    let band_rows = if thin { THIN_BAND_ROWS } else { BAND_ROWS };
    let rows = band_rows * wu;
    // The triangles of each band, in submission order (binned once, rather than every band
    // scanning every triangle's bounds: a mesh's many small triangles made that scan a
    // tenth of its frame). `first[b]..first[b + 1]` indexes `binned` for band `b`.
    let bands = (fb.height() as usize).div_ceil(band_rows);
    let band_range = |t: &Setup| {
        let (y0, y1) = (t.bounds[1].max(0) as usize, t.bounds[3].max(0) as usize);
        (y0 / band_rows).min(bands)..(y1 / band_rows + 1).min(bands)
    };
    let mut first = vec![0usize; bands + 1];
    for t in tris.iter() {
        for b in band_range(t) {
            first[b + 1] += 1;
        }
    }
    for b in 0..bands {
        first[b + 1] += first[b];
    }
    // References straight to the triangles (a placeholder fills the list until the second
    // pass has put every one in place): an index into a flattened list of them was 1% more
    // instructions on a tessellated mesh.
    let empty = Setup::ZERO;
    let mut binned: Vec<&Setup> = vec![&empty; first[bands]];
    let mut next = first.clone();
    for t in tris.iter() {
        for b in band_range(t) {
            binned[next[b]] = t;
            next[b] += 1;
        }
    }
    let run = |block: &mut Block,
               b: usize,
               color: &mut [[u8; 4]],
               hdr: &mut [[f32; 4]],
               depth: &mut [f32]| {
        let y0 = (b * band_rows) as i64;
        let y1 = y0 + (color.len() / wu) as i64;
        if let Some(c) = clear {
            framebuffer::fill(color, framebuffer::clear_value_color(c.color));
            framebuffer::fill(hdr, c.color.to_array());
            framebuffer::fill(depth, framebuffer::clear_value_depth(c.depth));
        }
        let band = Band {
            y0,
            y1,
            w: wu,
            color,
            hdr,
            depth,
        };
        raster::rasterize(state, plan, &binned[first[b]..first[b + 1]], band, block);
    };
    // One task per band (`with_max_len(1)`): rayon's adaptive splitting otherwise hands a
    // thread runs of bands, and a draw covering a few bands (a quad of a packed mipmap, a
    // sphere in the middle of the frame) could leave one thread with all of them.
    if fb.hdr.is_empty() {
        fb.color
            .par_chunks_mut(rows)
            .zip(fb.depth.par_chunks_mut(rows))
            .enumerate()
            .with_max_len(1)
            .for_each_init(Block::default, |block, (b, (color, depth))| {
                run(block, b, color, &mut [], depth)
            });
    } else {
        fb.color
            .par_chunks_mut(rows)
            .zip(fb.hdr.par_chunks_mut(rows))
            .zip(fb.depth.par_chunks_mut(rows))
            .enumerate()
            .with_max_len(1)
            .for_each_init(Block::default, |block, (b, ((color, hdr), depth))| {
                run(block, b, color, hdr, depth)
            });
    }
}
