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
use fragment::Quad;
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
    let count = TEX + 4 * state.units.len();
    let wu = w as usize;
    let bands = fb
        .color
        .par_chunks_mut(BAND_ROWS * wu)
        .zip(fb.depth.par_chunks_mut(BAND_ROWS * wu));
    bands.enumerate().for_each(|(b, (color, depth))| {
        let y0 = (b * BAND_ROWS) as i64;
        let y1 = y0 + (color.len() / wu) as i64;
        for t in &tris {
            if t.bounds[3] < y0 || t.bounds[1] >= y1 {
                continue;
            }
            rasterize_band(state, t, count, y0, y1, wu, color, depth);
        }
    });
    Ok(report)
}

#[allow(clippy::too_many_arguments)]
fn rasterize_band(
    state: &DrawState<'_>,
    t: &Setup,
    count: usize,
    y0: i64,
    y1: i64,
    w: usize,
    color: &mut [[u8; 4]],
    depth: &mut [f32],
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
    let flat = (state.shading == Shading::Flat).then_some(&t.flat);
    let early_depth = state.alpha_test.is_none();
    let mut q = Quad {
        mask: [false; 4],
        attrs: [[0.0; NV]; 4],
        z: [0.0; 4],
    };
    let mut qy = ya & !1;
    while qy <= yb {
        let mut qx = xa & !1;
        while qx <= xb {
            let mut any = false;
            let mut e = [[0i64; 3]; 4];
            for p in 0..4 {
                let (px, py) = (qx + (p & 1) as i64, qy + (p >> 1) as i64);
                let (ep, inside) = raster::pixel(t, &tl, px, py);
                e[p] = ep;
                let in_rect = px >= xa && px <= xb && py >= ya && py <= yb;
                q.mask[p] = inside && in_rect;
                any |= q.mask[p];
            }
            if any {
                for p in 0..4 {
                    q.z[p] = raster::interpolate(t, &e[p], count, &mut q.attrs[p]);
                    if early_depth && q.mask[p] {
                        if let Some(f) = state.depth_test {
                            let (px, py) = (qx as usize + (p & 1), qy as usize + (p >> 1));
                            let k = (py - y0 as usize) * w + px;
                            q.mask[p] = f.passes(q.z[p], depth[k]);
                        }
                    }
                }
                if q.mask.iter().any(|&m| m) {
                    let c = fragment::shade(state, flat, &q);
                    for p in 0..4 {
                        if q.mask[p] {
                            let (px, py) = (qx as usize + (p & 1), qy as usize + (p >> 1));
                            let k = (py - y0 as usize) * w + px;
                            fragment::output(
                                state,
                                c[p],
                                q.z[p],
                                early_depth,
                                &mut color[k],
                                &mut depth[k],
                            );
                        }
                    }
                }
            }
            qx += 2;
        }
        qy += 2;
    }
}
