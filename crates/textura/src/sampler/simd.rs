//! AVX2 kernels for eight lookups in one level of an RGBA8 texture (x86-64 only): the third
//! layer of the sampler, under the f64 reference of the tests and the scalar twin in
//! [`super::filter`].
//!
//! They compute exactly what [`super::filter`]'s scalar kernels compute for an RGBA8 level
//! (the same texel coordinates, floor and wrap; the fixed-point texels and Q15 blends of
//! `filter::Filtered`), so results are identical bit for bit; only the texel loads become
//! gathers and the arithmetic runs eight lanes at a time, sixteen 16-bit channels per
//! instruction (`pmulhrsw` is `filter::lerp_fixed`).
//!
//! Coordinates come in as eight `s` and eight `t`; results leave in [`Fixed8`] (16-bit
//! channels, two vectors of four lanes in the order the unpack instructions give), blend
//! between levels there ([`blend_levels`]) and are stored as `Vec4`s ([`store_rgba`]), as
//! channel arrays ([`store_lanes`]) or as RGBA8 texels ([`store_rgba8`]).
//!
//! **Wrap modes as data, one hot case as a type.** The kernels are compiled for two kinds of
//! [`Wrap8`]: [`RepeatPow2`] (REPEAT on both axes of a power-of-two level, a mask: every tiled
//! texture, the benchmarks' case) and [`AnyWrap`] (every mode that has an eight-lane form,
//! its parameters read from the level, as pbrt treats wrap modes). Mesa's llvmpipe likewise
//! hand-specialises only its hot combination. The border modes (CLAMP_TO_BORDER, legacy
//! CLAMP), like sRGB and float texels, filter in f32 in the scalar kernels: their
//! eight-lane forms are [`super::float8`]'s.
//!
//! The kernels are `#[inline(always)]` functions without a `#[target_feature]` of their own:
//! they are only called from functions compiled for AVX2 and FMA ([`run`], the sampler's
//! `eight_avx2`), into which they are always inlined, so the intrinsics inline too and the
//! vectors stay in registers. (A `#[target_feature]` function cannot be `#[inline(always)]`,
//! and LLVM kept such kernels out of line in the rasteriser's lookups: their arguments and
//! results went through memory, with a `vzeroupper` around each call.) Each of them requires,
//! for its safety, a CPU with AVX2 and FMA; the gathers also require in-bounds indices, which
//! [`Level`] guarantees (see [`Wrap8`]). They hold no closures: a closure is a function of its
//! own, without the caller's target features, and the intrinsics in it would stay calls.

use std::arch::x86_64::*;

use glam::{Vec2, Vec4};

use super::filter::FIXED_SCALE;
use super::lanes::{Out, RunLevels, Texels8, LANES};
use super::{MagFilter, Wrap};
use crate::texture::image::Quad;
use crate::texture::Image;

const LIMIT: f64 = (1u64 << 30) as f64;

/// Eight RGBA results in fixed point (`filter::Filtered::Fixed`), 16 bits per channel:
/// element 0 holds lanes 0, 1 | 4, 5 and element 1 lanes 2, 3 | 6, 7 (the halves are the
/// 128-bit lanes), the layout the AVX2 unpack instructions produce from eight gathered texels.
pub(crate) type Fixed8 = [__m256i; 2];

/// Eight RGBA results as f32 in pairs: element `k` holds lane `k`'s (r, g, b, a) in its low
/// 128 bits and lane `k + 4`'s in its high 128 bits.
type Pairs = [__m256; 4];

/// `x * size` in f64 for eight lanes (two halves), NaN taken as 0, clamped to +-2^30
/// (as the scalar `texel_space`).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(super) unsafe fn texel_space(x: __m256, size: u32) -> (__m256d, __m256d) {
    #[inline(always)]
    unsafe fn f(x: __m256d, n: __m256d) -> __m256d {
        // SAFETY: register arithmetic only; the caller guarantees AVX2.
        unsafe {
            let u = _mm256_mul_pd(x, n);
            let nan = _mm256_cmp_pd::<_CMP_UNORD_Q>(u, u);
            let u = _mm256_blendv_pd(u, _mm256_setzero_pd(), nan);
            _mm256_max_pd(
                _mm256_min_pd(u, _mm256_set1_pd(LIMIT)),
                _mm256_set1_pd(-LIMIT),
            )
        }
    }
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        let n = _mm256_set1_pd(size as f64);
        (
            f(_mm256_cvtps_pd(_mm256_castps256_ps128(x)), n),
            f(_mm256_cvtps_pd(_mm256_extractf128_ps::<1>(x)), n),
        )
    }
}

/// floor of eight f64 (two halves) as i32, and the fraction `x - floor(x)` as f32.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(super) unsafe fn split(x: (__m256d, __m256d)) -> (__m256i, __m256) {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        let (f0, f1) = (_mm256_floor_pd(x.0), _mm256_floor_pd(x.1));
        let i = _mm256_set_m128i(_mm256_cvttpd_epi32(f1), _mm256_cvttpd_epi32(f0));
        let fr = _mm256_set_m128(
            _mm256_cvtpd_ps(_mm256_sub_pd(x.1, f1)),
            _mm256_cvtpd_ps(_mm256_sub_pd(x.0, f0)),
        );
        (i, fr)
    }
}

/// `floor(x * size - off)` as i32 and its fraction, for eight lanes: `off` is 0 for NEAREST
/// and 1/2 for LINEAR. The same values as the scalar `texel_space` and `linear_split`.
///
/// For a power-of-two `size`, `u = x * size` is exact in f32. When every lane has
/// `|u| < 2^21` (any sign), f32 arithmetic gives the f64 path's results exactly:
/// `n = floor(u)` is exact, `floor(u - off)` is `n - 1` where `u < n + off` and `n` elsewhere
/// (so `u - off`, which f32 may round onto an integer, is never formed),
/// `c = floor(u - off) + off` is exact, and the fraction `u - c` is rounded once, as the f64
/// path rounds it to f32. Otherwise (huge coordinates, NaN, other sizes) the lanes take the f64 path.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(super) unsafe fn texel_split(x: __m256, size: u32, off: f32) -> (__m256i, __m256) {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        let n = _mm256_set1_ps(size as f32);
        if size.is_power_of_two() {
            let u = _mm256_mul_ps(x, n);
            let abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0), u);
            let small = _mm256_cmp_ps::<_CMP_LT_OQ>(abs, _mm256_set1_ps((1u32 << 21) as f32));
            if _mm256_movemask_ps(small) == 0xff {
                return split_small(u, off);
            }
        } else if let Some(split) = texel_split_npot(x, n, off) {
            return split;
        }
        let u = texel_space(x, size);
        let o = _mm256_set1_pd(off as f64);
        split((_mm256_sub_pd(u.0, o), _mm256_sub_pd(u.1, o)))
    }
}

/// [`texel_split`] of texel-space coordinates `u` that are exact and below 2^21 in
/// magnitude in every lane (the power-of-two case's argument).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn split_small(u: __m256, off: f32) -> (__m256i, __m256) {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        let n = _mm256_floor_ps(u);
        if off == 0.0 {
            return (_mm256_cvttps_epi32(n), _mm256_sub_ps(u, n));
        }
        let c = _mm256_add_ps(n, _mm256_set1_ps(off));
        let below = _mm256_cmp_ps::<_CMP_LT_OQ>(u, c); // all ones (-1) where floor is n - 1
        let c = _mm256_sub_ps(c, _mm256_and_ps(below, _mm256_set1_ps(1.0)));
        let i = _mm256_add_epi32(_mm256_cvttps_epi32(n), _mm256_castps_si256(below));
        (i, _mm256_sub_ps(u, c))
    }
}

/// [`texel_split`] of the coordinates clamped to `[0, size]` first, as legacy CLAMP asks
/// (eq. 8.14's u'; the scalar `texel_coords` clamps `texel_space`'s f64 value).
///
/// For a power-of-two `size`, `x * size` is exact in f32 where finite, and clamping it gives
/// the f64 clamp's value in every lane: NaN becomes 0 (`max` returns its second operand,
/// 0, as `texel_space` takes NaN as 0), infinities and products past 2^30 become 0 or `size`
/// either way, and the clamped value is below 2^21, so [`split_small`] applies to every
/// lane. Other sizes clamp in f64.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(super) unsafe fn texel_split_clamped(x: __m256, size: u32, off: f32) -> (__m256i, __m256) {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        if size.is_power_of_two() {
            let n = _mm256_set1_ps(size as f32);
            let u = _mm256_min_ps(_mm256_max_ps(_mm256_mul_ps(x, n), _mm256_setzero_ps()), n);
            return split_small(u, off);
        }
        let u = texel_space(x, size);
        let (z, n, o) = (
            _mm256_setzero_pd(),
            _mm256_set1_pd(size as f64),
            _mm256_set1_pd(off as f64),
        );
        split((
            _mm256_sub_pd(_mm256_max_pd(_mm256_min_pd(u.0, n), z), o),
            _mm256_sub_pd(_mm256_max_pd(_mm256_min_pd(u.1, n), z), o),
        ))
    }
}

/// [`texel_split`] for a size that is not a power of two, in f32, where every lane has
/// `1 <= |u| < 2^21`; `None` (the f64 path) otherwise.
///
/// `u = x * size` (up to 24 + 15 significant bits) is not exact in f32, but it is exactly
/// `hi + lo` with `hi = fl(x * size)` and `lo = fma(x, size, -hi)`: the rounding error of a
/// product is representable when nothing underflows, which `|hi| >= 1` rules out. Then, with
/// `ulp(hi)` between 2^-23 and 2^-3:
/// - `floor(u)` is `floor(hi)`, less one where `hi` is an integer and `lo < 0`;
/// - `u < c` for a multiple `c` of 1/2 is `hi < c`, or `hi == c` and `lo < 0` (rounding is
///   monotonic and `c` is a float), so `floor(u - 1/2)` follows as in the power-of-two case;
/// - `hi - c` for that floor's `c = floor(u - off) + off` is exact (both are multiples of
///   `ulp(hi)`, and the difference is below 2 in magnitude, fewer than 24 bits of them), so
///   the fraction `(hi - c) + lo` is the exact `u - off - floor(u - off)` rounded once, as
///   the f64 path rounds it.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn texel_split_npot(x: __m256, n: __m256, off: f32) -> Option<(__m256i, __m256)> {
    // SAFETY: register arithmetic only; the caller guarantees AVX2 and FMA.
    unsafe {
        let hi = _mm256_mul_ps(x, n);
        let abs = _mm256_andnot_ps(_mm256_set1_ps(-0.0), hi);
        let ok = _mm256_and_ps(
            _mm256_cmp_ps::<_CMP_GE_OQ>(abs, _mm256_set1_ps(1.0)),
            _mm256_cmp_ps::<_CMP_LT_OQ>(abs, _mm256_set1_ps((1u32 << 21) as f32)),
        );
        if _mm256_movemask_ps(ok) != 0xff {
            return None;
        }
        let lo = _mm256_fmsub_ps(x, n, hi);
        let neg = _mm256_cmp_ps::<_CMP_LT_OQ>(lo, _mm256_setzero_ps());
        let one = _mm256_set1_ps(1.0);
        let f = _mm256_floor_ps(hi);
        if off == 0.0 {
            // u just below the integer hi: its floor is hi - 1.
            let down = _mm256_and_ps(_mm256_cmp_ps::<_CMP_EQ_OQ>(hi, f), neg);
            let f = _mm256_sub_ps(f, _mm256_and_ps(down, one));
            return Some((
                _mm256_cvttps_epi32(f),
                _mm256_add_ps(_mm256_sub_ps(hi, f), lo),
            ));
        }
        // (Where floor(u) is hi - 1, hi is an integer below c = hi + 1/2, so `below` holds
        // and gives floor(u - 1/2) = hi - 1 all the same: no correction of f needed.)
        let c = _mm256_add_ps(f, _mm256_set1_ps(off));
        let below = _mm256_or_ps(
            _mm256_cmp_ps::<_CMP_LT_OQ>(hi, c),
            _mm256_and_ps(_mm256_cmp_ps::<_CMP_EQ_OQ>(hi, c), neg),
        );
        let c = _mm256_sub_ps(c, _mm256_and_ps(below, one));
        let i = _mm256_add_epi32(_mm256_cvttps_epi32(f), _mm256_castps_si256(below));
        Some((i, _mm256_add_ps(_mm256_sub_ps(hi, c), lo)))
    }
}

/// `j * w` for eight row indices `j` in `[0, 2^15)` and a width `w < 2^15`: one `madd`
/// of 16-bit halves (the high halves are zero), cheaper than a 32-bit `mullo`.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(super) unsafe fn row_offset(j: __m256i, w: __m256i) -> __m256i {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe { _mm256_madd_epi16(j, w) }
}

/// How the kernels wrap texel indices (Table 8.28), eight lanes at a time.
///
/// The contract the gathers' safety rests on: for an axis `a = Self::axis(mode, size)`,
/// `Self::wrap(a, i)` is in `[0, size)` for every `i32` lane `i`, and it is the index
/// `super::wrap::wrap(mode, i, size)` gives.
pub(crate) trait Wrap8: Copy {
    /// What the kernel needs to know of one axis.
    type Axis: Copy;
    /// The axis of `mode` on a dimension of `size` texels, or `None` if this kind has no
    /// eight-lane form for it.
    fn axis(mode: Wrap, size: u32) -> Option<Self::Axis>;
    /// Wraps eight indices.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    unsafe fn wrap(a: Self::Axis, i: __m256i) -> __m256i;
}

/// GL_REPEAT on a power-of-two size: `i & (size - 1)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RepeatPow2;

impl Wrap8 for RepeatPow2 {
    /// The mask `size - 1`.
    type Axis = i32;
    #[inline(always)]
    fn axis(mode: Wrap, size: u32) -> Option<i32> {
        (mode == Wrap::Repeat && size.is_power_of_two()).then(|| size as i32 - 1)
    }
    #[inline(always)]
    unsafe fn wrap(mask: i32, i: __m256i) -> __m256i {
        // SAFETY: register arithmetic only; the caller guarantees AVX2.
        unsafe { _mm256_and_si256(i, _mm256_set1_epi32(mask)) }
    }
}

/// Every mode without a border, as data: REPEAT, MIRRORED_REPEAT, CLAMP_TO_EDGE and
/// MIRROR_CLAMP_TO_EDGE on any size (the border modes have their float kernels,
/// `super::float8`, which wrap as CLAMP_TO_EDGE and mark the border lanes).
#[derive(Clone, Copy, Debug)]
pub(crate) struct AnyWrap;

/// One axis of [`AnyWrap`]: `clamp(((mirror(i mod m - sub)) ^ flip) + add, 0, max)`, where
/// `mirror(a)` is `a ^ (sign(a) & mirror)`. Table 8.28's modes are its special cases:
///
/// | mode | m | sub | mirror | flip | add |
/// |---|---|---|---|---|---|
/// | REPEAT | size | 0 | 0 | 0 | 0 |
/// | MIRRORED_REPEAT | 2size | size | -1 | -1 | size |
/// | CLAMP_TO_EDGE | - | 0 | 0 | 0 | 0 |
/// | MIRROR_CLAMP_TO_EDGE | - | 0 | -1 | 0 | 0 |
///
/// (MIRRORED_REPEAT is `(size-1) - mirror((i mod 2size) - size)`, and `(size-1) - x` is
/// `!x + size`; `mirror(a) = a >= 0 ? a : -(1 + a)` is `a ^ (a >> 31)`.) `max` is `size - 1`.
/// `i mod m` is [`modulo8`] where `m` is not a power of two (`modulo` = m), else `i & mask`
/// (`modulo` = 0; `mask` = m - 1, or -1 for the clamping modes, which do not reduce).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct AxisWrap {
    modulo: i32,
    mask: i32,
    sub: i32,
    mirror: i32,
    flip: i32,
    add: i32,
    max: i32,
}

impl Wrap8 for AnyWrap {
    type Axis = AxisWrap;
    #[inline(always)]
    fn axis(mode: Wrap, size: u32) -> Option<AxisWrap> {
        // Sizes are below 2^15 (`Level::new`), so 2 * size fits.
        // A function, not a closure: it runs once per level per eight lookups, and
        // closures are left out of line.
        #[inline(always)]
        fn a(n: i32, m: i32, [sub, mirror, flip, add]: [i32; 4]) -> AxisWrap {
            let pow2 = m > 0 && m & (m - 1) == 0;
            AxisWrap {
                modulo: if pow2 || m < 0 { 0 } else { m },
                mask: if pow2 { m - 1 } else { -1 },
                sub,
                mirror,
                flip,
                add,
                max: n - 1,
            }
        }
        let n = size as i32;
        match mode {
            Wrap::Repeat => Some(a(n, n, [0, 0, 0, 0])),
            Wrap::MirroredRepeat => Some(a(n, 2 * n, [n, -1, -1, n])),
            Wrap::ClampToEdge => Some(a(n, -1, [0, 0, 0, 0])),
            Wrap::MirrorClampToEdge => Some(a(n, -1, [0, -1, 0, 0])),
            Wrap::ClampToBorder | Wrap::Clamp => None,
        }
    }
    #[inline(always)]
    unsafe fn wrap(a: AxisWrap, i: __m256i) -> __m256i {
        // SAFETY: register arithmetic only; the caller guarantees AVX2.
        unsafe {
            let r = if a.modulo != 0 {
                // Indices already in [0, m) in every lane (a block inside the image, the
                // usual case) are their own remainders.
                let m = _mm256_set1_epi32(a.modulo);
                let inside = _mm256_andnot_si256(
                    _mm256_cmpgt_epi32(_mm256_setzero_si256(), i),
                    _mm256_cmpgt_epi32(m, i),
                );
                if _mm256_movemask_epi8(inside) == -1 {
                    i
                } else {
                    modulo8(i, a.modulo)
                }
            } else {
                _mm256_and_si256(i, _mm256_set1_epi32(a.mask))
            };
            let x = _mm256_sub_epi32(r, _mm256_set1_epi32(a.sub));
            let sign = _mm256_srai_epi32::<31>(x);
            let x = _mm256_xor_si256(x, _mm256_and_si256(sign, _mm256_set1_epi32(a.mirror)));
            let x = _mm256_add_epi32(
                _mm256_xor_si256(x, _mm256_set1_epi32(a.flip)),
                _mm256_set1_epi32(a.add),
            );
            _mm256_min_epi32(
                _mm256_max_epi32(x, _mm256_setzero_si256()),
                _mm256_set1_epi32(a.max),
            )
        }
    }
}

/// `i mod m` (non-negative) of eight `i32` for any `m` in `[1, 2^16]`, in f32 where every
/// lane is below 2^21 in magnitude, else in f64 (exact: every `i32` and every product below
/// is an integer under 2^53): `q = floor(i / m)` from the
/// rounded reciprocal may be one off near a multiple of `m`, which leaves `i - q m` in
/// `[-m, 2m)`; one correction either way brings it into `[0, m)`.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn modulo8(i: __m256i, m: i32) -> __m256i {
    #[inline(always)]
    unsafe fn half(x: __m128i, m: __m256d, inv: __m256d) -> __m128i {
        // SAFETY: register arithmetic only; the caller guarantees AVX2.
        unsafe {
            let x = _mm256_cvtepi32_pd(x);
            let q = _mm256_floor_pd(_mm256_mul_pd(x, inv));
            let r = _mm256_sub_pd(x, _mm256_mul_pd(q, m));
            let z = _mm256_setzero_pd();
            let r = _mm256_add_pd(r, _mm256_and_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(r, z), m));
            let r = _mm256_sub_pd(r, _mm256_and_pd(_mm256_cmp_pd::<_CMP_GE_OQ>(r, m), m));
            _mm256_cvttpd_epi32(r)
        }
    }
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        // Indices below 2^21 in magnitude (every index the f32 texel splits give) in f32:
        // `i * fl(1/m)` is within `|i/m| 2^-23 < 1/(4m)` of `i/m`, closer than any other
        // multiple of 1/m to `i/m`, so its floor is `floor(i/m)` except where `i/m` is an
        // integer `k` and the product rounds below it (`q = k - 1`, `r = m`): one correction
        // downwards. `i`, `q m` and their difference are integers below 2^24, exact.
        let lim = _mm256_set1_epi32(1 << 21);
        let small = _mm256_and_si256(
            _mm256_cmpgt_epi32(lim, i),
            _mm256_cmpgt_epi32(i, _mm256_sub_epi32(_mm256_setzero_si256(), lim)),
        );
        if _mm256_movemask_epi8(small) == -1 {
            let (mv, inv) = (_mm256_set1_ps(m as f32), _mm256_set1_ps(1.0 / m as f32));
            let x = _mm256_cvtepi32_ps(i);
            let q = _mm256_floor_ps(_mm256_mul_ps(x, inv));
            let r = _mm256_fnmadd_ps(q, mv, x);
            let r = _mm256_sub_ps(r, _mm256_and_ps(_mm256_cmp_ps::<_CMP_GE_OQ>(r, mv), mv));
            return _mm256_cvttps_epi32(r);
        }
        let (mv, inv) = (_mm256_set1_pd(m as f64), _mm256_set1_pd(1.0 / m as f64));
        let lo = half(_mm256_castsi256_si128(i), mv, inv);
        let hi = half(_mm256_extracti128_si256::<1>(i), mv, inv);
        _mm256_set_m128i(hi, lo)
    }
}

/// Eight raw RGBA8 texels (one per 32-bit lane).
///
/// # Safety
/// The CPU must have AVX2 and FMA, and every lane of `idx` must be in `[0, texels.len())`.
#[inline(always)]
pub(super) unsafe fn gather(texels: &[[u8; 4]], idx: __m256i) -> __m256i {
    // SAFETY: each lane reads the 4 bytes of texel `idx[k]`, inside `texels` by the caller's
    // guarantee; AVX2 by the caller's guarantee.
    unsafe { _mm256_i32gather_epi32::<4>(texels.as_ptr() as *const i32, idx) }
}

/// The texels at `idx` and at `idx + 1` for eight lanes, as two [`gather`]s would return
/// them, read as one 8-byte load per lane: LINEAR's two texels of a row, when no lane's
/// second index wrapped ([`adjacent`]). Gathers are slow on the CPUs this runs on (an
/// eight-lane `vpgatherdd` costs about as much as eight 32-byte loads on Zen 3), and the
/// two texels of a row are next to each other in memory.
///
/// # Safety
/// The CPU must have AVX2 and FMA, and every lane of `idx` must be in `[0, texels.len() - 1)`.
#[inline(always)]
pub(super) unsafe fn gather_pairs(texels: &[[u8; 4]], idx: __m256i) -> (__m256i, __m256i) {
    // SAFETY: each load reads the 8 bytes of texels `k[l]` and `k[l] + 1`, both inside
    // `texels` by the caller's guarantee; AVX2 by the caller's guarantee.
    unsafe {
        // Unsigned (the indices are not negative): widened for the address without a
        // sign extension, where i32 indices each took a `movsxd`.
        let mut k = [0u32; LANES];
        _mm256_storeu_si256(k.as_mut_ptr() as *mut __m256i, idx);
        let p = texels.as_ptr();
        macro_rules! two {
            ($a:expr, $b:expr) => {
                _mm_castpd_si128(_mm_loadh_pd(
                    _mm_castsi128_pd(_mm_loadl_epi64(p.add(k[$a] as usize) as *const __m128i)),
                    p.add(k[$b] as usize) as *const f64,
                ))
            };
        }
        // x: lanes 0, 1 | 4, 5 and y: lanes 2, 3 | 6, 7, each lane's pair a 64-bit element.
        let x = _mm256_castsi256_ps(_mm256_set_m128i(two!(4, 5), two!(0, 1)));
        let y = _mm256_castsi256_ps(_mm256_set_m128i(two!(6, 7), two!(2, 3)));
        (
            _mm256_castps_si256(_mm256_shuffle_ps::<0x88>(x, y)),
            _mm256_castps_si256(_mm256_shuffle_ps::<0xdd>(x, y)),
        )
    }
}

/// Whether every lane's wrapped second index `i1` is its first `i0` plus one: the two
/// texels of each row are then adjacent in memory ([`gather_pairs`]).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(super) unsafe fn adjacent(i0: __m256i, i1: __m256i) -> bool {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe { same(_mm256_add_epi32(i0, _mm256_set1_epi32(1)), i1) }
}

/// Whether `a` and `b` are equal in every lane.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(super) unsafe fn same(a: __m256i, b: __m256i) -> bool {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe { _mm256_movemask_epi8(_mm256_cmpeq_epi32(a, b)) == -1 }
}

/// Eight raw RGBA8 texels in fixed point: each byte `v` as the 16-bit `v << 7`.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn fixed8(g: __m256i) -> Fixed8 {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        // Unpacking below zero bytes gives `v << 8`; one shift brings it to `v << 7`.
        let z = _mm256_setzero_si256();
        [
            _mm256_srli_epi16::<1>(_mm256_unpacklo_epi8(z, g)),
            _mm256_srli_epi16::<1>(_mm256_unpackhi_epi8(z, g)),
        ]
    }
}

/// Eight blend weights in `[0, 1)` as Q15 (`filter::weight_q15`: rounded to nearest even,
/// saturated at `2^15 - 1` by the pack), each on its lane's four channels.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn weights8(w: __m256) -> Fixed8 {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        let q = _mm256_cvtps_epi32(_mm256_mul_ps(w, _mm256_set1_ps(32768.0)));
        let p = _mm256_packs_epi32(q, q); // w0 w1 w2 w3 w0 w1 w2 w3 | w4 ... w7 w4 ... w7
        let d = _mm256_unpacklo_epi16(p, p); // w0 w0 w1 w1 w2 w2 w3 w3 | w4 w4 ... w7 w7
        [_mm256_unpacklo_epi32(d, d), _mm256_unpackhi_epi32(d, d)]
    }
}

/// `a + (b - a) * w` per channel: `filter::lerp_fixed`, which `pmulhrsw` computes exactly.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn lerp8(a: Fixed8, b: Fixed8, w: Fixed8) -> Fixed8 {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        [
            _mm256_add_epi16(
                a[0],
                _mm256_mulhrs_epi16(_mm256_sub_epi16(b[0], a[0]), w[0]),
            ),
            _mm256_add_epi16(
                a[1],
                _mm256_mulhrs_epi16(_mm256_sub_epi16(b[1], a[1]), w[1]),
            ),
        ]
    }
}

/// The colours of eight fixed-point results (`filter::Filtered::color`), as pairs.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn pairs(c: Fixed8) -> Pairs {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        let z = _mm256_setzero_si256();
        let k = _mm256_set1_ps(FIXED_SCALE);
        [
            _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_unpacklo_epi16(c[0], z)), k),
            _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_unpackhi_epi16(c[0], z)), k),
            _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_unpacklo_epi16(c[1], z)), k),
            _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_unpackhi_epi16(c[1], z)), k),
        ]
    }
}

/// An RGBA8 level that these kernels handle with the wrap modes of its sampler: the only way
/// to reach them, so their preconditions are checked once per level, not once per eight
/// lookups. It borrows the level's texels.
#[derive(Clone, Copy)]
pub(crate) struct Level<'a, W: Wrap8> {
    texels: &'a [[u8; 4]],
    w: u32,
    h: u32,
    s: W::Axis,
    t: W::Axis,
}

impl<'a, W: Wrap8> Level<'a, W> {
    /// `img` as the kernels read it with wrap modes `wrap` (s, t), or `None` if it is not
    /// RGBA8 or a mode has no eight-lane form of kind `W` at its size (the caller then takes
    /// the scalar path). Inlined: it runs once per eight lookups.
    #[inline(always)]
    pub(crate) fn new(img: &'a Image, wrap: (Wrap, Wrap)) -> Option<Self> {
        // Sides below 2^15 keep row offsets within `row_offset`'s 16-bit multiply.
        const SIDE: u32 = 1 << 15;
        let (w, h) = (img.width(), img.height());
        if !(w < SIDE && h < SIDE) {
            return None;
        }
        let texels = img.unorm8_texels()?;
        debug_assert_eq!(texels.len(), w as usize * h as usize);
        Some(Level {
            texels,
            w,
            h,
            s: W::axis(wrap.0, w)?,
            t: W::axis(wrap.1, h)?,
        })
    }

    /// Filters the level at eight `(s, t)` with `f`: the numbers `filter::nearest` and
    /// `filter::linear` give.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[inline(always)]
    pub(crate) unsafe fn filter8(&self, f: MagFilter, s: __m256, t: __m256) -> Fixed8 {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe {
            match f {
                MagFilter::Nearest => nearest8(self, s, t),
                MagFilter::Linear => linear8(self, s, t),
            }
        }
    }
}

/// NEAREST at eight `(s, t)`.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn nearest8<W: Wrap8>(l: &Level<'_, W>, s: __m256, t: __m256) -> Fixed8 {
    // SAFETY: AVX2 by the caller's guarantee. The wrapped indices are in [0, w) and [0, h)
    // (the `Wrap8` contract), so `j * w + i` is inside the level's `w * h` texels.
    unsafe {
        let (i, _) = texel_split(s, l.w, 0.0);
        let (j, _) = texel_split(t, l.h, 0.0);
        let row = row_offset(W::wrap(l.t, j), _mm256_set1_epi32(l.w as i32));
        fixed8(gather(l.texels, _mm256_add_epi32(row, W::wrap(l.s, i))))
    }
}

/// LINEAR at eight `(s, t)`.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn linear8<W: Wrap8>(l: &Level<'_, W>, s: __m256, t: __m256) -> Fixed8 {
    // SAFETY: AVX2 by the caller's guarantee.
    unsafe { linear8_split(l, texel_split(s, l.w, 0.5), texel_split(t, l.h, 0.5)) }
}

impl Level<'_, RepeatPow2> {
    /// LINEAR at eight texel-space points `(u, v)` (`s` and `t` times the level's width
    /// and height), each below 2^21 in magnitude: [`Level::filter8`]'s LINEAR from the
    /// coordinates it would form itself, for callers that have tested their size once for
    /// several levels (a smaller level's `u` is smaller).
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA, and every lane of `u` and `v` must be below 2^21 in
    /// magnitude (so not NaN).
    #[inline(always)]
    pub(crate) unsafe fn linear8_small(&self, u: __m256, v: __m256) -> Fixed8 {
        // SAFETY: AVX2 by the caller's guarantee; `split_small`'s precondition is the
        // caller's (a power-of-two size makes `x * size` exact, so these are the values
        // `texel_split` would split).
        unsafe { linear8_split(self, split_small(u, 0.5), split_small(v, 0.5)) }
    }
}

/// LINEAR from the split coordinates `(i0, a)` and `(j0, b)` ([`texel_split`] with 1/2).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn linear8_split<W: Wrap8>(
    l: &Level<'_, W>,
    (i0, a): (__m256i, __m256),
    (j0, b): (__m256i, __m256),
) -> Fixed8 {
    // SAFETY: AVX2 by the caller's guarantee. The wrapped indices are in [0, w) and [0, h)
    // (the `Wrap8` contract), so every `j * w + i` is inside the level's `w * h` texels.
    unsafe {
        let wv = _mm256_set1_epi32(l.w as i32);
        let one = _mm256_set1_epi32(1);
        let (ia, ib) = (W::wrap(l.s, i0), W::wrap(l.s, _mm256_add_epi32(i0, one)));
        let (ja, jb) = (
            row_offset(W::wrap(l.t, j0), wv),
            row_offset(W::wrap(l.t, _mm256_add_epi32(j0, one)), wv),
        );
        // With i1 = i0 + 1 in every lane, `j * w + i0` is at most `w * h - 2`.
        let ((t00, t10), (t01, t11)) = if adjacent(ia, ib) {
            (
                gather_pairs(l.texels, _mm256_add_epi32(ja, ia)),
                gather_pairs(l.texels, _mm256_add_epi32(jb, ia)),
            )
        } else {
            (
                (
                    gather(l.texels, _mm256_add_epi32(ja, ia)),
                    gather(l.texels, _mm256_add_epi32(ja, ib)),
                ),
                (
                    gather(l.texels, _mm256_add_epi32(jb, ia)),
                    gather(l.texels, _mm256_add_epi32(jb, ib)),
                ),
            )
        };
        bilinear8((t00, t10, t01, t11), a, b)
    }
}

/// LINEAR's blend (eq. 8.11) of the raw texels `t00`, `t10` (the row at `j0`, `i0` then
/// `i1`) and `t01`, `t11` (the row at `j1`) with weights `a` across and `b` down.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn bilinear8(
    (t00, t10, t01, t11): (__m256i, __m256i, __m256i, __m256i),
    a: __m256,
    b: __m256,
) -> Fixed8 {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        let wa = weights8(a);
        let top = lerp8(fixed8(t00), fixed8(t10), wa);
        let bottom = lerp8(fixed8(t01), fixed8(t11), wa);
        lerp8(top, bottom, weights8(b))
    }
}

/// An RGBA8 level with REPEAT on both axes of power-of-two sides, read through its
/// [`Quad`]s (`Image::repeat_quads`): LINEAR's four texels with one 16-byte load per lane,
/// the wraps of `i0 + 1` and `j0 + 1` made once when the quads were.
#[derive(Clone, Copy)]
pub(crate) struct QuadLevel<'a> {
    quads: &'a [Quad],
    w: u32,
    /// The masks `w - 1` and `h - 1` (REPEAT on a power of two).
    s: i32,
    t: i32,
}

impl<'a> QuadLevel<'a> {
    /// `img` read through its quads with wrap modes `wrap`, or `None` where the modes are
    /// not REPEAT on powers of two or the image has no quads.
    pub(crate) fn new(img: &'a Image, wrap: (Wrap, Wrap)) -> Option<Self> {
        let l = Level::<RepeatPow2>::new(img, wrap)?;
        Some(QuadLevel {
            quads: img.repeat_quads()?,
            w: l.w,
            s: l.s,
            t: l.t,
        })
    }

    /// [`Level::linear8_small`] of the same level: LINEAR at eight texel-space points
    /// `(u, v)` below 2^21 in magnitude, the same numbers.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA, and every lane of `u` and `v` must be below 2^21 in
    /// magnitude (so not NaN).
    #[inline(always)]
    pub(crate) unsafe fn linear8_small(&self, u: __m256, v: __m256) -> Fixed8 {
        // SAFETY: AVX2 by the caller's guarantee; `split_small`'s precondition is the
        // caller's. The masked indices are in [0, w) and [0, h), so `j * w + i` is inside
        // the level's `w * h` quads.
        unsafe {
            let (i0, a) = split_small(u, 0.5);
            let (j0, b) = split_small(v, 0.5);
            let (i, j) = (RepeatPow2::wrap(self.s, i0), RepeatPow2::wrap(self.t, j0));
            let k = _mm256_add_epi32(row_offset(j, _mm256_set1_epi32(self.w as i32)), i);
            bilinear8(gather_quads(self.quads, k), a, b)
        }
    }
}

/// The four texels of the quads at `idx` for eight lanes, as [`bilinear8`] takes them: one
/// aligned 16-byte load per lane, then a 4 x 4 transpose of 32-bit texels in each half.
///
/// # Safety
/// The CPU must have AVX2 and FMA, and every lane of `idx` must be in `[0, quads.len())`.
#[inline(always)]
unsafe fn gather_quads(quads: &[Quad], idx: __m256i) -> (__m256i, __m256i, __m256i, __m256i) {
    // SAFETY: each load reads the 16 aligned bytes of quad `idx[l]`, at byte offset
    // `16 * idx[l]` (below 2^24: the quads are at most 2^20), inside `quads` by the caller's
    // guarantee; AVX2 by the caller's guarantee.
    unsafe {
        // Byte offsets, scaled once in the vector (an address's scale stops at 8).
        let mut k = [0u32; LANES];
        _mm256_storeu_si256(k.as_mut_ptr() as *mut __m256i, _mm256_slli_epi32::<4>(idx));
        let p = quads.as_ptr() as *const u8;
        macro_rules! two {
            ($a:expr, $b:expr) => {
                _mm256_inserti128_si256::<1>(
                    _mm256_castsi128_si256(_mm_load_si128(p.add(k[$a] as usize) as *const __m128i)),
                    _mm_load_si128(p.add(k[$b] as usize) as *const __m128i),
                )
            };
        }
        // Lanes l and l + 4 side by side, each as t00 t10 t01 t11.
        let (a, b, c, d) = (two!(0, 4), two!(1, 5), two!(2, 6), two!(3, 7));
        let (ab0, cd0) = (_mm256_unpacklo_epi32(a, b), _mm256_unpacklo_epi32(c, d));
        let (ab1, cd1) = (_mm256_unpackhi_epi32(a, b), _mm256_unpackhi_epi32(c, d));
        (
            _mm256_unpacklo_epi64(ab0, cd0),
            _mm256_unpackhi_epi64(ab0, cd0),
            _mm256_unpacklo_epi64(ab1, cd1),
            _mm256_unpackhi_epi64(ab1, cd1),
        )
    }
}

/// `lo * (1 - f) + hi * f`: the blend of two levels (eq. 8.17), as `filter::Filtered::blend`,
/// with `f` given per lane as [`weights8`].
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn blend_levels(lo: Fixed8, hi: Fixed8, f: Fixed8) -> Fixed8 {
    // SAFETY: the caller guarantees AVX2 and FMA.
    unsafe { lerp8(lo, hi, f) }
}

/// Stores the colours of eight results as `Vec4`s.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn store_rgba(c: Fixed8, out: &mut [Vec4; LANES]) {
    // SAFETY: AVX2 by the caller's guarantee; the stores write lanes k and k + 4 of the
    // 8 x 16 bytes of `out`.
    unsafe {
        let c = pairs(c);
        let p = out.as_mut_ptr() as *mut f32;
        for k in 0..4 {
            _mm_storeu_ps(p.add(4 * k), _mm256_castps256_ps128(c[k]));
            _mm_storeu_ps(p.add(4 * (k + 4)), _mm256_extractf128_ps::<1>(c[k]));
        }
    }
}

/// Stores the colours of eight results channel by channel: a 4x4 transpose in each 128-bit
/// half, since pair `k` holds lanes `k` and `k + 4`.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn store_lanes(c: Fixed8, out: &mut Texels8) {
    // SAFETY: AVX2 by the caller's guarantee; each store writes one 32-byte channel array.
    unsafe {
        let c = pairs(c);
        let t0 = _mm256_castps_pd(_mm256_unpacklo_ps(c[0], c[1])); // r0 r1 g0 g1 | r4 r5 g4 g5
        let t1 = _mm256_castps_pd(_mm256_unpackhi_ps(c[0], c[1])); // b0 b1 a0 a1 | b4 b5 a4 a5
        let t2 = _mm256_castps_pd(_mm256_unpacklo_ps(c[2], c[3])); // r2 r3 g2 g3 | r6 r7 g6 g7
        let t3 = _mm256_castps_pd(_mm256_unpackhi_ps(c[2], c[3])); // b2 b3 a2 a3 | b6 b7 a6 a7
        let rows = [
            _mm256_unpacklo_pd(t0, t2),
            _mm256_unpackhi_pd(t0, t2),
            _mm256_unpacklo_pd(t1, t3),
            _mm256_unpackhi_pd(t1, t3),
        ];
        for (o, r) in out.iter_mut().zip(rows) {
            _mm256_storeu_ps(o.as_mut_ptr(), _mm256_castpd_ps(r));
        }
    }
}

/// Eight results as RGBA8 texels in lane order, in one vector: `(x + 64) >> 7`, the
/// fixed-point value rounded to the nearest step, which for every `x` in `[0, 32640]` is
/// exactly what [`crate::texture::image::to_unorm8x4`] makes of the colour `x * FIXED_SCALE`
/// (the scalar path's conversion; the tests check all of them).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn rgba8(c: Fixed8) -> __m256i {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        let half = _mm256_set1_epi16(64);
        let q0 = _mm256_srli_epi16::<7>(_mm256_add_epi16(c[0], half));
        let q1 = _mm256_srli_epi16::<7>(_mm256_add_epi16(c[1], half));
        _mm256_packus_epi16(q0, q1)
    }
}

/// Stores eight results as RGBA8 texels ([`rgba8`]).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn store_rgba8(c: Fixed8, out: &mut [[u8; 4]; LANES]) {
    // SAFETY: AVX2 by the caller's guarantee; one 32-byte store into the 32 bytes of `out`.
    unsafe { _mm256_storeu_si256(out.as_mut_ptr() as *mut __m256i, rgba8(c)) }
}

/// [`store_rgba8`] with the lanes in `lanes::PAIR_ORDER` (0, 1, 4, 5, 2, 3, 6, 7).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn store_rgba8_pairs(c: Fixed8, out: &mut [[u8; 4]; LANES]) {
    // SAFETY: AVX2 by the caller's guarantee; one 32-byte store into the 32 bytes of `out`.
    unsafe {
        // Lanes 0 1 2 3 | 4 5 6 7 are the 64-bit pairs 01 23 45 67; reorder them to 01 45 23 67.
        let p = _mm256_permute4x64_epi64::<0b11_01_10_00>(rgba8(c));
        _mm256_storeu_si256(out.as_mut_ptr() as *mut __m256i, p);
    }
}

/// The largest of eight lanes, none of them NaN (a NaN lane's answer depends on its place).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn max8(v: __m256) -> f32 {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        let m = _mm_max_ps(_mm256_castps256_ps128(v), _mm256_extractf128_ps::<1>(v));
        let m = _mm_max_ps(m, _mm_movehl_ps(m, m));
        _mm_cvtss_f32(_mm_max_ss(m, _mm_movehdup_ps(m)))
    }
}

/// Loads eight `s` and eight `t` from arrays.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn load_st(s: &[f32; LANES], t: &[f32; LANES]) -> (__m256, __m256) {
    // SAFETY: AVX2 by the caller's guarantee; two 32-byte loads of 32-byte arrays.
    unsafe { (_mm256_loadu_ps(s.as_ptr()), _mm256_loadu_ps(t.as_ptr())) }
}

/// Loads eight interleaved `(s, t)` pairs as one `s` and one `t` vector.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn load_pairs(st: &[Vec2; LANES]) -> (__m256, __m256) {
    #[inline(always)]
    unsafe fn order(v: __m256) -> __m256 {
        // SAFETY: register arithmetic only; the caller guarantees AVX2.
        unsafe { _mm256_castpd_ps(_mm256_permute4x64_pd::<0xd8>(_mm256_castps_pd(v))) }
    }
    // SAFETY: AVX2 by the caller's guarantee; two 32-byte loads of the 64 bytes of `st`.
    unsafe {
        let p = st.as_ptr() as *const f32;
        let (x, y) = (_mm256_loadu_ps(p), _mm256_loadu_ps(p.add(8)));
        // shuffle_ps works within 128-bit halves: s0 s1 s4 s5 | s2 s3 s6 s7; `order` restores it.
        (
            order(_mm256_shuffle_ps::<0x88>(x, y)),
            order(_mm256_shuffle_ps::<0xdd>(x, y)),
        )
    }
}

/// Samples every `(s, t)` of `st` from `levels` with wrap modes `wrap` into `out` (as long
/// as `st`), eight at a time; `false` (nothing written) if a level has no eight-lane form
/// of kind `W`.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn run<W: Wrap8>(
    levels: &RunLevels<'_>,
    wrap: (Wrap, Wrap),
    st: &[Vec2],
    out: Out<'_>,
) -> bool {
    let Some(lo) = Level::<W>::new(levels.lo, wrap) else {
        return false;
    };
    let hi = match levels.hi {
        None => None,
        Some((h, f)) => match Level::<W>::new(h, wrap) {
            Some(l) => Some((l, f)),
            None => return false,
        },
    };
    let hi = hi.as_ref().map(|(l, f)| (l, *f));
    let linear = levels.filter == MagFilter::Linear;
    // SAFETY: this function is compiled for AVX2 and FMA, and its caller guarantees them.
    unsafe {
        match out {
            Out::Rgba(o) => run_with(&lo, hi, linear, st, o),
            Out::Rgba8(o) => run_with(&lo, hi, linear, st, o),
        }
    }
    true
}

/// [`run`] for one output type: each combination of filter and level count is its own
/// loop, with no test of the filter or the level count inside.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn run_with<W: Wrap8, O: Store8>(
    lo: &Level<'_, W>,
    hi: Option<(&Level<'_, W>, f32)>,
    linear: bool,
    st: &[Vec2],
    out: &mut [O],
) {
    // SAFETY: the caller guarantees AVX2 and FMA.
    unsafe {
        match (linear, hi.is_some()) {
            (false, false) => run_loop::<W, false, false, O>(lo, hi, st, out),
            (false, true) => run_loop::<W, false, true, O>(lo, hi, st, out),
            (true, false) => run_loop::<W, true, false, O>(lo, hi, st, out),
            (true, true) => run_loop::<W, true, true, O>(lo, hi, st, out),
        }
    }
}

/// Where [`run_loop`] stores eight results.
trait Store8: Copy + Default {
    /// Stores eight results.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    unsafe fn store(c: Fixed8, out: &mut [Self; LANES]);
}

impl Store8 for Vec4 {
    #[inline(always)]
    unsafe fn store(c: Fixed8, out: &mut [Self; LANES]) {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe { store_rgba(c, out) }
    }
}

impl Store8 for [u8; 4] {
    #[inline(always)]
    unsafe fn store(c: Fixed8, out: &mut [Self; LANES]) {
        // SAFETY: the caller guarantees AVX2 and FMA.
        unsafe { store_rgba8(c, out) }
    }
}

/// The loop of [`run`] for one filter (`LINEAR` or NEAREST), one or two levels (`hi` is
/// `Some` exactly when `TWO`) and one output type.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
unsafe fn run_loop<W: Wrap8, const LINEAR: bool, const TWO: bool, O: Store8>(
    lo: &Level<'_, W>,
    hi: Option<(&Level<'_, W>, f32)>,
    st: &[Vec2],
    out: &mut [O],
) {
    let (st8s, rest) = st.as_chunks::<LANES>();
    let (o8s, _) = out.as_chunks_mut::<LANES>();
    // The tail is padded to eight lanes with its last coordinate and goes through the same
    // loop body (one kernel call site), into `tail_out`.
    let mut tail = [Vec2::ZERO; LANES];
    if let Some(last) = rest.last() {
        tail = [*last; LANES];
        tail[..rest.len()].copy_from_slice(rest);
    }
    let mut tail_out = [O::default(); LANES];
    let steps = st8s.len() + usize::from(!rest.is_empty());
    // The coordinates stream from memory once; asking for them 4 KiB ahead hides the
    // latency the hardware prefetcher leaves (measured: a fifth of the time otherwise).
    const AHEAD: usize = 64;
    // SAFETY: this function is compiled for AVX2 and FMA, and its caller guarantees them;
    // the prefetch is a hint that never faults.
    unsafe {
        let w = weights8(_mm256_set1_ps(hi.map_or(0.0, |h| h.1)));
        for k in 0..steps {
            if let Some(p) = st8s.get(k + AHEAD) {
                _mm_prefetch::<_MM_HINT_T0>(p.as_ptr() as *const i8);
            }
            let (st8, o8) = match (st8s.get(k), o8s.get_mut(k)) {
                (Some(st8), Some(o8)) => (st8, o8),
                _ => (&tail, &mut tail_out),
            };
            let (s, t) = load_pairs(st8);
            let c = if LINEAR {
                linear8(lo, s, t)
            } else {
                nearest8(lo, s, t)
            };
            let c = match hi {
                Some((h, _)) if TWO => {
                    let c1 = if LINEAR {
                        linear8(h, s, t)
                    } else {
                        nearest8(h, s, t)
                    };
                    blend_levels(c, c1, w)
                }
                _ => c,
            };
            O::store(c, o8);
        }
    }
    let done = st8s.len() * LANES;
    out[done..].copy_from_slice(&tail_out[..rest.len()]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::names::Named;
    use crate::sampler::filter::{lerp_fixed, weight_q15};
    use crate::texture::image::to_unorm8x4;

    /// Whether this CPU can run the kernels (the tests exercise them directly, whatever
    /// `TEXTURA_SIMD` says).
    fn avx2() -> bool {
        is_x86_feature_detected!("avx2") && is_x86_feature_detected!("fma")
    }

    /// Where lane `k`'s four channels sit in a [`Fixed8`]: (element, first 16-bit position).
    /// Element 0 holds lanes 0, 1 | 4, 5 and element 1 lanes 2, 3 | 6, 7.
    const LANE_AT: [(usize, usize); 8] = [
        (0, 0),
        (0, 4),
        (1, 0),
        (1, 4),
        (0, 8),
        (0, 12),
        (1, 8),
        (1, 12),
    ];

    /// The 32 channels of a [`Fixed8`] in lane order: lane `k`'s four channels at `4k..4k+4`.
    fn channels(c: Fixed8) -> [i16; 32] {
        let mut raw = [[0i16; 16]; 2];
        // SAFETY: two unaligned 32-byte stores into 32-byte arrays.
        unsafe {
            _mm256_storeu_si256(raw[0].as_mut_ptr() as *mut __m256i, c[0]);
            _mm256_storeu_si256(raw[1].as_mut_ptr() as *mut __m256i, c[1]);
        }
        std::array::from_fn(|k| {
            let (e, o) = LANE_AT[k / 4];
            raw[e][o + k % 4]
        })
    }

    #[test]
    fn vector_wraps_equal_table_8_28() {
        // Every mode, both kinds, sizes a power of two or not, indices around every edge and
        // at the extremes: the eight-lane wrap is the scalar `wrap` wherever a kind has a form,
        // and in range.
        if !avx2() {
            return;
        }
        let mut idx: Vec<i32> = (-70..70).collect();
        idx.extend([
            i32::MIN,
            i32::MIN + 1,
            i32::MAX,
            i32::MAX - 1,
            -(1 << 30),
            1 << 30,
        ]);
        // Around the f32 modulo's limit, 2^21, on both sides, and inside it: multiples of
        // sizes and their neighbours (where the rounded quotient can be one off either way).
        for c in [1 << 21, -(1 << 21)] {
            idx.extend((-8..8).map(|d| c + d));
        }
        let mut next = crate::sampler::xorshift(0x5eed_0123);
        for _ in 0..400 {
            let m = [3, 5, 7, 24, 243, 486, (1 << 15) - 1][next() as usize % 7];
            let i = (next() % (1 << 21)) as i32 / m * m;
            let i = if next() & 1 == 1 { -i } else { i };
            idx.extend([i - 1, i, i + 1]);
        }
        for &mode in Wrap::ALL {
            for size in [
                1u32,
                2,
                3,
                4,
                5,
                7,
                8,
                16,
                24,
                64,
                243,
                486,
                1 << 14,
                (1 << 15) - 1,
            ] {
                let check = |got: [i32; 8], chunk: &[i32]| {
                    for (k, &i) in chunk.iter().enumerate() {
                        let want = crate::sampler::wrap(mode, i, size as i32);
                        assert_eq!(got[k], want, "{mode:?} size {size} i {i}");
                    }
                };
                for chunk in idx.chunks(8) {
                    let lanes: [i32; 8] = std::array::from_fn(|k| chunk[k % chunk.len()]);
                    // SAFETY: AVX2 checked above; register arithmetic and one aligned store.
                    let run = |f: &dyn Fn(__m256i) -> __m256i| unsafe {
                        let mut out = [0i32; 8];
                        let v = _mm256_loadu_si256(lanes.as_ptr() as *const __m256i);
                        _mm256_storeu_si256(out.as_mut_ptr() as *mut __m256i, f(v));
                        out
                    };
                    if let Some(a) = AnyWrap::axis(mode, size) {
                        // SAFETY: AVX2 checked above.
                        check(run(&|v| unsafe { AnyWrap::wrap(a, v) }), chunk);
                    }
                    if let Some(m) = RepeatPow2::axis(mode, size) {
                        // SAFETY: AVX2 checked above.
                        check(run(&|v| unsafe { RepeatPow2::wrap(m, v) }), chunk);
                    }
                }
                // Which modes have a form: every mode but the border ones.
                let want = !matches!(mode, Wrap::ClampToBorder | Wrap::Clamp);
                assert_eq!(AnyWrap::axis(mode, size).is_some(), want, "{mode:?} {size}");
            }
        }
    }

    #[test]
    fn quads_hold_the_wrapped_neighbours_and_filter_as_the_texels() {
        // Every texel's quad is its REPEAT-wrapped 2 x 2 neighbourhood (Table 8.28 by the
        // scalar `wrap`), and LINEAR through the quads is LINEAR through the texels, bit for
        // bit, at random points inside and far outside the image, on thin and square sizes.
        if !avx2() {
            return;
        }
        use crate::texture::procedural::Procedural;
        use crate::texture::Encoding;
        let mut next = crate::sampler::xorshift(0x0a0d_5eed);
        let repeat = (Wrap::Repeat, Wrap::Repeat);
        for (w, h) in [(1, 1), (1, 8), (16, 1), (2, 2), (64, 32), (8, 128)] {
            let img = Procedural::Random { seed: w * 131 + h }
                .generate(w, h)
                .unwrap()
                .encoded(Encoding::Unorm8);
            let texels = img.unorm8_texels().unwrap();
            let quads = img
                .repeat_quads()
                .expect("a small power-of-two RGBA8 image");
            let at = |i: i32, j: i32| {
                let (i, j) = (
                    crate::sampler::wrap(Wrap::Repeat, i, w as i32),
                    crate::sampler::wrap(Wrap::Repeat, j, h as i32),
                );
                texels[(j * w as i32 + i) as usize]
            };
            for j in 0..h as i32 {
                for i in 0..w as i32 {
                    let q = quads[(j * w as i32 + i) as usize].0;
                    let want = [at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)];
                    assert_eq!(q, want, "{w}x{h} quad ({i}, {j})");
                }
            }
            let (by_quads, by_texels) = (
                QuadLevel::new(&img, repeat).unwrap(),
                Level::<RepeatPow2>::new(&img, repeat).unwrap(),
            );
            for round in 0..500 {
                // Texel-space points within three images of the origin, or (one round in
                // five) up to 2 million texels out, just inside the kernel's 2^21.
                let mut coord = |n: u32| {
                    let x = (next() >> 8) as f32 / (1u32 << 24) as f32;
                    let reach = if round % 5 == 0 { 2e6 } else { 3.0 * n as f32 };
                    (2.0 * x - 1.0) * reach
                };
                let u: [f32; 8] = std::array::from_fn(|_| coord(w));
                let v: [f32; 8] = std::array::from_fn(|_| coord(h));
                // SAFETY: AVX2 and FMA checked above; every lane is below 2^21.
                let (a, b) = unsafe {
                    let (u, v) = (_mm256_loadu_ps(u.as_ptr()), _mm256_loadu_ps(v.as_ptr()));
                    (
                        channels(by_quads.linear8_small(u, v)),
                        channels(by_texels.linear8_small(u, v)),
                    )
                };
                assert_eq!(a, b, "{w}x{h} at {u:?} {v:?}");
            }
        }
        // Not a power of two, or not REPEAT: no quads.
        let odd = Procedural::Random { seed: 1 }
            .generate(6, 4)
            .unwrap()
            .encoded(Encoding::Unorm8);
        assert!(odd.repeat_quads().is_none());
        let pow2 = Procedural::Random { seed: 1 }
            .generate(8, 4)
            .unwrap()
            .encoded(Encoding::Unorm8);
        assert!(QuadLevel::new(&pow2, (Wrap::Repeat, Wrap::ClampToEdge)).is_none());
    }

    #[test]
    fn vector_fixed_point_matches_the_scalar_definitions() {
        if !avx2() {
            return;
        }
        let mut next = crate::sampler::xorshift(0x9e37_79b9);
        for round in 0..2000 {
            let w: [f32; 8] = std::array::from_fn(|k| match (round, k) {
                (0, 0) => 0.0,
                (0, 1) => 1.0 - 1.0 / 131072.0,
                (0, 2) => 3.0 / 65536.0,
                _ => (next() % 1_000_000) as f32 / 1_000_000.0,
            });
            let val = |x: u32| (x % 32641) as i16;
            let a: [i16; 32] = std::array::from_fn(|_| val(next()));
            let b: [i16; 32] = std::array::from_fn(|_| val(next()));
            // SAFETY: the CPU has AVX2 and FMA (checked above).
            let (got_w, got) = unsafe {
                let wv = weights8(_mm256_loadu_ps(w.as_ptr()));
                let load = |x: &[i16; 32]| -> Fixed8 {
                    // Put lane k's channels where `channels` reads them back.
                    let mut raw = [[0i16; 16]; 2];
                    for k in 0..32 {
                        let (e, o) = LANE_AT[k / 4];
                        raw[e][o + k % 4] = x[k];
                    }
                    [
                        _mm256_loadu_si256(raw[0].as_ptr() as *const __m256i),
                        _mm256_loadu_si256(raw[1].as_ptr() as *const __m256i),
                    ]
                };
                (channels(wv), channels(lerp8(load(&a), load(&b), wv)))
            };
            for k in 0..32 {
                let wq = weight_q15(w[k / 4]);
                assert_eq!(got_w[k], wq, "weight of {}", w[k / 4]);
                assert_eq!(got[k], lerp_fixed(a[k], b[k], wq), "{} {} {wq}", a[k], b[k]);
            }
        }
    }

    #[test]
    fn f32_texel_split_equals_the_f64_split() {
        if !avx2() {
            return;
        }
        use crate::sampler::filter::{floor_i32, linear_split, texel_space};
        // Texel-space positions where f32 could go wrong: just below -1/2 (u - 1/2 rounds onto
        // -1), tiny negatives (frac close to 1), halves and their neighbours, the limits.
        let e = f32::EPSILON;
        let mut us = vec![
            -0.5 - e / 2.0,
            -0.5,
            -0.5 + e / 4.0,
            -1e-30,
            -1e-40,
            0.0,
            -0.0,
            1e-30,
            0.5 - e / 4.0,
            0.5,
            1.5 + 2.0 * e,
            -1.5 - 2.0 * e,
            -3.999_999_8,
            2_097_151.8,
            -2_097_151.8,
            2_097_152.0,
            -2_097_152.5,
            f32::NAN,
            f32::INFINITY,
        ];
        let mut next = crate::sampler::xorshift(0x1234_5678);
        us.extend((0..4000).map(|_| f32::from_bits(next()) % 3000.0));
        for size in [1u32, 2, 256, 1024, 24, 3, 85, 170, 243, 1000, (1 << 15) - 1] {
            let mut xs: Vec<f32> = us.iter().map(|u| u / size as f32).collect();
            // The floats nearest to and either side of integer and half-integer texel-space
            // positions: for a size that is not a power of two, `x * size` rounds onto the
            // integer or the half from below or above (the cases the f32 split corrects).
            for k in (-40..40).chain([-2_097_150, 1_000_003, 2_097_150]) {
                for h in [0.0, 0.5] {
                    let x = ((k as f64 + h) / size as f64) as f32;
                    xs.extend([x.next_down(), x, x.next_up()]);
                }
            }
            xs.extend((0..4000).map(|_| (next() % 1_000_000) as f32 / 1_000_000.0));
            // Around and past the edges that legacy CLAMP's clamp to [0, size] meets.
            let one = 1.0f32;
            xs.extend([one.next_down(), one, one.next_up(), 1.5, 2.0, -1.0, -0.0]);
            xs.extend([
                f32::MAX,
                f32::MIN,
                f32::NEG_INFINITY,
                -f32::NAN,
                1e-45,
                -1e-45,
            ]);
            let mut fast = 0;
            // A split's floors and fractions.
            type Split = ([i32; 8], [f32; 8]);
            for chunk in xs.chunks(8) {
                let x: [f32; 8] = std::array::from_fn(|k| chunk[k % chunk.len()]);
                let clamped: (Split, Split);
                // SAFETY: the CPU has AVX2 and FMA (checked above).
                let (got, near) = unsafe {
                    let xv = _mm256_loadu_ps(x.as_ptr());
                    let n = _mm256_set1_ps(size as f32);
                    fast += usize::from(
                        !size.is_power_of_two() && texel_split_npot(xv, n, 0.5).is_some(),
                    );
                    let (i, f) = texel_split(xv, size, 0.5);
                    let (j, _) = texel_split(xv, size, 0.0);
                    let (ci, cf) = texel_split_clamped(xv, size, 0.5);
                    let (cj, cg) = texel_split_clamped(xv, size, 0.0);
                    let (mut a, mut b, mut c) = ([0i32; 8], [0f32; 8], [0i32; 8]);
                    _mm256_storeu_si256(a.as_mut_ptr() as *mut __m256i, i);
                    _mm256_storeu_ps(b.as_mut_ptr(), f);
                    _mm256_storeu_si256(c.as_mut_ptr() as *mut __m256i, j);
                    let (mut d, mut e, mut g, mut h) = ([0i32; 8], [0f32; 8], [0i32; 8], [0f32; 8]);
                    _mm256_storeu_si256(d.as_mut_ptr() as *mut __m256i, ci);
                    _mm256_storeu_ps(e.as_mut_ptr(), cf);
                    _mm256_storeu_si256(g.as_mut_ptr() as *mut __m256i, cj);
                    _mm256_storeu_ps(h.as_mut_ptr(), cg);
                    clamped = ((d, e), (g, h));
                    ((a, b), c)
                };
                for k in 0..8 {
                    let u = texel_space(x[k], size);
                    let (i0, a) = linear_split(u);
                    assert_eq!(
                        (got.0[k], got.1[k].to_bits()),
                        (i0, a.to_bits()),
                        "x = {}",
                        x[k]
                    );
                    assert_eq!(near[k], floor_i32(u), "x = {}", x[k]);
                    // Legacy CLAMP: texel_coords' clamp of u, then the same splits.
                    let u = u.clamp(0.0, size as f64);
                    let (i0, a) = linear_split(u);
                    let ((ci, cf), (cj, cg)) = clamped;
                    let near = (floor_i32(u), (u - u.floor()) as f32);
                    assert_eq!(
                        (ci[k], cf[k].to_bits()),
                        (i0, a.to_bits()),
                        "clamped x = {}",
                        x[k]
                    );
                    assert_eq!(
                        (cj[k], cg[k].to_bits()),
                        (near.0, near.1.to_bits()),
                        "x = {}",
                        x[k]
                    );
                }
            }
            // Many blocks of a size that is not a power of two take the f32 split (the
            // random bit patterns above are mostly tiny, |u| < 1, which it leaves).
            if !size.is_power_of_two() && size > 3 {
                assert!(fast * 4 > xs.len() / 8, "size {size}: {fast} fast blocks");
            }
        }
    }

    #[test]
    fn rgba8_stores_equal_the_unorm_conversion_of_every_fixed_value() {
        if !avx2() {
            return;
        }
        for x0 in (0..=32640i16).step_by(8) {
            let xs: [i16; 8] = std::array::from_fn(|k| (x0 + k as i16).min(32640));
            let (mut out, mut pairs) = ([[0u8; 4]; 8], [[0u8; 4]; 8]);
            // SAFETY: the CPU has AVX2 and FMA (checked above); lane k holds xs[k] on all
            // four channels.
            unsafe {
                let v = |k: [usize; 4]| {
                    let r: [i16; 16] = std::array::from_fn(|i| xs[k[i / 4]]);
                    _mm256_loadu_si256(r.as_ptr() as *const __m256i)
                };
                store_rgba8([v([0, 1, 4, 5]), v([2, 3, 6, 7])], &mut out);
                store_rgba8_pairs([v([0, 1, 4, 5]), v([2, 3, 6, 7])], &mut pairs);
            }
            for k in 0..8 {
                let want = to_unorm8x4(Vec4::splat(xs[k] as f32 * FIXED_SCALE));
                assert_eq!(out[k], want, "x = {}", xs[k]);
                assert_eq!(pairs[crate::sampler::PAIR_ORDER[k]], want, "x = {}", xs[k]);
            }
        }
    }
}
