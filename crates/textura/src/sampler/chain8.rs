//! The fused eight-lane lookup of the commonest bindings: a 2D texture with LINEAR
//! magnification and LINEAR or LINEAR_MIPMAP_LINEAR minification, isotropic (a receding
//! floor, a textured mesh, a photograph), with any of the eight-lane kernels: RGBA8 with
//! REPEAT on powers of two (the hot case), RGBA8 with the other wraps, and the float
//! kernels (sRGB and float texels, the border modes).
//!
//! [`Chain::lookup`] computes what the general eight-lane lookup (`batch::eight` with the
//! AVX2 kernels) computes for such a binding, bit for bit, with less around it: the levels'
//! kernels are chosen and checked once per binding ([`Chain::new`]) instead of once per level per
//! eight lookups, and the level of detail (eqs. 8.8-8.12), the level selection (8.14.3) and
//! both levels' filters (8.14.2, eq. 8.17) stay in registers, where the general path passes
//! them through arrays from one stage to the next. A block it does not take whole (lanes
//! that read different levels, lanes beyond the last level, a bias that is not finite)
//! is left to the general path, which also answers everything the binding has no fused
//! form for.
//!
//! Each step mirrors its scalar rule operation for operation (no fused multiply-add: Rust
//! does not contract the scalar code's `a * b + c`), so the bits are the rules' own; the
//! tests compare the two on random footprints.

use std::arch::x86_64::*;

use glam::Vec4;

use super::float8::{self, Float8};
use super::lanes::Lanes8;
use super::lod;
use super::simd::{self, AnyWrap, Fixed8, RepeatPow2};
use super::{MagFilter, MinFilter, SamplerState, Wrap, MAX_TEXTURE_LOD_BIAS};
use crate::texture::{Encoding, Image, Target, Texture};

/// Where [`Chain::lookup`] puts its eight results: the fixed-point kernels' or the float
/// kernels' (the eight-lane lookup's sinks, `batch::Sink8`).
pub(crate) trait Store8 {
    /// Stores the results of the RGBA8 fixed-point kernels.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    unsafe fn fixed(&mut self, c: Fixed8);
    /// Stores the results of the float kernels.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    unsafe fn float(&mut self, c: Float8);
}

/// Whether both wrap modes are REPEAT on a power-of-two texture (so on every level of its
/// chain): the case with its own AVX2 kernels (`simd::RepeatPow2`), which the general
/// eight-lane lookup takes for such a binding (`AnyWrap` otherwise).
#[inline]
pub(crate) fn repeats(texture: &Texture, wrap: (Wrap, Wrap)) -> bool {
    let img = &texture.levels(0)[0];
    wrap == (Wrap::Repeat, Wrap::Repeat)
        && img.width().is_power_of_two()
        && img.height().is_power_of_two()
}

/// The levels a binding may read, checked for the eight-lane kernels once, and the state
/// its level of detail needs.
#[derive(Clone)]
pub(crate) struct Chain<'a> {
    /// Levels `base..=q` as the kernels the general lookup would take for them read them.
    levels: Levels<'a>,
    /// The base level's width and height, as the level of detail scales by them.
    size: (f32, f32),
    base: u32,
    q: u32,
    /// `base` and `q` as floats (exact: levels are few), converted once rather than per block.
    base_q: (f32, f32),
    /// LINEAR_MIPMAP_LINEAR (else LINEAR, which never needs the level of detail).
    mipmapped: bool,
    /// [`repeats`] of the binding: which general lookup takes the blocks this one leaves.
    pub(crate) repeats: bool,
    /// Whether magnified lanes may join a blend of the base level and the next
    /// (`batch::at_lambdas`: not for float texels, which may hold an infinity).
    joins: bool,
    lod_bias: f32,
    min_lod: f32,
    max_lod: f32,
}

/// A chain's levels, for one of the two kinds of eight-lane kernel.
#[derive(Clone)]
enum Levels<'a> {
    /// RGBA8 with REPEAT on powers of two, every level with its quads
    /// (`Image::repeat_quads`): the fixed-point kernels reading them, with each level's width
    /// and height as floats.
    Quads(Vec<(simd::QuadLevel<'a>, (f32, f32))>),
    /// RGBA8 with REPEAT on powers of two (a level too large for quads): the fixed-point
    /// kernels, with each level's width and height as floats.
    Fixed(Vec<(simd::Level<'a, RepeatPow2>, (f32, f32))>),
    /// RGBA8 with the other wraps without a border (CLAMP_TO_EDGE, MIRRORED_REPEAT,
    /// MIRROR_CLAMP_TO_EDGE; REPEAT on other sizes): the fixed-point kernels' wraps as data.
    FixedAny(Vec<simd::Level<'a, AnyWrap>>),
    /// Levels the fixed-point kernels do not read (sRGB or float texels, RGBA8 with a
    /// border mode): the float kernels, any wrap, any size.
    Float(Vec<float8::Level<'a>>),
}

impl<'a> Chain<'a> {
    /// The chain of `texture` sampled with `state` (its effective wrap modes `wrap`, border
    /// colour `border`, levels `base..=q`), or `None` if the binding is not of the kind this
    /// lookup serves (the general lookups then serve it). `complete` is the texture's
    /// completeness for `state`.
    pub(crate) fn new(
        state: &SamplerState,
        texture: &'a Texture,
        (wrap, border): ((Wrap, Wrap), Vec4),
        (base, q): (u32, u32),
        complete: bool,
    ) -> Option<Self> {
        let mipmapped = match state.min_filter {
            MinFilter::Linear => false,
            MinFilter::LinearMipmapLinear => true,
            _ => return None,
        };
        // Anisotropy applies to mipmapped minification only (`BoundTexture::anisotropic`).
        let isotropic = !(mipmapped && state.max_anisotropy > 1.0);
        if !(complete
            && isotropic
            && texture.target() == Target::Texture2D
            && state.mag_filter == MagFilter::Linear)
        {
            return None;
        }
        let chain = texture.levels(0).get(base as usize..=q as usize)?;
        // The kernels the general lookup takes level by level: the fixed-point ones where
        // they read the level with either kind of wrap, else the float ones.
        let fixed = |img| {
            simd::Level::<RepeatPow2>::new(img, wrap).is_some()
                || simd::Level::<AnyWrap>::new(img, wrap).is_some()
        };
        // The general lookup's kind of wrap (`BoundTexture::repeats`).
        let repeats = repeats(texture, wrap);
        let sized = |img: &Image| (img.width() as f32, img.height() as f32);
        // Quads only where the kernels run: a copy of four times the image is made for them.
        let quads: Option<Vec<_>> = if crate::cpu::simd() {
            chain
                .iter()
                .map(|img| simd::QuadLevel::new(img, wrap).map(|l| (l, sized(img))))
                .collect()
        } else {
            None
        };
        let levels = if let Some(q) = quads {
            Levels::Quads(q)
        } else if repeats && chain.iter().all(fixed) {
            Levels::Fixed(
                chain
                    .iter()
                    .map(|img| simd::Level::new(img, wrap).map(|l| (l, sized(img))))
                    .collect::<Option<_>>()?,
            )
        } else if !repeats && chain.iter().all(fixed) {
            Levels::FixedAny(
                chain
                    .iter()
                    .map(|img| simd::Level::new(img, wrap))
                    .collect::<Option<_>>()?,
            )
        } else if !chain.iter().any(fixed) {
            Levels::Float(
                chain
                    .iter()
                    .map(|img| float8::Level::new(img, wrap, border))
                    .collect::<Option<_>>()?,
            )
        } else {
            return None;
        };
        let img = &chain[0];
        Some(Chain {
            levels,
            size: (img.width() as f32, img.height() as f32),
            base,
            q,
            base_q: (base as f32, q as f32),
            mipmapped,
            repeats,
            joins: texture.encoding() != Encoding::Float32,
            lod_bias: state.lod_bias,
            min_lod: state.min_lod,
            max_lod: state.max_lod,
        })
    }

    /// The eight lookups at `fp` with the texture unit's bias `unit_bias` into `out`, or
    /// `false` (nothing written) where the block is not one this lookup takes whole.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[inline(always)]
    pub(crate) unsafe fn lookup(&self, fp: &Lanes8, unit_bias: f32, out: &mut impl Store8) -> bool {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe {
            match &self.levels {
                Levels::Quads(_) => return self.lookup_quads(fp, unit_bias, out),
                Levels::Fixed(levels) => match self.select(&FixedLevels(levels), fp, unit_bias) {
                    Some(c) => out.fixed(c),
                    None => return false,
                },
                Levels::FixedAny(levels) => {
                    match self.select(&FixedAnyLevels(levels), fp, unit_bias) {
                        Some(c) => out.fixed(c),
                        None => return false,
                    }
                }
                Levels::Float(levels) => match self.select(&FloatLevels(levels), fp, unit_bias) {
                    Some(c) => out.float(c),
                    None => return false,
                },
            }
        }
        true
    }

    /// Whether the levels are RGBA8 with REPEAT on powers of two, read through their quads
    /// (`Image::repeat_quads`): the kind [`Chain::lookup_quads`] serves.
    pub(crate) fn has_quads(&self) -> bool {
        matches!(self.levels, Levels::Quads(_))
    }

    /// [`Chain::lookup`] for a chain of RGBA8 REPEAT levels with quads ([`Chain::has_quads`];
    /// `false` for the other kinds): the one kind a rasteriser inlines, so that the other kinds'
    /// code stays out of it.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[inline(always)]
    pub(crate) unsafe fn lookup_quads(
        &self,
        fp: &Lanes8,
        unit_bias: f32,
        out: &mut impl Store8,
    ) -> bool {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe {
            let Levels::Quads(levels) = &self.levels else {
                return false;
            };
            match self.select(&FixedLevels(levels), fp, unit_bias) {
                Some(c) => out.fixed(c),
                None => return false,
            }
        }
        true
    }

    /// The eight lookups with levels `levels`, or `None` where the block is not one this
    /// lookup takes whole (nothing is then computed that the general path would not compute
    /// again).
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[inline(always)]
    unsafe fn select<L: Kernel8>(&self, levels: &L, fp: &Lanes8, unit_bias: f32) -> Option<L::Out> {
        // SAFETY: the caller guarantees AVX2 and FMA; the loads read the 32-byte arrays of
        // `fp`, and the levels are `d - base` for `d` in `base..=q`.
        unsafe {
            let (s, t) = simd::load_st(&fp.s, &fp.t);
            if !self.mipmapped {
                // LINEAR with LINEAR: the level of detail cannot change what is read.
                return levels.one(0, s, t);
            }
            let r2 = rho_sq8(fp, self.size);
            let bias = self.lod_bias + unit_bias;
            // Every lane magnified: lambda <= 0 exactly when rho <= 1 without a bias and
            // with MIN_LOD <= 0 (`batch::lambdas_unless_magnified`).
            let magnified = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(r2, one())) == 0xff;
            if magnified && bias == 0.0 && self.min_lod <= 0.0 {
                return levels.one(0, s, t);
            }
            if !bias.is_finite() {
                return None;
            }
            let lam = lambda8(r2, bias, self.min_lod, self.max_lod);
            let top = simd::max8(lam);
            if top <= 0.0 {
                return None;
            }
            let (basef, qf) = self.base_q;
            let bl = _mm256_add_ps(_mm256_set1_ps(basef), lam);
            let minified = _mm256_cmp_ps::<_CMP_GT_OQ>(lam, _mm256_setzero_ps());
            let top_bl = basef + top;
            if top_bl >= qf {
                // Level q alone (`lod::select`): every minified lane at or beyond it, and
                // magnified lanes only where the base level is q (`batch::lanes_read`).
                let beyond = _mm256_cmp_ps::<_CMP_GE_OQ>(bl, _mm256_set1_ps(qf));
                let ok = if self.base == self.q {
                    _mm256_or_ps(beyond, _mm256_xor_ps(minified, all_ones()))
                } else {
                    _mm256_and_ps(beyond, minified)
                };
                if _mm256_movemask_ps(ok) != 0xff {
                    return None;
                }
                return levels.one((self.q - self.base) as usize, s, t);
            }
            // Levels d1 and d1 + 1, blended by fract(lambda): every lane minified inside
            // [d1, d1 + 1) and below q, or magnified where d1 is the base level and the
            // texels are not float (such a lane reads the base level's texel bit for bit at
            // weight 0: `batch::at_lambdas`).
            // SAFETY: `top_bl` is finite (the level of detail is clamped to finite limits)
            // and in `(base, q)`: above `base` as `top > 0`, below `q` by the test above, so
            // its floor is a `u32` (the conversion without `as`'s saturation tests).
            let d1: u32 = top_bl.floor().to_int_unchecked();
            let lo = d1 as f32;
            let inside = _mm256_and_ps(
                _mm256_and_ps(
                    minified,
                    _mm256_cmp_ps::<_CMP_LT_OQ>(bl, _mm256_set1_ps(qf)),
                ),
                _mm256_and_ps(
                    _mm256_cmp_ps::<_CMP_GE_OQ>(bl, _mm256_set1_ps(lo)),
                    _mm256_cmp_ps::<_CMP_LT_OQ>(bl, _mm256_set1_ps(lo + 1.0)),
                ),
            );
            let ok = if d1 == self.base && self.joins {
                _mm256_or_ps(inside, _mm256_xor_ps(minified, all_ones()))
            } else {
                inside
            };
            if _mm256_movemask_ps(ok) != 0xff {
                return None;
            }
            // fract(lambda) = lambda - trunc(lambda), 0 for magnified lanes.
            let fract = _mm256_sub_ps(lam, _mm256_round_ps::<_MM_FROUND_TO_ZERO>(lam));
            let frac = _mm256_and_ps(minified, fract);
            levels.two((d1 - self.base) as usize, s, t, frac)
        }
    }
}

/// What [`Chain::select`] asks of a chain's levels: LINEAR on one, or on two blended.
trait Kernel8 {
    /// The kernels' results.
    type Out;
    /// LINEAR on level `base + i` at eight `(s, t)`, or `None` where these kernels leave
    /// the block to the general lookup.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    unsafe fn one(&self, i: usize, s: __m256, t: __m256) -> Option<Self::Out>;
    /// LINEAR on levels `base + i` and the next, blended by `frac` (eq. 8.17).
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    unsafe fn two(&self, i: usize, s: __m256, t: __m256, frac: __m256) -> Option<Self::Out>;
}

/// A REPEAT power-of-two RGBA8 level's LINEAR at texel-space points below 2^21: read
/// through its quads or its texels, the same numbers.
trait Small8 {
    /// LINEAR at eight `(u, v)`.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA, and every lane must be below 2^21 in magnitude.
    unsafe fn linear8_small(&self, u: __m256, v: __m256) -> Fixed8;
}

impl Small8 for simd::Level<'_, RepeatPow2> {
    #[inline(always)]
    unsafe fn linear8_small(&self, u: __m256, v: __m256) -> Fixed8 {
        // SAFETY: the caller's guarantees are the kernel's preconditions.
        unsafe { simd::Level::linear8_small(self, u, v) }
    }
}

impl Small8 for simd::QuadLevel<'_> {
    #[inline(always)]
    unsafe fn linear8_small(&self, u: __m256, v: __m256) -> Fixed8 {
        // SAFETY: the caller's guarantees are the kernel's preconditions.
        unsafe { simd::QuadLevel::linear8_small(self, u, v) }
    }
}

/// The fixed-point kernels' REPEAT levels with their sizes as floats.
struct FixedLevels<'c, L>(&'c [(L, (f32, f32))]);

impl<L: Small8> FixedLevels<'_, L> {
    /// `s` and `t` in the texels of level `base + i` (exact: its sides are powers of two).
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[inline(always)]
    unsafe fn texel_space(&self, i: usize, s: __m256, t: __m256) -> (__m256, __m256) {
        // SAFETY: register arithmetic only; the caller guarantees AVX2.
        unsafe {
            let (w, h) = self.0[i].1;
            (
                _mm256_mul_ps(s, _mm256_set1_ps(w)),
                _mm256_mul_ps(t, _mm256_set1_ps(h)),
            )
        }
    }
}

impl<L: Small8> Kernel8 for FixedLevels<'_, L> {
    type Out = Fixed8;
    #[inline(always)]
    unsafe fn one(&self, i: usize, s: __m256, t: __m256) -> Option<Fixed8> {
        // SAFETY: AVX2 by the caller's guarantee; `small` is `linear8_small`'s precondition.
        // (An `if`, not `bool::then`: its closure was compiled out of line.)
        unsafe {
            let (u, v) = self.texel_space(i, s, t);
            if small(u, v) {
                Some(self.0[i].0.linear8_small(u, v))
            } else {
                None
            }
        }
    }
    #[inline(always)]
    unsafe fn two(&self, i: usize, s: __m256, t: __m256, frac: __m256) -> Option<Fixed8> {
        // SAFETY: as in `one`; the second level's sides are at most the first's, so its
        // coordinates are smaller (one size test for both).
        unsafe {
            let (u1, v1) = self.texel_space(i, s, t);
            if !small(u1, v1) {
                return None;
            }
            let (u2, v2) = self.texel_space(i + 1, s, t);
            let c1 = self.0[i].0.linear8_small(u1, v1);
            let c2 = self.0[i + 1].0.linear8_small(u2, v2);
            Some(simd::blend_levels(c1, c2, simd::weights8(frac)))
        }
    }
}

/// The fixed-point kernels' levels with their wraps as data.
struct FixedAnyLevels<'c, 'a>(&'c [simd::Level<'a, AnyWrap>]);

impl Kernel8 for FixedAnyLevels<'_, '_> {
    type Out = Fixed8;
    #[inline(always)]
    unsafe fn one(&self, i: usize, s: __m256, t: __m256) -> Option<Fixed8> {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe { Some(self.0[i].filter8(MagFilter::Linear, s, t)) }
    }
    #[inline(always)]
    unsafe fn two(&self, i: usize, s: __m256, t: __m256, frac: __m256) -> Option<Fixed8> {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe {
            let c1 = self.0[i].filter8(MagFilter::Linear, s, t);
            let c2 = self.0[i + 1].filter8(MagFilter::Linear, s, t);
            Some(simd::blend_levels(c1, c2, simd::weights8(frac)))
        }
    }
}

/// The float kernels' levels.
struct FloatLevels<'c, 'a>(&'c [float8::Level<'a>]);

impl Kernel8 for FloatLevels<'_, '_> {
    type Out = Float8;
    #[inline(always)]
    unsafe fn one(&self, i: usize, s: __m256, t: __m256) -> Option<Float8> {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe { Some(self.0[i].filter8(MagFilter::Linear, s, t)) }
    }
    #[inline(always)]
    unsafe fn two(&self, i: usize, s: __m256, t: __m256, frac: __m256) -> Option<Float8> {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe {
            let c1 = self.0[i].filter8(MagFilter::Linear, s, t);
            let c2 = self.0[i + 1].filter8(MagFilter::Linear, s, t);
            Some(float8::blend_levels(c1, c2, frac))
        }
    }
}

/// Whether every lane of `u` and `v` is below 2^21 in magnitude (so not NaN): what
/// [`simd::Level::linear8_small`] asks. Larger coordinates take the general path, whose split is
/// exact for them in f64.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn small(u: __m256, v: __m256) -> bool {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        let limit = _mm256_set1_ps((1u32 << 21) as f32);
        let abs = _mm256_set1_ps(-0.0);
        let both = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_LT_OQ>(_mm256_andnot_ps(abs, u), limit),
            _mm256_cmp_ps::<_CMP_LT_OQ>(_mm256_andnot_ps(abs, v), limit),
        );
        _mm256_movemask_ps(both) == 0xff
    }
}

/// 1.0 in every lane.
#[inline(always)]
unsafe fn one() -> __m256 {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe { _mm256_set1_ps(1.0) }
}

/// Every bit set.
#[inline(always)]
unsafe fn all_ones() -> __m256 {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe { _mm256_castsi256_ps(_mm256_set1_epi32(-1)) }
}

/// [`lod::rho_sq`] of eight footprints scaled to the base level's texels (`size`).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn rho_sq8(fp: &Lanes8, size: (f32, f32)) -> __m256 {
    // SAFETY: AVX2 by the caller's guarantee; 32-byte loads of 32-byte arrays.
    unsafe {
        let (w, h) = (_mm256_set1_ps(size.0), _mm256_set1_ps(size.1));
        // (A macro, not a closure: closures in these functions are compiled out of line.)
        macro_rules! ld {
            ($a:expr) => {
                _mm256_loadu_ps($a.as_ptr())
            };
        }
        let (ux, vx) = (
            _mm256_mul_ps(ld!(fp.ds_dx), w),
            _mm256_mul_ps(ld!(fp.dt_dx), h),
        );
        let (uy, vy) = (
            _mm256_mul_ps(ld!(fp.ds_dy), w),
            _mm256_mul_ps(ld!(fp.dt_dy), h),
        );
        let x = _mm256_add_ps(_mm256_mul_ps(ux, ux), _mm256_mul_ps(vx, vx));
        let y = _mm256_add_ps(_mm256_mul_ps(uy, uy), _mm256_mul_ps(vy, vy));
        // `if x > y { x } else { y }`, +inf where either is NaN.
        let m = _mm256_blendv_ps(y, x, _mm256_cmp_ps::<_CMP_GT_OQ>(x, y));
        let nan = _mm256_cmp_ps::<_CMP_UNORD_Q>(x, y);
        _mm256_blendv_ps(m, _mm256_set1_ps(f32::INFINITY), nan)
    }
}

/// [`lod::lambda_sq`] of eight `rho^2` with a finite `bias` and finite LOD limits (a
/// sampler's are: `SamplerState::validate`). Its result is then never NaN, so `max_ps` and
/// `min_ps` are `f32::max` and `f32::min` (a zero's sign aside, which nothing downstream
/// reads: `lambda <= 0` and `base + lambda` treat -0 as +0).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn lambda8(r2: __m256, bias: f32, min_lod: f32, max_lod: f32) -> __m256 {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        let b = bias.clamp(-MAX_TEXTURE_LOD_BIAS, MAX_TEXTURE_LOD_BIAS);
        let l = _mm256_add_ps(
            _mm256_mul_ps(_mm256_set1_ps(0.5), fast_log2_8(r2)),
            _mm256_set1_ps(b),
        );
        _mm256_min_ps(
            _mm256_max_ps(l, _mm256_set1_ps(min_lod)),
            _mm256_set1_ps(max_lod),
        )
    }
}

/// [`lod::fast_log2`] of eight lanes, operation for operation.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn fast_log2_8(x: __m256) -> __m256 {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        macro_rules! c {
            ($k:expr) => {
                _mm256_set1_ps(lod::FAST_LOG2_C[$k])
            };
        }
        macro_rules! q {
            ($k:expr, $t:expr) => {
                _mm256_add_ps(c!(2 * $k), _mm256_mul_ps(c!(2 * $k + 1), $t))
            };
        }
        let bits = _mm256_castps_si256(x);
        let e = _mm256_sub_epi32(
            _mm256_and_si256(_mm256_srli_epi32::<23>(bits), _mm256_set1_epi32(0xff)),
            _mm256_set1_epi32(127),
        );
        let m = _mm256_castsi256_ps(_mm256_or_si256(
            _mm256_and_si256(bits, _mm256_set1_epi32(0x007f_ffff)),
            _mm256_set1_epi32(0x3f80_0000),
        ));
        let big = _mm256_cmp_ps::<_CMP_GT_OQ>(m, _mm256_set1_ps(std::f32::consts::SQRT_2));
        let m = _mm256_blendv_ps(m, _mm256_mul_ps(m, _mm256_set1_ps(0.5)), big);
        // `big` is -1 where set: e + 1 there.
        let e = _mm256_sub_epi32(e, _mm256_castps_si256(big));
        let t = _mm256_sub_ps(m, one());
        let t2 = _mm256_mul_ps(t, t);
        let p = _mm256_add_ps(
            _mm256_add_ps(q!(0, t), _mm256_mul_ps(q!(1, t), t2)),
            _mm256_mul_ps(
                _mm256_add_ps(q!(2, t), _mm256_mul_ps(q!(3, t), t2)),
                _mm256_mul_ps(t2, t2),
            ),
        );
        let r = _mm256_add_ps(_mm256_cvtepi32_ps(e), _mm256_mul_ps(t, p));
        let zero = _mm256_cmp_ps::<_CMP_EQ_OQ>(x, _mm256_setzero_ps());
        let r = _mm256_blendv_ps(r, _mm256_set1_ps(f32::NEG_INFINITY), zero);
        let abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0), x);
        let finite = _mm256_cmp_ps::<_CMP_LT_OQ>(abs, _mm256_set1_ps(f32::INFINITY));
        _mm256_blendv_ps(_mm256_set1_ps(f32::INFINITY), r, finite)
    }
}

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec4};

    use super::*;
    use crate::sampler::lanes::{Rgba8Pairs, Texels8, PAIR_ORDER};
    use crate::sampler::lod::Levels;
    use crate::sampler::xorshift;
    use crate::texture::image::to_unorm8x4;
    use crate::texture::{procedural::Procedural, BaseFormat, Encoding};

    /// A float in `[lo, hi)` from the stream.
    fn uniform(next: &mut impl FnMut() -> u32, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * (next() >> 8) as f32 / (1u32 << 24) as f32
    }

    #[test]
    fn fused_lookups_equal_the_reference_and_take_every_kind_of_block() {
        if !crate::cpu::simd() {
            return;
        }
        // Blocks of random footprints at random scales (lanes near one another, so that most
        // blocks share their levels, and some far apart), through the binding's eight-lane
        // lookup (the fused one for these bindings, the general one for the blocks it leaves)
        // against the reference lookup of each lane; with the kinds of block the fused lookup
        // took counted by what the reference reads.
        // Every kind of kernel: RGBA8 with REPEAT on powers of two (fixed point); sRGB, float
        // texels, sides not powers of two and a border mode (float); RGBA8 with the other
        // wraps, on a power of two or not (fixed point, wraps as data); and the first case
        // again without quads (the fixed-point kernels reading texels, as for an image above
        // `QUADS_MAX_TEXELS`).
        let cases = [
            (64, 32, Encoding::Unorm8, (Wrap::Repeat, Wrap::Repeat)),
            (64, 32, Encoding::Srgb8, (Wrap::Repeat, Wrap::Repeat)),
            (
                48,
                20,
                Encoding::Srgb8,
                (Wrap::ClampToEdge, Wrap::MirroredRepeat),
            ),
            (
                64,
                32,
                Encoding::Unorm8,
                (Wrap::ClampToBorder, Wrap::Repeat),
            ),
            (48, 20, Encoding::Float32, (Wrap::Repeat, Wrap::Clamp)),
            (
                64,
                32,
                Encoding::Unorm8,
                (Wrap::ClampToEdge, Wrap::MirroredRepeat),
            ),
            (
                48,
                20,
                Encoding::Unorm8,
                (Wrap::Repeat, Wrap::MirrorClampToEdge),
            ),
            (64, 32, Encoding::Unorm8, (Wrap::Repeat, Wrap::Repeat)),
        ];
        let no_quads = cases.len() - 1;
        let mut next = xorshift(0x5eed);
        // Per case: (magnified whole, blended with magnified lanes joining, blended, level q
        // alone), and the blocks left to the general lookup.
        let mut took = [[0u32; 4]; 8];
        let mut left = [0u32; 8];
        for (case, &(w, h, enc, (wrap_s, wrap_t))) in cases.iter().enumerate() {
            crate::texture::image::NO_QUADS.set(case == no_quads);
            let img = Procedural::Random { seed: 3 }.generate(w, h).unwrap();
            let mut tex = Texture::with_mipmaps(img, BaseFormat::Rgba, enc).unwrap();
            for (base, max) in [(0, 1000), (1, 4)] {
                tex.set_level_range(base, max);
                for (min_filter, lod_bias, min_lod, max_lod) in [
                    (MinFilter::LinearMipmapLinear, 0.0, -1000.0, 1000.0),
                    (MinFilter::LinearMipmapLinear, 0.25, 0.5, 3.5),
                    (MinFilter::LinearMipmapLinear, -0.5, -1000.0, 2.0),
                    (MinFilter::Linear, 0.0, -1000.0, 1000.0),
                ] {
                    let state = SamplerState {
                        min_filter,
                        lod_bias,
                        min_lod,
                        max_lod,
                        wrap_s,
                        wrap_t,
                        border_color: Vec4::new(0.25, 0.5, 0.75, 1.0),
                        ..SamplerState::default()
                    };
                    let b = state.bind(&tex).unwrap();
                    let chain = b.chain8.as_ref().expect("a binding of the fused kind");
                    assert_eq!(chain.has_quads(), case == 0, "case {case}");
                    let (sample8, sample8_rgba8) =
                        (b.sample8::<Texels8>(), b.sample8::<Rgba8Pairs>());
                    for block in 0..4000 {
                        // Texel footprints from 1/16 to 64 texels of the base level, per block;
                        // lanes within 1% of one another, or (one block in eight) anywhere.
                        let spread = if block % 8 == 0 { 3.0 } else { 0.01 };
                        let scale = uniform(&mut next, -4.0, 6.0).exp2() / 64.0;
                        let mut lane = |_| {
                            let d = scale * uniform(&mut next, -spread, spread).exp2();
                            let a = uniform(&mut next, 0.0, std::f32::consts::TAU);
                            let r = uniform(&mut next, 0.2, 1.0);
                            (
                                d * a.cos(),
                                d * a.sin() * 2.0,
                                -d * r * a.sin(),
                                d * r * a.cos(),
                            )
                        };
                        let d: [(f32, f32, f32, f32); 8] = std::array::from_fn(&mut lane);
                        // One block in sixteen far out (beyond the fused filter's 2^21 texels).
                        let far = if block % 16 == 5 { 1e5 } else { 1.0 };
                        let (s0, t0) = (
                            far * uniform(&mut next, -2.0, 3.0),
                            uniform(&mut next, -2.0, 3.0),
                        );
                        let fp = Lanes8 {
                            s: std::array::from_fn(|k| s0 + 0.01 * k as f32),
                            t: std::array::from_fn(|k| t0 - 0.007 * k as f32),
                            ds_dx: d.map(|x| x.0),
                            dt_dx: d.map(|x| x.1),
                            ds_dy: d.map(|x| x.2),
                            dt_dy: d.map(|x| x.3),
                        };
                        let unit_bias = [0.0, 0.0, 0.5, -1.25][block % 4];
                        let mut out = Texels8::default();
                        let mut px = Rgba8Pairs::default();
                        // SAFETY: `cpu::simd` found AVX2 and FMA.
                        let mut by_chain = Texels8::default();
                        let fused = unsafe { chain.lookup(&fp, unit_bias, &mut by_chain) };
                        sample8(&b, &fp, unit_bias, &mut out);
                        assert!(!fused || by_chain == out, "case {case} block {block}");
                        sample8_rgba8(&b, &fp, unit_bias, &mut px);
                        let mut reads = [Levels::Magnify; 8];
                        for k in 0..8 {
                            let one = b.sample(&fp.footprint(k), unit_bias);
                            let got = Vec4::new(out[0][k], out[1][k], out[2][k], out[3][k]);
                            let at = format!("case {case} base {base} {min_filter:?} bias {lod_bias}+{unit_bias} lod [{min_lod}, {max_lod}] block {block} lane {k}");
                            assert_eq!(got, one, "{at}");
                            assert_eq!(px.0[PAIR_ORDER[k]], to_unorm8x4(one), "{at}, RGBA8");
                            let (dx, dy) = (Vec2::new(d[k].0, d[k].1), Vec2::new(d[k].2, d[k].3));
                            reads[k] = b.levels_read(dx, dy, unit_bias);
                        }
                        if !fused {
                            left[case] += 1;
                        } else if min_filter == MinFilter::LinearMipmapLinear {
                            let magnified = reads.iter().filter(|r| **r == Levels::Magnify).count();
                            let two = reads.iter().any(|r| matches!(r, Levels::Two(..)));
                            let kind = match (magnified, two) {
                                (8, _) => 0,
                                (1.., true) => 1,
                                (_, true) => 2,
                                _ => 3,
                            };
                            took[case][kind] += 1;
                        }
                    }
                }
            }
        }
        crate::texture::image::NO_QUADS.set(false);
        // Every kind taken many times in every case (magnified lanes join no blend of float
        // texels), and the general lookup left the rest.
        for case in 0..cases.len() {
            let joins = cases[case].2 != Encoding::Float32;
            let t = took[case];
            assert!(
                t.iter()
                    .enumerate()
                    .all(|(k, &n)| n > 100 || (k == 1 && !joins)),
                "case {case}: {t:?}"
            );
            assert!(left[case] > 1000, "case {case}: {}", left[case]);
        }
    }

    #[test]
    fn only_bindings_of_the_fused_kind_have_a_chain() {
        let img = Procedural::Random { seed: 3 }.generate(64, 32).unwrap();
        let pot = Texture::with_mipmaps(img, BaseFormat::Rgba, Encoding::Unorm8).unwrap();
        let img = Procedural::Random { seed: 3 }.generate(48, 32).unwrap();
        let npot = Texture::with_mipmaps(img.clone(), BaseFormat::Rgba, Encoding::Unorm8).unwrap();
        let srgb = Texture::with_mipmaps(img, BaseFormat::Rgba, Encoding::Srgb8).unwrap();
        let lml = SamplerState {
            min_filter: MinFilter::LinearMipmapLinear,
            ..SamplerState::default()
        };
        let with = |f: fn(&mut SamplerState)| {
            let mut st = lml;
            f(&mut st);
            st
        };
        let cases = [
            ("LINEAR_MIPMAP_LINEAR, RGBA8, REPEAT", lml, &pot, true),
            (
                "LINEAR",
                with(|st| st.min_filter = MinFilter::Linear),
                &pot,
                true,
            ),
            // RGBA8 on a side not a power of two, or with CLAMP_TO_EDGE: the fixed-point
            // kernels with their wraps as data.
            ("a side not a power of two", lml, &npot, true),
            (
                "CLAMP_TO_EDGE",
                with(|st| st.wrap_s = Wrap::ClampToEdge),
                &pot,
                true,
            ),
            // The float kernels: sRGB, and RGBA8 with a border mode.
            ("sRGB", lml, &srgb, true),
            (
                "CLAMP_TO_BORDER",
                with(|st| st.wrap_t = Wrap::ClampToBorder),
                &pot,
                true,
            ),
            (
                "NEAREST_MIPMAP_LINEAR",
                SamplerState::default(),
                &pot,
                false,
            ),
            (
                "anisotropic",
                with(|st| st.max_anisotropy = 4.0),
                &pot,
                false,
            ),
            (
                "NEAREST mag",
                with(|st| st.mag_filter = MagFilter::Nearest),
                &pot,
                false,
            ),
        ];
        for (what, state, tex, fused) in cases {
            assert_eq!(state.bind(tex).unwrap().chain8.is_some(), fused, "{what}");
        }
    }
}
