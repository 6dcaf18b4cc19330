//! The rendering pipeline: OpenGL's fixed-function texturing pipeline in software.
//!
//! One draw runs these stages, in this order (all of it in [`draw`]):
//!
//! 1. vertex: transform, lighting per vertex, texgen, texture matrix ([`vertex`]);
//! 2. clip: against the view volume in homogeneous coordinates ([`clip`]);
//! 3. setup: snap to sub-pixels, orient, cull, bound ([`raster::Setup`]);
//! 4. raster: 2x2 quads with the top-left rule, two at a time as eight lanes, in horizontal
//!    bands over a thread pool ([`raster`]);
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
pub use state::{
    BlendFactor, Clear, CompareFunc, Cull, DrawState, Shading, TextureUnit, MAX_UNITS,
};
pub use texenv::{Combine, CombineFn, EnvMode, Operand, Source};
pub use texgen::TexGen;
pub use transform::Viewport;

use rayon::prelude::*;

use crate::error::{Error, Result};
use fragment::{Block, Plan};
use raster::Setup;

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

    // Two-sided per-vertex lighting: back faces take the back colours (Phong lights each
    // fragment with the facing it has, in `fragment::shade_block`).
    let back_colors = state.lighting.as_ref().is_some_and(|l| l.two_side)
        && matches!(state.shading, Shading::Flat | Shading::Gouraud);
    // 2-3. Clip, set up and cull, in submission order.
    let mut tris = Vec::with_capacity(mesh.triangles.len());
    let mut poly = Vec::with_capacity(9);
    for t in &mesh.triangles {
        let v = t.map(|i| processed[i as usize]);
        let provoking = v[2];
        clip::clip_triangle(v, &mut poly);
        for k in 1..poly.len().saturating_sub(1) {
            if let Some(mut s) = Setup::new(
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
                    if back_colors && !s.front {
                        s.use_back_colors();
                    }
                    tris.push(s);
                }
            }
        }
    }
    report.triangles = tris.len();

    // 4-7. Rasterise and shade, one band of rows per task.
    let plan = Plan::new(state);
    let wu = w as usize;
    let bands = fb
        .color
        .par_chunks_mut(BAND_ROWS * wu)
        .zip(fb.depth.par_chunks_mut(BAND_ROWS * wu));
    bands
        .enumerate()
        .for_each_init(Block::default, |block, (b, (color, depth))| {
            let y0 = (b * BAND_ROWS) as i64;
            let y1 = y0 + (color.len() / wu) as i64;
            if let Some(c) = state.clear {
                color.fill(framebuffer::clear_value_color(c.color));
                depth.fill(framebuffer::clear_value_depth(c.depth));
            }
            for t in &tris {
                if t.bounds[3] < y0 || t.bounds[1] >= y1 {
                    continue;
                }
                let band = Band {
                    y0,
                    y1,
                    w: wu,
                    color: &mut *color,
                    depth: &mut *depth,
                };
                rasterize(state, &plan, t, band, block);
            }
        });
    Ok(report)
}

/// The rows `y0..y1` of the framebuffer that one task owns.
struct Band<'a> {
    y0: i64,
    y1: i64,
    w: usize,
    color: &'a mut [[u8; 4]],
    depth: &'a mut [f32],
}

/// One triangle over one band, compiled for AVX2 and FMA where the CPU has them (the same
/// operations either way: Rust never fuses a multiply and an add on its own, so the pixels
/// are identical).
fn rasterize(state: &DrawState<'_>, plan: &Plan, t: &Setup, band: Band<'_>, block: &mut Block) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: the CPU has the features the function is compiled for.
            unsafe { rasterize_avx2(state, plan, t, band, block) };
            return;
        }
    }
    rasterize_band(state, plan, t, band, block)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn rasterize_avx2(
    state: &DrawState<'_>,
    plan: &Plan,
    t: &Setup,
    band: Band<'_>,
    block: &mut Block,
) {
    rasterize_band(state, plan, t, band, block)
}

/// Visits the quads of `t` inside the band two at a time (eight lanes) and shades each block.
#[inline(always)]
fn rasterize_band(state: &DrawState<'_>, plan: &Plan, t: &Setup, band: Band<'_>, blk: &mut Block) {
    use raster::{LANES, LANE_DX, LANE_DY};
    let Band {
        y0,
        y1,
        w,
        color,
        depth,
    } = band;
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
    let sx = t.step_x();
    let off = raster::lane_offsets(t);
    // Each edge's smallest offset over the block's lanes: a block whose corner value plus
    // that is positive for all three edges is inside whole (no tie to break).
    let off_min: [i64; 3] = std::array::from_fn(|k| off[k].iter().copied().fold(0, i64::min));
    let k_off: [usize; LANES] =
        std::array::from_fn(|i| LANE_DY[i] as usize * w + LANE_DX[i] as usize);
    let mut qy = ya & !1;
    while qy <= yb {
        let qx0 = xa & !1;
        let e_row = raster::edges_at(t, qx0, qy);
        let Some((n0, n1)) = raster::quad_span(t, &e_row, qx0, xb) else {
            qy += 2;
            continue;
        };
        let mut n = n0;
        while n <= n1 {
            let qx = qx0 + 2 * n;
            let corner: [i64; 3] = std::array::from_fn(|k| e_row[k] + 2 * n * sx[k]);
            n += 2;
            let interior = (0..3).all(|k| corner[k] + off_min[k] > 0)
                && qx >= xa
                && qx + 3 <= xb
                && qy >= ya
                && qy < yb;
            let mut bits = if interior { 0xff } else { 0u8 };
            if !interior {
                for i in 0..LANES {
                    let e = [
                        corner[0] + off[0][i],
                        corner[1] + off[1][i],
                        corner[2] + off[2][i],
                    ];
                    let (px, py) = (qx + LANE_DX[i], qy + LANE_DY[i]);
                    let inside =
                        raster::covered(&e, &tl) && px >= xa && px <= xb && py >= ya && py <= yb;
                    bits |= (inside as u8) << i;
                }
                if bits == 0 {
                    continue;
                }
            }
            // A quad with no covered pixel borrows the other quad's lanes, so that all eight
            // lanes lie on the surface (and usually share their mipmap levels).
            let src: [usize; LANES] = match (bits & 0x0f, bits & 0xf0) {
                (0, _) => [4, 5, 6, 7, 4, 5, 6, 7],
                (_, 0) => [0, 1, 2, 3, 0, 1, 2, 3],
                _ => [0, 1, 2, 3, 4, 5, 6, 7],
            };
            let ef: [[f64; LANES]; 3] = std::array::from_fn(|k| {
                let c = corner[k] as f64;
                std::array::from_fn(|i| c + off[k][src[i]] as f64)
            });
            let bary = raster::bary8(t, &ef);
            blk.z = bary.z;
            let k0 = (qy - y0) as usize * w + qx as usize;
            blk.k = k_off.map(|o| k0 + o);
            if early_depth {
                if let Some(f) = state.depth_test {
                    bits &= fragment::depth_mask(f, blk, depth);
                    if bits == 0 {
                        continue;
                    }
                }
            }
            if let Some(sample) = plan.direct {
                // Plan::direct excludes the alpha test, so depth was tested above.
                debug_assert!(early_depth);
                let tc = vertex::TEX;
                let fp = fragment::planar(
                    raster::slot8(t, &bary, tc),
                    raster::slot8(t, &bary, tc + 1),
                    raster::slot8(t, &bary, tc + 3),
                );
                fragment::shade_direct(state, sample, &fp, blk, bits, color, depth);
                continue;
            }
            raster::interpolate8(t, &bary, plan.slots, &mut blk.a);
            fragment::shade_block(
                state,
                plan,
                flat,
                t.front,
                blk,
                bits,
                color,
                depth,
                early_depth,
            );
        }
        qy += 2;
    }
}
