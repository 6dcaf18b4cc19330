//! The batch path: eight lookups at a time, for `sample_many`.
//!
//! 1. The level of detail of eight footprints is computed lane by lane with the same scalar
//!    formulas as [`super::lod`], in a branch-free loop the compiler vectorises.
//! 2. When all eight lanes read the same level(s) with the same filter (magnification, or a
//!    trilinear blend of one pair of levels, which is what neighbouring pixels almost always
//!    do), the texel-space coordinates, indices and weights of all lanes are formed together;
//!    only the texel loads and the blend are per lane.
//! 3. Anything else (anisotropy, lanes on different levels) takes the one-at-a-time path.
//!
//! Every value is computed by the same operations in the same order as the scalar path, so
//! the results are identical bit for bit.

use glam::Vec4;

use super::bound::BoundTexture;
use super::filter::{fetch, floor_i32, linear_split, texel_coords, NoTrace};
use super::lod::{self, Levels};
use super::wrap::WrapMode;
use super::{Footprint, MagFilter};
use crate::texture::Image;

const LANES: usize = 8;

/// Filters the same level for eight lanes: coordinates and weights lane-parallel, then the
/// loads and blends.
#[inline(always)]
fn level_lanes<S: WrapMode, T: WrapMode>(
    simd: bool,
    img: &Image,
    f: MagFilter,
    s: &[f32; LANES],
    t: &[f32; LANES],
    border: Vec4,
    out: &mut [Vec4; LANES],
) {
    #[cfg(target_arch = "x86_64")]
    {
        // SAFETY: `simd` is only set on the path compiled for (and chosen on) AVX2 and FMA.
        if simd && unsafe { super::simd::level8::<S, T>(img, f, s, t, out) } {
            return;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = simd;
    let (w, h) = (img.width(), img.height());
    let mut u = [0f64; LANES];
    let mut v = [0f64; LANES];
    for k in 0..LANES {
        (u[k], v[k]) = texel_coords::<S, T>(img, s[k], t[k]);
    }
    let put = |o: &mut Vec4, c: Vec4| *o = c;
    match f {
        MagFilter::Nearest => {
            for k in 0..LANES {
                let (mut i, mut j) = (floor_i32(u[k]), floor_i32(v[k]));
                if S::CLAMP_COORD {
                    i = i.min(w as i32 - 1);
                }
                if T::CLAMP_COORD {
                    j = j.min(h as i32 - 1);
                }
                put(
                    &mut out[k],
                    fetch::<S, T, NoTrace>(img, i, j, border, 1.0, &mut NoTrace),
                );
            }
        }
        MagFilter::Linear => {
            let mut i0 = [0i32; LANES];
            let mut j0 = [0i32; LANES];
            let mut a = [0f32; LANES];
            let mut b = [0f32; LANES];
            for k in 0..LANES {
                (i0[k], a[k]) = linear_split(u[k]);
                (j0[k], b[k]) = linear_split(v[k]);
            }
            for k in 0..LANES {
                let t00 = fetch::<S, T, NoTrace>(img, i0[k], j0[k], border, 0.0, &mut NoTrace);
                let t10 = fetch::<S, T, NoTrace>(img, i0[k] + 1, j0[k], border, 0.0, &mut NoTrace);
                let t01 = fetch::<S, T, NoTrace>(img, i0[k], j0[k] + 1, border, 0.0, &mut NoTrace);
                let t11 =
                    fetch::<S, T, NoTrace>(img, i0[k] + 1, j0[k] + 1, border, 0.0, &mut NoTrace);
                let top = t00 + (t10 - t00) * a[k];
                let bottom = t01 + (t11 - t01) * a[k];
                put(&mut out[k], top + (bottom - top) * b[k]);
            }
        }
    }
}

/// Eight lookups at once, or `None` if the lanes do not share their levels (the caller then
/// takes the one-at-a-time path).
#[inline(always)]
pub(crate) fn lanes<S: WrapMode, T: WrapMode>(
    simd: bool,
    b: &BoundTexture<'_>,
    fps: &[Footprint],
    unit_bias: f32,
    out: &mut [Vec4; LANES],
) -> bool {
    let st = b.state();
    let levels = b.texture().levels(0);
    let base = b.base_level();
    let base_img = &levels[base as usize];
    let (w, h) = (base_img.width() as f32, base_img.height() as f32);
    let bias = st.lod_bias + unit_bias;
    let mut lam = [0f32; LANES];
    let mut s = [0f32; LANES];
    let mut t = [0f32; LANES];
    for k in 0..LANES {
        let fp = &fps[k];
        s[k] = fp.st.x;
        t[k] = fp.st.y;
        let r2 = lod::rho_sq(fp.d_dx.x * w, fp.d_dx.y * h, fp.d_dy.x * w, fp.d_dy.y * h);
        lam[k] = lod::lambda_sq(r2, bias, st.min_lod, st.max_lod);
    }
    let first = lod::select(lam[0], st.min_filter, base, b.last_level());
    match first {
        Levels::Magnify | Levels::One(_) => {
            if lam
                .iter()
                .any(|&l| lod::select(l, st.min_filter, base, b.last_level()) != first)
            {
                return false;
            }
            let (d, f) = match first {
                Levels::One(d) => (d, st.min_filter.texel_filter()),
                _ => (base, st.mag_filter),
            };
            level_lanes::<S, T>(simd, &levels[d as usize], f, &s, &t, b.border, out);
            true
        }
        Levels::Two(d1, d2, _) => {
            let mut frac = [0f32; LANES];
            for k in 0..LANES {
                match lod::select(lam[k], st.min_filter, base, b.last_level()) {
                    Levels::Two(e1, _, f) if e1 == d1 => frac[k] = f,
                    _ => return false,
                }
            }
            let f = st.min_filter.texel_filter();
            let mut lo = [Vec4::ZERO; LANES];
            let mut hi = [Vec4::ZERO; LANES];
            level_lanes::<S, T>(simd, &levels[d1 as usize], f, &s, &t, b.border, &mut lo);
            level_lanes::<S, T>(simd, &levels[d2 as usize], f, &s, &t, b.border, &mut hi);
            for k in 0..LANES {
                out[k] = lo[k] * (1.0 - frac[k]) + hi[k] * frac[k];
            }
            true
        }
    }
}
