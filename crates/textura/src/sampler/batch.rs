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
use super::filter::{self, Filtered};
use super::lod::{self, Levels};
use super::wrap::WrapMode;
use super::{Footprint, MagFilter};
use crate::texture::Image;

/// Lookups per batch step.
pub(crate) const LANES: usize = 8;

/// Where a run of lookups writes its results.
pub(crate) enum Out<'a> {
    /// Linear RGBA as `Vec4`.
    Rgba(&'a mut [Vec4]),
    /// RGBA8 texels (GL's unorm conversion of the `Vec4`).
    Rgba8(&'a mut [[u8; 4]]),
}

impl Out<'_> {
    /// The number of results it holds.
    pub(crate) fn len(&self) -> usize {
        match self {
            Out::Rgba(o) => o.len(),
            Out::Rgba8(o) => o.len(),
        }
    }

    /// The first `n` results (`n <= len`).
    pub(crate) fn take(self, n: usize) -> Self {
        match self {
            Out::Rgba(o) => Out::Rgba(&mut o[..n]),
            Out::Rgba8(o) => Out::Rgba8(&mut o[..n]),
        }
    }

    /// The same slice, borrowed again.
    pub(crate) fn reborrow(&mut self) -> Out<'_> {
        match self {
            Out::Rgba(o) => Out::Rgba(o),
            Out::Rgba8(o) => Out::Rgba8(o),
        }
    }

    /// Stores result `k`.
    #[inline(always)]
    pub(crate) fn put(&mut self, k: usize, c: Vec4) {
        match self {
            Out::Rgba(o) => o[k] = c,
            Out::Rgba8(o) => o[k] = crate::texture::image::to_unorm8x4(c),
        }
    }
}

/// What a run of lookups sharing one level of detail reads: one level with `filter`, or two
/// levels blended by `frac` (eq. 8.17).
pub(crate) struct RunLevels<'a> {
    /// The level, or the first of the two.
    pub(crate) lo: &'a Image,
    /// The second level and the blend weight, for the `*_MIPMAP_LINEAR` filters.
    pub(crate) hi: Option<(&'a Image, f32)>,
    /// The texel filter within each level.
    pub(crate) filter: MagFilter,
}

/// Filters the same level for eight lanes: with the AVX2 kernel where it applies (`SIMD`),
/// else lane by lane with the scalar kernels.
#[inline(always)]
fn level_lanes<S: WrapMode, T: WrapMode, O: Sink8, const SIMD: bool>(
    img: &Image,
    f: MagFilter,
    s: &[f32; LANES],
    t: &[f32; LANES],
    border: Vec4,
    out: &mut O,
) {
    #[cfg(target_arch = "x86_64")]
    if SIMD {
        use super::simd;
        if let Some(level) = simd::Level::<S, T>::new(img) {
            // SAFETY: `SIMD` is only set on the path compiled for (and chosen on) AVX2 and FMA.
            unsafe {
                let (sv, tv) = simd::load_st(s, t);
                out.store_fixed(level.filter8(f, sv, tv));
            }
            return;
        }
    }
    for k in 0..LANES {
        out.set_lane(
            k,
            filter::untraced::<S, T>(f, img, s[k], t[k], border).color(),
        );
    }
}

/// Eight RGBA results channel by channel: `[r, g, b, a]`, each of the eight lanes.
pub(crate) type Texels8 = [[f32; LANES]; 4];

/// Where eight results go: channel by channel ([`Texels8`], what a rasteriser shading eight
/// lanes wants) or as eight `Vec4` (`sample_many`); each stores the kernels' pairs directly.
pub(crate) trait Sink8 {
    /// Stores `c` as lane `k`.
    fn set_lane(&mut self, k: usize, c: Vec4);
    /// Stores the eight results of an AVX2 kernel.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    unsafe fn store_fixed(&mut self, c: super::simd::Fixed8);
}

impl Sink8 for Texels8 {
    #[inline(always)]
    fn set_lane(&mut self, k: usize, c: Vec4) {
        self[0][k] = c.x;
        self[1][k] = c.y;
        self[2][k] = c.z;
        self[3][k] = c.w;
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn store_fixed(&mut self, c: super::simd::Fixed8) {
        super::simd::store_lanes(c, self);
    }
}

impl Sink8 for [Vec4; LANES] {
    #[inline(always)]
    fn set_lane(&mut self, k: usize, c: Vec4) {
        self[k] = c;
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn store_fixed(&mut self, c: super::simd::Fixed8) {
        super::simd::store_rgba(c, self);
    }
}

/// Where lane `k` sits in [`Rgba8Pairs`]: lanes 0, 1, 4, 5, then 2, 3, 6, 7 (a permutation
/// that is its own inverse).
pub(crate) const PAIR_ORDER: [usize; LANES] = [0, 1, 4, 5, 2, 3, 6, 7];

/// Eight RGBA8 results (GL's unorm conversion of each colour,
/// [`crate::texture::image::to_unorm8x4`]) in [`PAIR_ORDER`]: the order in which the
/// fixed-point kernels hold their lanes, and the two pixel rows of a rasteriser's block of
/// two 2x2 quads side by side (what it writes straight to the framebuffer when the texel is
/// the fragment's colour). Each row is then one aligned half of the 32-byte store, which a
/// 16-byte load reads back without stalling.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub(crate) struct Rgba8Pairs(pub(crate) [[u8; 4]; LANES]);

impl Sink8 for Rgba8Pairs {
    #[inline(always)]
    fn set_lane(&mut self, k: usize, c: Vec4) {
        self.0[PAIR_ORDER[k]] = crate::texture::image::to_unorm8x4(c);
    }
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn store_fixed(&mut self, c: super::simd::Fixed8) {
        super::simd::store_rgba8_pairs(c, &mut self.0);
    }
}

/// Eight footprints in structure-of-arrays form (lane `k` of each array is footprint `k`):
/// what a rasteriser shading eight pixels at once has in its registers.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Lanes8 {
    pub(crate) s: [f32; LANES],
    pub(crate) t: [f32; LANES],
    pub(crate) ds_dx: [f32; LANES],
    pub(crate) dt_dx: [f32; LANES],
    pub(crate) ds_dy: [f32; LANES],
    pub(crate) dt_dy: [f32; LANES],
}

impl Lanes8 {
    /// The lanes of eight footprints.
    #[inline(always)]
    pub(crate) fn from_footprints(fps: &[Footprint; LANES]) -> Self {
        Lanes8 {
            s: std::array::from_fn(|k| fps[k].st.x),
            t: std::array::from_fn(|k| fps[k].st.y),
            ds_dx: std::array::from_fn(|k| fps[k].d_dx.x),
            dt_dx: std::array::from_fn(|k| fps[k].d_dx.y),
            ds_dy: std::array::from_fn(|k| fps[k].d_dy.x),
            dt_dy: std::array::from_fn(|k| fps[k].d_dy.y),
        }
    }

    /// Footprint `k`.
    #[inline(always)]
    pub(crate) fn footprint(&self, k: usize) -> Footprint {
        Footprint::new(
            self.s[k],
            self.t[k],
            self.ds_dx[k],
            self.dt_dx[k],
            self.ds_dy[k],
            self.dt_dy[k],
        )
    }
}

/// Eight lookups at once; `false` if the lanes do not share their levels (the caller then
/// takes the one-at-a-time path).
#[inline(always)]
pub(crate) fn lanes<S: WrapMode, T: WrapMode, O: Sink8, const SIMD: bool>(
    b: &BoundTexture<'_>,
    fp: &Lanes8,
    unit_bias: f32,
    out: &mut O,
) -> bool {
    let st = b.state();
    let levels = b.texture().levels(0);
    let base = b.base_level();
    let base_img = &levels[base as usize];
    let (w, h) = (base_img.width() as f32, base_img.height() as f32);
    let bias = st.lod_bias + unit_bias;
    let mut lam = [0f32; LANES];
    let (s, t) = (&fp.s, &fp.t);
    for k in 0..LANES {
        let r2 = lod::rho_sq(
            fp.ds_dx[k] * w,
            fp.dt_dx[k] * h,
            fp.ds_dy[k] * w,
            fp.dt_dy[k] * h,
        );
        lam[k] = lod::lambda_sq(r2, bias, st.min_lod, st.max_lod);
    }
    let first = lod::select(lam[0], st.min_filter, base, b.last_level());
    match first {
        Levels::Magnify | Levels::One(_) => {
            // Magnification is `lambda <= 0` (8.15); other single levels ask `select`.
            let same = if first == Levels::Magnify {
                lam.iter().fold(true, |ok, &l| ok & (l <= 0.0))
            } else {
                lam.iter()
                    .all(|&l| lod::select(l, st.min_filter, base, b.last_level()) == first)
            };
            if !same {
                return false;
            }
            let (d, f) = match first {
                Levels::One(d) => (d, st.min_filter.texel_filter()),
                _ => (base, st.mag_filter),
            };
            level_lanes::<S, T, _, SIMD>(&levels[d as usize], f, s, t, b.border, out);
            true
        }
        Levels::Two(d1, d2, _) => {
            // `select` gives lane k the same pair exactly when lambda > 0, base + lambda < q
            // and floor(base + lambda) = d1; its weight is then fract(lambda). The test is
            // branch-free so the eight lanes vectorise.
            let (lo, q) = (d1 as f32, b.last_level() as f32);
            let mut frac = [0f32; LANES];
            let mut same = true;
            for k in 0..LANES {
                let bl = base as f32 + lam[k];
                same &= (lam[k] > 0.0) & (bl < q) & (bl >= lo) & (bl < lo + 1.0);
                frac[k] = lam[k].fract();
            }
            if !same {
                return false;
            }
            let f = st.min_filter.texel_filter();
            let (img1, img2) = (&levels[d1 as usize], &levels[d2 as usize]);
            #[cfg(target_arch = "x86_64")]
            {
                use super::simd;
                // SAFETY: `simd` is only set on the path compiled for (and chosen on) AVX2 and FMA.
                let pair = SIMD.then(|| {
                    Some((
                        simd::Level::<S, T>::new(img1)?,
                        simd::Level::<S, T>::new(img2)?,
                    ))
                });
                if let Some((l1, l2)) = pair.flatten() {
                    unsafe {
                        let (sv, tv) = simd::load_st(s, t);
                        let (lo, hi) = (l1.filter8(f, sv, tv), l2.filter8(f, sv, tv));
                        let fv = simd::weights8(simd::load_st(&frac, &frac).0);
                        out.store_fixed(simd::blend_levels(lo, hi, fv));
                    }
                    return true;
                }
            }
            // Levels without an eight-lane form take the scalar kernels and blend.
            for k in 0..LANES {
                let lo = filter::untraced::<S, T>(f, img1, s[k], t[k], b.border);
                let hi = filter::untraced::<S, T>(f, img2, s[k], t[k], b.border);
                out.set_lane(k, Filtered::blend(lo, hi, frac[k]));
            }
            true
        }
    }
}
