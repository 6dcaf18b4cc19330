//! The rendering pipeline: OpenGL's fixed-function texturing pipeline in software.
//!
//! One draw runs these stages, in this order (all of it in [`draw`]):
//!
//! 1. vertex: transform, lighting per vertex, texgen, texture matrix ([`vertex`]);
//! 2. clip: against the view volume in homogeneous coordinates ([`clip`]);
//! 3. setup: snap to sub-pixels, orient, cull, bound ([`raster::Setup`]);
//! 4. raster: 2x2 quads with the top-left rule, in horizontal bands over a thread pool ([`raster`]);
//! 5. interpolate: perspective-correct attributes, window depth;
//! 6. shade: Phong lighting, texture units and their environments, colour sum ([`fragment`]);
//! 7. output: alpha test, depth test, blending, writes ([`framebuffer`]).
//!
//! Each band of rows belongs to one thread and sees the triangles in submission order, so
//! the image is the same bit for bit for any number of threads; a draw touches no global state.

pub mod clip;
mod fragment;
pub mod framebuffer;
pub mod geometry;
pub mod lighting;
pub mod raster;
pub mod state;
pub mod texenv;
pub mod texgen;
pub mod transform;
pub mod vertex;

pub use framebuffer::Framebuffer;
pub use geometry::{Mesh, Vertex};
pub use lighting::{Light, Lighting, Material};
pub use state::{BlendFactor, CompareFunc, Cull, DrawState, Shading, TextureUnit, MAX_UNITS};
pub use texenv::{Combine, CombineFn, EnvMode, Operand, Source};
pub use texgen::TexGen;
pub use transform::Viewport;

use rayon::prelude::*;

use crate::error::{Error, Result};
use fragment::Scratch;
use raster::Setup;
use vertex::{NV, TEX};

/// Rows per band: the unit of parallel work (even, so quads never straddle two bands).
pub const BAND_ROWS: usize = 16;

/// What a draw reports besides the pixels.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DrawReport {
    /// Warnings the caller should show (incomplete textures, which GL silently ignores).
    pub warnings: Vec<String>,
    /// Triangles that reached rasterisation (after clipping, culling and degenerate removal).
    pub triangles: usize,
}

/// Draws `mesh` into `fb` with `state` (glDrawElements of triangles).
pub fn draw(fb: &mut Framebuffer, mesh: &Mesh, state: &DrawState<'_>) -> Result<DrawReport> {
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
            report.warnings.push(format!("texture unit {u}: {i}"));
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
    let (w, h) = (fb.width(), fb.height());

    // 1. Vertex stage, in parallel (each vertex is independent).
    let nm = vertex::normal_matrix(state);
    let processed: Vec<vertex::Processed> = mesh
        .vertices
        .par_iter()
        .map(|v| vertex::process(state, &nm, v))
        .collect();

    // 2-3. Clip, set up and cull, in submission order.
    let mut tris = Vec::with_capacity(mesh.triangles.len());
    let mut poly = Vec::with_capacity(9);
    for t in &mesh.triangles {
        let v = t.map(|i| processed[i as usize]);
        let provoking = v[2];
        clip::clip_triangle(v, &mut poly);
        for k in 1..poly.len().saturating_sub(1) {
            if let Some(s) = Setup::new(
                [&poly[0], &poly[k], &poly[k + 1]],
                &provoking,
                &state.viewport,
                w,
                h,
            ) {
                let culled = match state.cull {
                    Cull::None => false,
                    Cull::Back => !s.front,
                    Cull::Front => s.front,
                };
                if !culled {
                    tris.push(s);
                }
            }
        }
    }
    report.triangles = tris.len();

    // 4-7. Rasterise and shade, one band of rows per task.
    let chunks = attribute_chunks(state);
    let wu = w as usize;
    let bands = fb
        .color
        .par_chunks_mut(BAND_ROWS * wu)
        .zip(fb.depth.par_chunks_mut(BAND_ROWS * wu));
    bands
        .enumerate()
        .for_each_init(Scratch::default, |scratch, (b, (color, depth))| {
            let y0 = (b * BAND_ROWS) as i64;
            let y1 = y0 + (color.len() / wu) as i64;
            for t in &tris {
                if t.bounds[3] < y0 || t.bounds[1] >= y1 {
                    continue;
                }
                rasterize(state, t, chunks, y0, y1, wu, color, depth, scratch);
            }
        });
    Ok(report)
}

/// How many eight-slot chunks of attributes this draw needs interpolated (the rest are
/// never read): see the slot order in [`vertex`].
fn attribute_chunks(state: &DrawState<'_>) -> usize {
    let mut end = vertex::PRIMARY + 4;
    if !state.units.is_empty() {
        end = end.max(TEX + 4 * state.units.len().min(MAX_UNITS));
    }
    if state.lighting.as_ref().is_some_and(|l| l.separate_specular) {
        end = end.max(vertex::SECONDARY + 4);
    }
    if state.shading == Shading::Phong && state.lighting.is_some() {
        end = end.max(vertex::NORMAL + 3);
    }
    end.div_ceil(8)
}

/// One triangle over one band, compiled for AVX2 and FMA where the CPU has them (the same
/// operations either way: Rust never fuses a multiply and an add on its own, so the pixels
/// are identical).
#[allow(clippy::too_many_arguments)]
fn rasterize(
    state: &DrawState<'_>,
    t: &Setup,
    chunks: usize,
    y0: i64,
    y1: i64,
    w: usize,
    color: &mut [[u8; 4]],
    depth: &mut [f32],
    sc: &mut Scratch,
) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU has the features the function is compiled for.
            unsafe { rasterize_avx2(state, t, chunks, y0, y1, w, color, depth, sc) };
            return;
        }
    }
    rasterize_band(state, t, chunks, y0, y1, w, color, depth, sc)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[allow(clippy::too_many_arguments)]
unsafe fn rasterize_avx2(
    state: &DrawState<'_>,
    t: &Setup,
    chunks: usize,
    y0: i64,
    y1: i64,
    w: usize,
    color: &mut [[u8; 4]],
    depth: &mut [f32],
    sc: &mut Scratch,
) {
    rasterize_band(state, t, chunks, y0, y1, w, color, depth, sc)
}

/// Visits the 2x2 quads of `t` inside rows `y0..y1`, then resolves its fragments.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rasterize_band(
    state: &DrawState<'_>,
    t: &Setup,
    chunks: usize,
    y0: i64,
    y1: i64,
    w: usize,
    color: &mut [[u8; 4]],
    depth: &mut [f32],
    sc: &mut Scratch,
) {
    let tl = [t.top_left(0), t.top_left(1), t.top_left(2)];
    let (mut xa, mut ya, mut xb, mut yb) = (
        t.bounds[0],
        t.bounds[1].max(y0),
        t.bounds[2],
        t.bounds[3].min(y1 - 1),
    );
    if let Some([sx, sy, sw, sh]) = state.scissor {
        xa = xa.max(sx as i64);
        ya = ya.max(sy as i64);
        xb = xb.min(sx as i64 + sw as i64 - 1);
        yb = yb.min(sy as i64 + sh as i64 - 1);
    }
    if xa > xb || ya > yb {
        return;
    }
    sc.clear();
    let flat = (state.shading == Shading::Flat).then_some(&t.flat);
    let early_depth = state.alpha_test.is_none();
    let (sx, sy) = (t.step_x(), t.step_y());
    let mut attrs = [[0.0f32; NV]; 4];
    let mut z = [0.0f32; 4];
    let mut qy = ya & !1;
    while qy <= yb {
        let qx0 = xa & !1;
        let mut e_row = raster::edges_at(t, qx0, qy);
        let mut qx = qx0;
        while qx <= xb {
            // The four pixels' edge values from the quad's corner, exactly.
            let e: [[i64; 3]; 4] = std::array::from_fn(|p| {
                std::array::from_fn(|k| e_row[k] + sx[k] * (p & 1) as i64 + sy[k] * (p >> 1) as i64)
            });
            // Coverage as bits (bit p for pixel p): testing "any" on a byte array just
            // written costs a store-forwarding stall per quad.
            let mut bits = 0u8;
            for p in 0..4 {
                let (px, py) = (qx + (p & 1) as i64, qy + (p >> 1) as i64);
                let inside =
                    raster::covered(&e[p], &tl) && px >= xa && px <= xb && py >= ya && py <= yb;
                bits |= (inside as u8) << p;
            }
            if bits != 0 {
                let mut mask: [bool; 4] = std::array::from_fn(|p| bits >> p & 1 != 0);
                let ks: [usize; 4] = std::array::from_fn(|p| {
                    (qy as usize + (p >> 1) - y0 as usize) * w + qx as usize + (p & 1)
                });
                for p in 0..4 {
                    z[p] = raster::interpolate(t, &e[p], chunks, &mut attrs[p]);
                    if early_depth && mask[p] {
                        if let Some(f) = state.depth_test {
                            mask[p] = f.passes(z[p], depth[ks[p]]);
                            bits &= !((!mask[p] as u8) << p);
                        }
                    }
                }
                if bits != 0 {
                    fragment::push_quad(state, flat, &attrs, &z, mask, ks, sc);
                }
            }
            for k in 0..3 {
                e_row[k] += 2 * sx[k];
            }
            qx += 2;
        }
        qy += 2;
    }
    fragment::resolve(state, sc, color, depth, early_depth);
}
