//! AVX2 kernels for eight lookups in one level of an RGBA8 texture (x86-64 only).
//!
//! They compute exactly what [`super::filter`]'s scalar kernels compute, operation for
//! operation (f64 texel coordinates, floor, the same wrap, decode by `v * (1/255)`, and the
//! bilinear blend as sub, mul, add without fusing), so results are identical bit for bit;
//! only the texel loads become gathers and the arithmetic runs eight lanes at a time.
//! Modes without an eight-lane form (the border modes, non-power-of-two REPEAT and
//! MIRRORED_REPEAT) and other encodings report `false` and take the scalar path.

#![allow(unsafe_op_in_unsafe_fn)]

use std::arch::x86_64::*;

use glam::Vec4;

use super::wrap::{SimdWrap, WrapMode};
use super::MagFilter;
use crate::texture::Image;

const LIMIT: f64 = (1u64 << 30) as f64;

/// `s * size` in f64 for eight lanes, NaN taken as 0, clamped to +-2^30 (as `texel_space`).
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn texel_space(s: &[f32; 8], size: u32) -> (__m256d, __m256d) {
    let v = _mm256_loadu_ps(s.as_ptr());
    let n = _mm256_set1_pd(size as f64);
    let f = |x: __m256d| {
        let u = _mm256_mul_pd(x, n);
        let nan = _mm256_cmp_pd::<_CMP_UNORD_Q>(u, u);
        let u = _mm256_blendv_pd(u, _mm256_setzero_pd(), nan);
        _mm256_max_pd(
            _mm256_min_pd(u, _mm256_set1_pd(LIMIT)),
            _mm256_set1_pd(-LIMIT),
        )
    };
    (
        f(_mm256_cvtps_pd(_mm256_castps256_ps128(v))),
        f(_mm256_cvtps_pd(_mm256_extractf128_ps::<1>(v))),
    )
}

/// floor of eight f64 (two halves) as i32, and optionally the fraction `x - floor(x)` as f32.
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn split(x: (__m256d, __m256d)) -> (__m256i, __m256) {
    let (f0, f1) = (_mm256_floor_pd(x.0), _mm256_floor_pd(x.1));
    let i = _mm256_set_m128i(_mm256_cvttpd_epi32(f1), _mm256_cvttpd_epi32(f0));
    let fr = _mm256_set_m128(
        _mm256_cvtpd_ps(_mm256_sub_pd(x.1, f1)),
        _mm256_cvtpd_ps(_mm256_sub_pd(x.0, f0)),
    );
    (i, fr)
}

/// The wrap of `W` on eight indices (`size` a power of two where the mode needs it).
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn wrap8<W: WrapMode>(i: __m256i, size: i32) -> __m256i {
    let mirror = |a: __m256i| _mm256_xor_si256(a, _mm256_srai_epi32::<31>(a)); // a >= 0 ? a : -(1 + a)
    match W::SIMD {
        SimdWrap::RepeatPow2 => _mm256_and_si256(i, _mm256_set1_epi32(size - 1)),
        SimdWrap::ClampToEdge => _mm256_min_epi32(
            _mm256_max_epi32(i, _mm256_setzero_si256()),
            _mm256_set1_epi32(size - 1),
        ),
        SimdWrap::MirroredRepeatPow2 => {
            let m = _mm256_and_si256(i, _mm256_set1_epi32(2 * size - 1));
            _mm256_sub_epi32(
                _mm256_set1_epi32(size - 1),
                mirror(_mm256_sub_epi32(m, _mm256_set1_epi32(size))),
            )
        }
        SimdWrap::MirrorClampToEdge => _mm256_min_epi32(mirror(i), _mm256_set1_epi32(size - 1)),
        SimdWrap::None => i,
    }
}

/// Whether this kernel handles `W` on a dimension of `size` texels.
fn supported<W: WrapMode>(size: u32) -> bool {
    match W::SIMD {
        SimdWrap::None => false,
        SimdWrap::RepeatPow2 | SimdWrap::MirroredRepeatPow2 => size.is_power_of_two(),
        SimdWrap::ClampToEdge | SimdWrap::MirrorClampToEdge => true,
    }
}

/// Eight texels gathered and decoded to four channel vectors.
#[inline]
#[target_feature(enable = "avx2,fma")]
unsafe fn gather(base: *const i32, idx: __m256i) -> [__m256; 4] {
    let g = _mm256_i32gather_epi32::<4>(base, idx);
    let m = _mm256_set1_epi32(0xff);
    let k = _mm256_set1_ps(1.0 / 255.0);
    let ch = |v: __m256i| _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(v, m)), k);
    [
        ch(g),
        ch(_mm256_srli_epi32::<8>(g)),
        ch(_mm256_srli_epi32::<16>(g)),
        ch(_mm256_srli_epi32::<24>(g)),
    ]
}

/// Filters one RGBA8 level for eight lanes into `out`; `false` if this kernel does not apply.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn level8<S: WrapMode, T: WrapMode>(
    img: &Image,
    f: MagFilter,
    s: &[f32; 8],
    t: &[f32; 8],
    out: &mut [Vec4; 8],
) -> bool {
    let Some(texels) = img.unorm8_texels() else {
        return false;
    };
    let (w, h) = (img.width(), img.height());
    if !(supported::<S>(w) && supported::<T>(h)) {
        return false;
    }
    let base = texels.as_ptr() as *const i32;
    let (wi, hi) = (w as i32, h as i32);
    let wv = _mm256_set1_epi32(wi);
    let (u, v) = (texel_space(s, w), texel_space(t, h));
    let chans: [__m256; 4] = match f {
        MagFilter::Nearest => {
            let (i, _) = split(u);
            let (j, _) = split(v);
            let idx =
                _mm256_add_epi32(_mm256_mullo_epi32(wrap8::<T>(j, hi), wv), wrap8::<S>(i, wi));
            gather(base, idx)
        }
        MagFilter::Linear => {
            let half = _mm256_set1_pd(0.5);
            let (i0, a) = split((_mm256_sub_pd(u.0, half), _mm256_sub_pd(u.1, half)));
            let (j0, b) = split((_mm256_sub_pd(v.0, half), _mm256_sub_pd(v.1, half)));
            let one = _mm256_set1_epi32(1);
            let (ia, ib) = (
                wrap8::<S>(i0, wi),
                wrap8::<S>(_mm256_add_epi32(i0, one), wi),
            );
            let (ja, jb) = (
                _mm256_mullo_epi32(wrap8::<T>(j0, hi), wv),
                _mm256_mullo_epi32(wrap8::<T>(_mm256_add_epi32(j0, one), hi), wv),
            );
            let t00 = gather(base, _mm256_add_epi32(ja, ia));
            let t10 = gather(base, _mm256_add_epi32(ja, ib));
            let t01 = gather(base, _mm256_add_epi32(jb, ia));
            let t11 = gather(base, _mm256_add_epi32(jb, ib));
            let lerp = |p: __m256, q: __m256, w: __m256| {
                _mm256_add_ps(p, _mm256_mul_ps(_mm256_sub_ps(q, p), w))
            };
            std::array::from_fn(|c| {
                let top = lerp(t00[c], t10[c], a);
                let bottom = lerp(t01[c], t11[c], a);
                lerp(top, bottom, b)
            })
        }
    };
    let mut lanes = [[0f32; 8]; 4];
    for c in 0..4 {
        _mm256_storeu_ps(lanes[c].as_mut_ptr(), chans[c]);
    }
    for k in 0..8 {
        out[k] = Vec4::new(lanes[0][k], lanes[1][k], lanes[2][k], lanes[3][k]);
    }
    true
}
