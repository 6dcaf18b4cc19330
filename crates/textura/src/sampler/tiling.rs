//! Lookups of a texture that tiles without repetition ([`crate::texture::Tiling`]): each is
//! made of ordinary lookups of the texture's levels with the fragment's own derivatives, so
//! the level of detail, the filters and anisotropy are GL's.
//!
//! - **Stochastic** (Heitz and Neyret 2018, [`crate::texture::stochastic`]): the triangle of
//!   the grid around `(s, t)`, three lookups of the Gaussianised texture at `(s, t)` plus each
//!   vertex's random offset, their variance-preserving blend, and the inverse histogram of the
//!   level(s) the lookups read.
//! - **Wang** ([`crate::texture::wang`]): with `(u, v)` = `(s, t)` times the cells per unit
//!   (the exemplar's size over the tile's), the cell `(floor u, floor v)` picks its tile, and the
//!   point moves into that tile of the 4 x 4 atlas: `((i + fract u) / 4, (j + fract v) / 4)`,
//!   the derivatives scaled alike.
//!
//! Eight lanes at a time, the same: three eight-lane lookups (or one) of the untiled
//! texture, then the blend per lane; the results equal [`BoundTexture::sample`]'s bit for bit.

use glam::{Vec2, Vec4};

use super::batch::{Sample8, Sink8};
use super::bound::BoundTexture;
use super::explain::Recorder;
use super::lanes::{Lanes8, LANES};
use super::lod::{self, Levels};
use super::Footprint;
use crate::texture::stochastic::{self, Histograms};
use crate::texture::wang::{Layout, ATLAS};
use crate::texture::Tiling;

/// One lookup of a tiled 2D texture.
pub(super) fn sample(b: &BoundTexture<'_>, t: &Tiling, fp: &Footprint, unit_bias: f32) -> Vec4 {
    match t {
        Tiling::Stochastic { histograms, seed } => {
            let (offsets, w) = blend_of(fp.st, *seed);
            let g: [Vec4; 3] = std::array::from_fn(|k| {
                let at = Footprint {
                    st: fp.st + offsets[k],
                    ..*fp
                };
                b.sample_untiled(&at, unit_bias)
            });
            let levels = b.levels_read(fp.d_dx, fp.d_dy, unit_bias);
            invert(histograms, levels, blend(g, w))
        }
        Tiling::Wang { layout, cells } => {
            b.sample_untiled(&in_atlas(*layout, *cells, fp), unit_bias)
        }
    }
}

/// [`sample`], step by step: the notes say what the tiling did, the levels and texels are
/// those of the lookups it made (in order).
pub(super) fn explain(
    b: &BoundTexture<'_>,
    t: &Tiling,
    fp: &Footprint,
    unit_bias: f32,
    rec: &mut Recorder,
) -> Vec4 {
    match t {
        Tiling::Stochastic { histograms, seed } => {
            let (v, w) = stochastic::triangle(fp.st.x, fp.st.y);
            let offsets = offsets_of(v, *seed);
            rec.note(format!(
                "tiling = stochastic: the grid triangle of ({}, {}) has vertices {v:?}, weights {w:?}",
                fp.st.x, fp.st.y
            ));
            let g: [Vec4; 3] = std::array::from_fn(|k| {
                let st = fp.st + offsets[k];
                let g = b.lookup(0, st, fp.d_dx, fp.d_dy, unit_bias, rec);
                rec.note(format!(
                    "lookup {k}: vertex {:?} offset ({:.4}, {:.4}) reads ({}, {}): Gaussianised {g}",
                    v[k], offsets[k].x, offsets[k].y, st.x, st.y
                ));
                g
            });
            let levels = b.levels_read(fp.d_dx, fp.d_dy, unit_bias);
            let blended = blend(g, w);
            let c = invert(histograms, levels, blended);
            rec.note(format!(
                "variance-preserving blend {blended}; the inverse histogram of {levels:?} gives {c}"
            ));
            c
        }
        Tiling::Wang { layout, cells } => {
            let at = in_atlas(*layout, *cells, fp);
            let (u, v) = (fp.st.x * cells.0, fp.st.y * cells.1);
            let (i, j) = layout.cell(u.floor() as i64, v.floor() as i64);
            rec.note(format!(
                "tiling = wang: cell ({}, {}) takes atlas tile ({i}, {j}): ({}, {}) reads ({}, {}) of the atlas",
                u.floor(),
                v.floor(),
                fp.st.x,
                fp.st.y,
                at.st.x,
                at.st.y
            ));
            b.lookup(0, at.st, at.d_dx, at.d_dy, unit_bias, rec)
        }
    }
}

/// The grid triangle's three offsets and weights at `st`.
#[inline(always)]
fn blend_of(st: Vec2, seed: u32) -> ([Vec2; 3], [f32; 3]) {
    let (v, w) = stochastic::triangle(st.x, st.y);
    (offsets_of(v, seed), w)
}

/// A Wang cell of the plane and its atlas tile (the last one looked up).
type CellTile = ((i64, i64), (u32, u32));

/// A grid triangle's vertices.
type Triangle = [(i32, i32); 3];

/// The offsets of a triangle's vertices.
#[inline(always)]
fn offsets_of(v: Triangle, seed: u32) -> [Vec2; 3] {
    v.map(|(i, j)| {
        let (x, y) = stochastic::offset(i, j, seed);
        Vec2::new(x, y)
    })
}

/// The variance-preserving blend of three Gaussianised values (the paper's equation 16).
#[inline(always)]
fn blend(g: [Vec4; 3], w: [f32; 3]) -> Vec4 {
    let sum = g[0] * w[0] + g[1] * w[1] + g[2] * w[2];
    let norm = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    (sum - Vec4::splat(0.5)) / norm + Vec4::splat(0.5)
}

/// The inverse histogram of the level(s) read, blended as the levels are.
#[inline(always)]
fn invert(h: &Histograms, levels: Levels, g: Vec4) -> Vec4 {
    match levels {
        Levels::Magnify => h.invert(0, g),
        Levels::One(d) => h.invert(d, g),
        Levels::Two(d1, d2, f) => {
            let (a, b) = (h.invert(d1, g), h.invert(d2, g));
            a + (b - a) * f
        }
    }
}

/// The factors from texture space to the atlas: `cells` per unit, 1/4 of the atlas per cell.
#[inline(always)]
fn atlas_scale(cells: (f32, f32)) -> Vec2 {
    Vec2::new(cells.0, cells.1) / ATLAS as f32
}

/// `fp` moved into its cell's tile of the Wang atlas.
#[inline(always)]
fn in_atlas(layout: Layout, cells: (f32, f32), fp: &Footprint) -> Footprint {
    let (s, t) = in_atlas_st(layout, cells, fp.st.x, fp.st.y, &mut None);
    let k = atlas_scale(cells);
    Footprint {
        st: Vec2::new(s, t),
        d_dx: fp.d_dx * k,
        d_dy: fp.d_dy * k,
    }
}

/// `(s, t)` in the atlas: with `(u, v) = (s, t) x cells`, the tile of cell
/// `(floor u, floor v)`, at `(fract u, fract v)`. A non-finite coordinate stays non-finite
/// (the sampler's rules then apply).
#[inline(always)]
fn in_atlas_st(
    layout: Layout,
    cells: (f32, f32),
    s: f32,
    t: f32,
    last: &mut Option<CellTile>,
) -> (f32, f32) {
    let (s, t) = (s * cells.0, t * cells.1);
    let (fs, ft) = (s.floor(), t.floor());
    let cell = (fs as i64, ft as i64);
    let (i, j) = match *last {
        Some((c, tile)) if c == cell => tile,
        _ => {
            let tile = layout.cell(cell.0, cell.1);
            *last = Some((cell, tile));
            tile
        }
    };
    let k = 1.0 / ATLAS as f32;
    ((i as f32 + (s - fs)) * k, (j as f32 + (t - ft)) * k)
}

/// The eight-lane lookup of a tiled texture (what [`BoundTexture::sample8`] hands out for
/// one).
pub(super) fn eight<O: Sink8>(b: &BoundTexture<'_>, fp: &Lanes8, unit_bias: f32, out: &mut O) {
    match b.texture().tiling() {
        Some(Tiling::Stochastic { histograms, seed }) => {
            let inner: Sample8<[Vec4; LANES]> = b.sample8_untiled();
            let mut offsets = [[Vec2::ZERO; 3]; LANES];
            let mut weights = [[0.0; 3]; LANES];
            // Neighbouring lanes are mostly in one triangle: its offsets are hashed once.
            let mut last: Option<(Triangle, [Vec2; 3])> = None;
            for k in 0..LANES {
                let (v, w) = stochastic::triangle(fp.s[k], fp.t[k]);
                offsets[k] = match last {
                    Some((lv, lo)) if lv == v => lo,
                    _ => {
                        let o = offsets_of(v, *seed);
                        last = Some((v, o));
                        o
                    }
                };
                weights[k] = w;
            }
            let mut g = [[Vec4::ZERO; LANES]; 3];
            for (v, gv) in g.iter_mut().enumerate() {
                let mut at = *fp;
                for k in 0..LANES {
                    at.s[k] += offsets[k][v].x;
                    at.t[k] += offsets[k][v].y;
                }
                inner(b, &at, unit_bias, gv);
            }
            let st = b.state();
            let isotropic = !b.anisotropic();
            let lam = isotropic.then(|| super::batch::lambdas(b, fp, unit_bias));
            for k in 0..LANES {
                let levels = match lam {
                    Some(l) => lod::select(l[k], st.min_filter, b.base_level(), b.last_level()),
                    None => {
                        let f = fp.footprint(k);
                        b.levels_read(f.d_dx, f.d_dy, unit_bias)
                    }
                };
                let c = blend([g[0][k], g[1][k], g[2][k]], weights[k]);
                out.set_lane(k, invert(histograms, levels, c));
            }
        }
        Some(Tiling::Wang { layout, cells }) => {
            let mut at = *fp;
            let k = atlas_scale(*cells);
            // Neighbouring lanes are mostly in one cell: its tile is hashed once.
            let mut last: Option<CellTile> = None;
            for l in 0..LANES {
                (at.s[l], at.t[l]) = in_atlas_st(*layout, *cells, fp.s[l], fp.t[l], &mut last);
                at.ds_dx[l] *= k.x;
                at.dt_dx[l] *= k.y;
                at.ds_dy[l] *= k.x;
                at.dt_dy[l] *= k.y;
            }
            b.sample8_untiled::<O>()(b, &at, unit_bias, out);
        }
        None => b.sample8_untiled::<O>()(b, fp, unit_bias, out),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::{MinFilter, SamplerState, Texels8};
    use crate::texture::{procedural::Procedural, BaseFormat, Encoding, Texture, TilingMode};

    #[test]
    fn tiled_eight_lanes_equal_one_at_a_time() {
        let img = Procedural::Perlin {
            frequency: 4,
            octaves: 3,
            seed: 5,
        }
        .generate(64, 64)
        .unwrap();
        for mode in [TilingMode::Stochastic, TilingMode::Wang] {
            let tex = Texture::tiled(
                img.clone(),
                BaseFormat::Rgba,
                Encoding::Unorm8,
                true,
                mode,
                3,
            )
            .unwrap();
            for aniso in [1.0, 8.0] {
                let state = SamplerState {
                    min_filter: MinFilter::LinearMipmapLinear,
                    max_anisotropy: aniso,
                    ..SamplerState::default()
                };
                let b = state.bind(&tex).unwrap();
                for spread in [0.0f32, 0.3, 4.0] {
                    let fp = Lanes8 {
                        s: std::array::from_fn(|k| -3.1 + 0.77 * k as f32),
                        t: std::array::from_fn(|k| 5.9 - 0.41 * k as f32),
                        ds_dx: std::array::from_fn(|k| 0.01 * (1.0 + spread * k as f32)),
                        dt_dx: [0.002; 8],
                        ds_dy: [-0.001; 8],
                        dt_dy: std::array::from_fn(|k| 0.004 + spread * 0.001 * k as f32),
                    };
                    let mut out = Texels8::default();
                    b.sample8::<Texels8>()(&b, &fp, 0.0, &mut out);
                    for k in 0..LANES {
                        let one = b.sample(&fp.footprint(k), 0.0);
                        // The explanation computes the same colour and says how.
                        let e = b.explain(&fp.footprint(k), 0.0);
                        assert_eq!(e.color, one);
                        assert!(e.notes[0].starts_with("tiling = "), "{:?}", e.notes);
                        let lane = Vec4::new(out[0][k], out[1][k], out[2][k], out[3][k]);
                        assert_eq!(lane, one, "{mode:?} aniso {aniso} spread {spread} lane {k}");
                    }
                }
            }
        }
    }
}
