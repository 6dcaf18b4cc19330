//! AVX2 kernels for the levels the fixed-point kernels ([`super::simd`]) do not take: sRGB
//! and float texels with any wrap mode, and RGBA8 texels with a border mode
//! (CLAMP_TO_BORDER, legacy CLAMP). x86-64 only.
//!
//! The scalar kernels filter such levels in f32 ([`super::filter`]'s `fetch` and the float
//! branch of `linear`, `Filtered::blend` of two float results); these compute the same
//! numbers eight lanes at a time, channel by channel ([`Float8`]):
//!
//! 1. Texel coordinates and their floor as the fixed-point kernels form them
//!    (`simd::texel_split`), with the legacy CLAMP's clamp of the coordinate to `[0, size]`
//!    (eq. 8.14's u') in f64 where an axis asks for it.
//! 2. Indices wrapped as Table 8.28 says. A border mode reads its edge texel (CLAMP_TO_EDGE's
//!    index) and marks the lanes whose index was outside `[0, size)`: those take the border
//!    colour, as `fetch` returns it for an index of `-1` or `size`.
//! 3. Texels decoded as [`crate::texture::Image::texel`] decodes them: `v * (1/255)` for
//!    unorm bytes, the same sRGB table (gathered) for sRGB colour, f32 as stored.
//! 4. The bilinear blend as `t00 + (t10 - t00) * alpha`, then the rows with `beta`, separate
//!    multiplies and adds as the scalar `Vec4` arithmetic rounds them (no fused multiply-add).
//!
//! Like [`super::simd`]'s kernels, these are `#[inline(always)]`, hold no closures and are
//! only called from functions compiled for AVX2 and FMA (the sampler's `eight_avx2`).

use std::arch::x86_64::*;

use glam::Vec4;

use super::lanes::{Texels8, LANES};
use super::simd::{self, AnyWrap, AxisWrap, Wrap8};
use super::{MagFilter, Wrap};
use crate::texture::image::Stored;
use crate::texture::Image;

/// Eight RGBA results in f32, channel by channel: element `c` holds channel `c` of lanes 0..8.
pub(crate) type Float8 = [__m256; 4];

/// One axis of a [`Level`]: how its indices wrap, whether it has a border, whether its
/// coordinate is clamped first (legacy CLAMP).
#[derive(Clone, Copy, Debug)]
struct Axis {
    /// The wrap of the index read: the mode's own, or CLAMP_TO_EDGE's for a border mode.
    wrap: AxisWrap,
    /// CLAMP_TO_BORDER or CLAMP: indices outside `[0, size)` read the border colour.
    border: bool,
    /// Legacy CLAMP: `u' = clamp(u, 0, size)` before texel selection.
    clamp_coord: bool,
    size: u32,
}

impl Axis {
    #[inline(always)]
    fn new(mode: Wrap, size: u32) -> Option<Axis> {
        let border = matches!(mode, Wrap::ClampToBorder | Wrap::Clamp);
        let read = if border { Wrap::ClampToEdge } else { mode };
        Some(Axis {
            wrap: AnyWrap::axis(read, size)?,
            border,
            clamp_coord: mode == Wrap::Clamp,
            size,
        })
    }

    /// `floor(u - off)` and its fraction for eight coordinates, `u` the texel-space
    /// coordinate (clamped to `[0, size]` for legacy CLAMP), as the scalar `texel_coords`
    /// and `linear_split` give them.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[inline(always)]
    unsafe fn split(&self, x: __m256, off: f32) -> (__m256i, __m256) {
        // SAFETY: register arithmetic only; the caller guarantees AVX2.
        unsafe {
            if self.clamp_coord {
                simd::texel_split_clamped(x, self.size, off)
            } else {
                simd::texel_split(x, self.size, off)
            }
        }
    }

    /// The wrapped index to read, in `[0, size)`, and the lanes that read the border
    /// instead (all ones there).
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[inline(always)]
    unsafe fn wrap(&self, i: __m256i) -> (__m256i, __m256i) {
        // SAFETY: register arithmetic only; the caller guarantees AVX2.
        unsafe {
            let read = AnyWrap::wrap(self.wrap, i);
            if !self.border {
                return (read, _mm256_setzero_si256());
            }
            (read, outside(i, self.size as i32 - 1))
        }
    }
}

/// A level these kernels filter: sRGB or float texels, or RGBA8 texels with a border mode
/// on either axis. The only way to reach the kernels, so their preconditions (sizes, index
/// ranges) are checked once per level.
#[derive(Clone)]
pub(crate) struct Level<'a> {
    texels: Stored<'a>,
    w: u32,
    s: Axis,
    t: Axis,
    border: Vec4,
    /// For [`Level::cube_linear8`]: the width of the border round a face (1 for a
    /// [`Level::bordered`] one, else 0), so the face is `w - 2 * cube_border` texels wide and
    /// its texel `(0, 0)` is at `(cube_border, cube_border)`.
    cube_border: u32,
}

impl<'a> Level<'a> {
    /// `img` as these kernels read it with wrap modes `wrap` (s, t) and border colour
    /// `border`, or `None` where the fixed-point kernels or the scalar ones filter it: an
    /// RGBA8 level without a border mode (the scalar path filters it in fixed point, so it is
    /// [`super::simd::Level`]'s), or a level [`Level::with`] refuses.
    #[inline(always)]
    pub(crate) fn new(img: &'a Image, wrap: (Wrap, Wrap), border: Vec4) -> Option<Self> {
        let l = Level::with(img, wrap, border)?;
        match l.texels {
            Stored::Unorm8(_) if !(l.s.border || l.t.border) => None,
            _ => Some(l),
        }
    }

    /// Face level `img` of a seamless cube map as `filter::cube_linear` reads it inside the
    /// face: every encoding in f32 (the seamless filter blends in f32 whatever the texels),
    /// indices as they are (CLAMP_TO_EDGE only keeps the gathers in range).
    #[inline(always)]
    pub(crate) fn seamless(img: &'a Image) -> Option<Self> {
        Level::with(img, (Wrap::ClampToEdge, Wrap::ClampToEdge), Vec4::ZERO)
    }

    /// A bordered face (`filter::bordered_levels`: the face's `n x n` texels inside a ring of
    /// what the seamless filter reads past its edges) as [`Level::cube_linear8`] reads it:
    /// coordinates on the face, indices one further in, so that no lane crosses an edge.
    #[inline(always)]
    pub(crate) fn bordered(img: &'a Image) -> Option<Self> {
        let mut l = Level::seamless(img)?;
        if !(img.width() > 2 && img.height() == img.width()) {
            return None;
        }
        l.cube_border = 1;
        Some(l)
    }

    /// The level with these wraps and border, or `None` for a side of 2^15 texels or more
    /// (row offsets are 16-bit multiplies) or float texels too many to index by channel in
    /// an i32.
    #[inline(always)]
    fn with(img: &'a Image, wrap: (Wrap, Wrap), border: Vec4) -> Option<Self> {
        const SIDE: u32 = 1 << 15;
        let (w, h) = (img.width(), img.height());
        if !(w < SIDE && h < SIDE) {
            return None;
        }
        let texels = img.stored();
        let len = match texels {
            Stored::Unorm8(t) | Stored::Srgb8(t, _) => t.len(),
            // Float texels are gathered by channel index, 4 per texel: it must fit an i32.
            Stored::F32(_) if w as u64 * h as u64 * 4 > i32::MAX as u64 => return None,
            Stored::F32(t) => t.len(),
        };
        debug_assert_eq!(len, w as usize * h as usize);
        Some(Level {
            texels,
            w,
            s: Axis::new(wrap.0, w)?,
            t: Axis::new(wrap.1, h)?,
            border,
            cube_border: 0,
        })
    }

    /// LINEAR on a cube face ([`Level::seamless`] or [`Level::bordered`]) at eight `(s, t)`,
    /// and the lanes (bit `k` for lane `k`) whose 2x2 texels are not all inside the level
    /// as stored: those lanes' results are not `filter::cube_linear`'s (it reads the
    /// neighbouring faces there), the others are. In a bordered face that is no lane for
    /// `(s, t)` in `[0, 1]`, which the face selection gives.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[inline(always)]
    pub(crate) unsafe fn cube_linear8(&self, s: __m256, t: __m256) -> (Float8, u8) {
        // SAFETY: register arithmetic and `linear`; the caller guarantees AVX2 and FMA.
        unsafe {
            let n = self.w - 2 * self.cube_border;
            let o = _mm256_set1_epi32(self.cube_border as i32);
            let (i0, a) = simd::texel_split(s, n, 0.5);
            let (j0, b) = simd::texel_split(t, n, 0.5);
            let (i0, j0) = (_mm256_add_epi32(i0, o), _mm256_add_epi32(j0, o));
            // i0 and i0 + 1 inside [0, size) as stored: i0 in [0, size - 2].
            let edge = _mm256_or_si256(
                outside(i0, self.s.size as i32 - 2),
                outside(j0, self.t.size as i32 - 2),
            );
            let bits = _mm256_movemask_ps(_mm256_castsi256_ps(edge)) as u8;
            (self.linear((i0, a), (j0, b)), bits)
        }
    }

    /// The texels at eight wrapped `(i, j)`, decoded, the border colour where an index is
    /// outside a border mode's range.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[inline(always)]
    unsafe fn fetch(&self, i: __m256i, j: __m256i) -> Float8 {
        // SAFETY: AVX2 by the caller's guarantee; the wrapped indices are in [0, w) and
        // [0, h) (the `Wrap8` contract), so `j * w + i` is a texel of the level.
        unsafe {
            let (i, ib) = self.s.wrap(i);
            let (j, jb) = self.t.wrap(j);
            let out = _mm256_or_si256(ib, jb);
            match self.border_lanes([out; 4]) {
                Border::All => self.border8(),
                reads => {
                    let row = simd::row_offset(j, _mm256_set1_epi32(self.w as i32));
                    let c = self.texels(_mm256_add_epi32(row, i));
                    if reads == Border::Some {
                        self.with_border(c, out)
                    } else {
                        c
                    }
                }
            }
        }
    }

    /// Which of the texels marked by `outs` (all ones where a lane's texel is the border
    /// colour) are the border colour: none (a level without a border mode, or a block inside
    /// the image), all, or some.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[inline(always)]
    unsafe fn border_lanes(&self, outs: [__m256i; 4]) -> Border {
        // SAFETY: register arithmetic only; the caller guarantees AVX2.
        unsafe {
            if !(self.s.border || self.t.border) {
                return Border::None;
            }
            let any = _mm256_or_si256(
                _mm256_or_si256(outs[0], outs[1]),
                _mm256_or_si256(outs[2], outs[3]),
            );
            let all = _mm256_and_si256(
                _mm256_and_si256(outs[0], outs[1]),
                _mm256_and_si256(outs[2], outs[3]),
            );
            if _mm256_testz_si256(any, any) != 0 {
                Border::None
            } else if _mm256_movemask_epi8(all) == -1 {
                Border::All
            } else {
                Border::Some
            }
        }
    }

    /// The border colour in every lane.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[inline(always)]
    unsafe fn border8(&self) -> Float8 {
        // SAFETY: register arithmetic only; the caller guarantees AVX2.
        unsafe {
            let [r, g, b, a] = self.border.to_array();
            [
                _mm256_set1_ps(r),
                _mm256_set1_ps(g),
                _mm256_set1_ps(b),
                _mm256_set1_ps(a),
            ]
        }
    }

    /// The border colour in the lanes `out` (all ones there), where a border mode reads it.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[inline(always)]
    unsafe fn with_border(&self, mut c: Float8, out: __m256i) -> Float8 {
        // SAFETY: register arithmetic only; the caller guarantees AVX2.
        unsafe {
            if self.s.border || self.t.border {
                let out = _mm256_castsi256_ps(out);
                for (ch, bc) in c.iter_mut().zip(self.border.to_array()) {
                    *ch = _mm256_blendv_ps(*ch, _mm256_set1_ps(bc), out);
                }
            }
            c
        }
    }

    /// The texels at eight indices into the level, decoded as
    /// [`crate::texture::Image::texel`] decodes them.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA, and every lane of `idx` must be in `[0, w * h)`.
    #[inline(always)]
    unsafe fn texels(&self, idx: __m256i) -> Float8 {
        // SAFETY: AVX2 by the caller's guarantee; the indices are texels of the level (its
        // guarantee), and 4 times one fits an i32 for float texels (`with` checked it).
        unsafe {
            match self.texels {
                Stored::Unorm8(t) => decode_unorm8(simd::gather(t, idx)),
                Stored::Srgb8(t, lut) => decode_srgb8(simd::gather(t, idx), lut),
                Stored::F32(t) => {
                    let p = t.as_ptr() as *const f32;
                    let k = _mm256_slli_epi32::<2>(idx);
                    [
                        _mm256_i32gather_ps::<4>(p, k),
                        _mm256_i32gather_ps::<4>(p.add(1), k),
                        _mm256_i32gather_ps::<4>(p.add(2), k),
                        _mm256_i32gather_ps::<4>(p.add(3), k),
                    ]
                }
            }
        }
    }

    /// The texels at `row + ia` and `row + ib`, decoded: one gather where `ia` and `ib` are
    /// the same in every lane. (A function, not a closure: a closure would not have the
    /// caller's target features.)
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA, and every lane of `row + ia` and `row + ib` must be
    /// in `[0, w * h)`.
    #[inline(always)]
    unsafe fn row_texels(&self, row: __m256i, ia: __m256i, ib: __m256i) -> (Float8, Float8) {
        // SAFETY: AVX2 and the indices by the caller's guarantee.
        unsafe {
            let a = self.texels(_mm256_add_epi32(row, ia));
            if simd::same(ia, ib) {
                (a, a)
            } else {
                (a, self.texels(_mm256_add_epi32(row, ib)))
            }
        }
    }

    /// The texels at `idx` and at `idx + 1`, decoded: [`Level::texels`] twice, read as
    /// one load per lane of the two neighbours (`simd::gather_pairs`; a 32-byte load of two
    /// float texels, transposed).
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA, and every lane of `idx` must be in `[0, w * h - 1)`.
    #[inline(always)]
    unsafe fn texel_pairs(&self, idx: __m256i) -> (Float8, Float8) {
        // SAFETY: AVX2 by the caller's guarantee; texels `idx` and `idx + 1` are in the
        // level by its guarantee.
        unsafe {
            match self.texels {
                Stored::Unorm8(t) => {
                    let (a, b) = simd::gather_pairs(t, idx);
                    (decode_unorm8(a), decode_unorm8(b))
                }
                Stored::Srgb8(t, lut) => {
                    let (a, b) = simd::gather_pairs(t, idx);
                    (decode_srgb8(a, lut), decode_srgb8(b, lut))
                }
                Stored::F32(t) => f32_pairs(t, idx),
            }
        }
    }

    /// Filters the level at eight `(s, t)` with `f`: the numbers `filter::nearest` and
    /// `filter::linear` give for it.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[inline(always)]
    pub(crate) unsafe fn filter8(&self, f: MagFilter, s: __m256, t: __m256) -> Float8 {
        // SAFETY: register arithmetic and `fetch`; the caller guarantees AVX2 and FMA.
        unsafe {
            match f {
                MagFilter::Nearest => {
                    let (mut i, _) = self.s.split(s, 0.0);
                    let (mut j, _) = self.t.split(t, 0.0);
                    // Legacy CLAMP with NEAREST: u' = size selects the edge texel.
                    if self.s.clamp_coord {
                        i = _mm256_min_epi32(i, _mm256_set1_epi32(self.s.size as i32 - 1));
                    }
                    if self.t.clamp_coord {
                        j = _mm256_min_epi32(j, _mm256_set1_epi32(self.t.size as i32 - 1));
                    }
                    self.fetch(i, j)
                }
                MagFilter::Linear => self.linear(self.s.split(s, 0.5), self.t.split(t, 0.5)),
            }
        }
    }

    /// LINEAR from the texel-space splits `(i0, alpha)`, `(j0, beta)`: the 2x2 texels from
    /// `(i0, j0)`, the rows blended with alpha, then the rows with beta.
    ///
    /// # Safety
    /// The CPU must have AVX2 and FMA.
    #[inline(always)]
    unsafe fn linear(&self, (i0, a): (__m256i, __m256), (j0, b): (__m256i, __m256)) -> Float8 {
        // SAFETY: register arithmetic and `fetch`; the caller guarantees AVX2 and FMA.
        unsafe {
            let one = _mm256_set1_epi32(1);
            let (ia, a_out) = self.s.wrap(i0);
            let (ib, b_out) = self.s.wrap(_mm256_add_epi32(i0, one));
            let (ja, ja_out) = self.t.wrap(j0);
            let (jb, jb_out) = self.t.wrap(_mm256_add_epi32(j0, one));
            let outs = [
                _mm256_or_si256(a_out, ja_out),
                _mm256_or_si256(b_out, ja_out),
                _mm256_or_si256(a_out, jb_out),
                _mm256_or_si256(b_out, jb_out),
            ];
            let [t00, t10, t01, t11] = match self.border_lanes(outs) {
                // Every texel of every lane the border colour (a block beside the image):
                // what the blends below would leave, without the gathers.
                Border::All => [self.border8(); 4],
                reads => {
                    let w = _mm256_set1_epi32(self.w as i32);
                    let (ra, rb) = (simd::row_offset(ja, w), simd::row_offset(jb, w));
                    // With ib = ia + 1 in every lane, `j * w + ia` is at most `w * h - 2`.
                    let ((t00, t10), (t01, t11)) = if simd::adjacent(ia, ib) {
                        (
                            self.texel_pairs(_mm256_add_epi32(ra, ia)),
                            self.texel_pairs(_mm256_add_epi32(rb, ia)),
                        )
                    } else {
                        // Where both columns (rows) wrap to one index in every lane (a block
                        // clamped to the image's edge), one gather serves both.
                        let top = self.row_texels(ra, ia, ib);
                        let bottom = if simd::same(ja, jb) {
                            top
                        } else {
                            self.row_texels(rb, ia, ib)
                        };
                        (top, bottom)
                    };
                    let mut t = [t00, t10, t01, t11];
                    if reads == Border::Some {
                        for (c, out) in t.iter_mut().zip(outs) {
                            *c = self.with_border(*c, out);
                        }
                    }
                    t
                }
            };
            let mut c = t00;
            for k in 0..4 {
                let top = lerp(t00[k], t10[k], a);
                let bottom = lerp(t01[k], t11[k], a);
                c[k] = lerp(top, bottom, b);
            }
            c
        }
    }
}

/// Which texels of a lookup are the border colour ([`Level::border_lanes`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Border {
    None,
    Some,
    All,
}

/// Eight raw RGBA8 texels (one per 32-bit lane) as unorm colours.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn decode_unorm8(g: __m256i) -> Float8 {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        let byte = _mm256_set1_epi32(0xff);
        [
            unorm(_mm256_and_si256(g, byte)),
            unorm(_mm256_and_si256(_mm256_srli_epi32::<8>(g), byte)),
            unorm(_mm256_and_si256(_mm256_srli_epi32::<16>(g), byte)),
            unorm(_mm256_srli_epi32::<24>(g)),
        ]
    }
}

/// Eight raw sRGB8_ALPHA8 texels as linear colours: the colour bytes through the decode
/// table `lut` (gathered), alpha as unorm.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn decode_srgb8(g: __m256i, lut: &[f32; 256]) -> Float8 {
    // SAFETY: AVX2 by the caller's guarantee; the table is indexed by bytes.
    unsafe {
        let byte = _mm256_set1_epi32(0xff);
        let p = lut.as_ptr();
        [
            _mm256_i32gather_ps::<4>(p, _mm256_and_si256(g, byte)),
            _mm256_i32gather_ps::<4>(p, _mm256_and_si256(_mm256_srli_epi32::<8>(g), byte)),
            _mm256_i32gather_ps::<4>(p, _mm256_and_si256(_mm256_srli_epi32::<16>(g), byte)),
            unorm(_mm256_srli_epi32::<24>(g)),
        ]
    }
}

/// The float texels at `idx` and `idx + 1` of eight lanes, channel by channel: one 32-byte
/// load per lane (its two texels), then a 4x4 transpose in each 128-bit half of lanes 0..4
/// and of lanes 4..8, whose halves are put together.
///
/// # Safety
/// The CPU must have AVX2 and FMA, and texels `idx` and `idx + 1` must be in `t` in every lane.
#[inline(always)]
unsafe fn f32_pairs(t: &[Vec4], idx: __m256i) -> (Float8, Float8) {
    // SAFETY: each load reads the 32 bytes of texels `k[l]` and `k[l] + 1`, inside `t` by
    // the caller's guarantee; AVX2 by the caller's guarantee.
    unsafe {
        // Unsigned (the indices are not negative): widened for the address without a
        // sign extension, where i32 indices each took a `movsxd`.
        let mut k = [0u32; LANES];
        _mm256_storeu_si256(k.as_mut_ptr() as *mut __m256i, idx);
        let p = t.as_ptr() as *const f32;
        let mut v = [_mm256_setzero_ps(); LANES];
        for l in 0..LANES {
            v[l] = _mm256_loadu_ps(p.add(4 * k[l] as usize));
        }
        // Per four lanes: r g b a of the first texel in the low halves, of the second in the
        // high halves.
        let mut q = [[_mm256_setzero_ps(); 4]; 2];
        for h in 0..2 {
            let b = 4 * h;
            let t0 = _mm256_unpacklo_ps(v[b], v[b + 1]); // r0 r1 g0 g1 | r0' r1' g0' g1'
            let t1 = _mm256_unpackhi_ps(v[b], v[b + 1]); // b0 b1 a0 a1 | ...
            let t2 = _mm256_unpacklo_ps(v[b + 2], v[b + 3]);
            let t3 = _mm256_unpackhi_ps(v[b + 2], v[b + 3]);
            q[h] = [
                _mm256_shuffle_ps::<0x44>(t0, t2),
                _mm256_shuffle_ps::<0xee>(t0, t2),
                _mm256_shuffle_ps::<0x44>(t1, t3),
                _mm256_shuffle_ps::<0xee>(t1, t3),
            ];
        }
        let mut first = [_mm256_setzero_ps(); 4];
        let mut second = first;
        for c in 0..4 {
            first[c] = _mm256_permute2f128_ps::<0x20>(q[0][c], q[1][c]);
            second[c] = _mm256_permute2f128_ps::<0x31>(q[0][c], q[1][c]);
        }
        (first, second)
    }
}

/// All ones in the lanes where `i` is outside `[0, max]`.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn outside(i: __m256i, max: i32) -> __m256i {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        _mm256_or_si256(
            _mm256_cmpgt_epi32(_mm256_setzero_si256(), i),
            _mm256_cmpgt_epi32(i, _mm256_set1_epi32(max)),
        )
    }
}

/// Eight bytes (one per 32-bit lane, in `[0, 255]`) as unorm: `v * (1/255)`, as `unorm8`.
/// (A function, not a closure: a closure would not have the caller's target features.)
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn unorm(v: __m256i) -> __m256 {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe { _mm256_mul_ps(_mm256_cvtepi32_ps(v), _mm256_set1_ps(1.0 / 255.0)) }
}

/// `x + (y - x) * w`, unfused, as the scalar `Vec4` arithmetic rounds it.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn lerp(x: __m256, y: __m256, w: __m256) -> __m256 {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe { _mm256_add_ps(x, _mm256_mul_ps(_mm256_sub_ps(y, x), w)) }
}

/// `lo * (1 - f) + hi * f` per channel (eq. 8.17), as `filter::Filtered::blend` blends two
/// float results, with `f` per lane.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn blend_levels(lo: Float8, hi: Float8, f: __m256) -> Float8 {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        let g = _mm256_sub_ps(_mm256_set1_ps(1.0), f);
        let mut c = lo;
        for k in 0..4 {
            c[k] = _mm256_add_ps(_mm256_mul_ps(lo[k], g), _mm256_mul_ps(hi[k], f));
        }
        c
    }
}

/// GL's unorm conversion of eight results, stored in `lanes::PAIR_ORDER` (0, 1, 4, 5, 2,
/// 3, 6, 7): lane by lane the bytes of `to_unorm8x4` (the same operations, `max` with 0
/// before `min` with 1 so that NaN gives 0, then `* 255 + 0.5` truncated), eight lanes at a
/// time instead of four, without going through memory.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn store_rgba8_pairs(c: Float8, out: &mut [[u8; 4]; LANES]) {
    // SAFETY: AVX2 by the caller's guarantee; one 32-byte store into the 32 bytes of `out`.
    unsafe { _mm256_storeu_si256(out.as_mut_ptr() as *mut __m256i, rgba8_pairs(c)) }
}

/// [`store_rgba8_pairs`]' pixels in a register: the top row's four (lanes 0, 1, 4, 5) in
/// the low half, the bottom row's (2, 3, 6, 7) in the high half.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn rgba8_pairs(c: Float8) -> __m256i {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        // Values in [0, 255]: the signed packs keep them, the unsigned one makes them bytes.
        let rg = _mm256_packs_epi32(unorm8(c[0]), unorm8(c[1])); // r0..3 g0..3 | r4..7 g4..7
        let ba = _mm256_packs_epi32(unorm8(c[2]), unorm8(c[3]));
        let planes = _mm256_packus_epi16(rg, ba); // r0..3 g0..3 b0..3 a0..3 | lanes 4..7
        #[rustfmt::skip]
        let interleave = _mm256_setr_epi8(
            0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15,
            0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15,
        );
        let px = _mm256_shuffle_epi8(planes, interleave); // lanes 0 1 2 3 | 4 5 6 7
                                                          // The 64-bit pairs 01 23 45 67 reordered to 01 45 23 67.
        _mm256_permute4x64_epi64::<0b11_01_10_00>(px)
    }
}

/// `clamp(v, 0, 1) * 255 + 0.5` truncated, as `to_unorm8x4` forms each channel.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
unsafe fn unorm8(v: __m256) -> __m256i {
    // SAFETY: register arithmetic only; the caller guarantees AVX2.
    unsafe {
        let v = _mm256_min_ps(_mm256_max_ps(v, _mm256_setzero_ps()), _mm256_set1_ps(1.0));
        _mm256_cvttps_epi32(_mm256_add_ps(
            _mm256_mul_ps(v, _mm256_set1_ps(255.0)),
            _mm256_set1_ps(0.5),
        ))
    }
}

/// Stores eight results channel by channel.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[inline(always)]
pub(crate) unsafe fn store_lanes(c: Float8, out: &mut Texels8) {
    // SAFETY: AVX2 by the caller's guarantee; each store writes one 32-byte channel array.
    unsafe {
        for (o, ch) in out.iter_mut().zip(c) {
            _mm256_storeu_ps(o.as_mut_ptr(), ch);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::lanes::PAIR_ORDER;
    use crate::texture::image::to_unorm8x4;

    /// `store_rgba8_pairs` gives each lane `to_unorm8x4`'s bytes in `PAIR_ORDER`, for the
    /// values that test a unorm8 conversion (on and beside every rounding edge, outside
    /// `[0, 1]`, signed zeros, NaN and infinities).
    #[test]
    fn store_rgba8_pairs_is_to_unorm8x4_per_lane() {
        if !crate::cpu::simd() {
            return;
        }
        let values = crate::texture::image::tests::unorm8_test_values();
        let mut checked = 0;
        for n in 0..values.len().div_ceil(LANES) {
            let mut lanes = [[0f32; LANES]; 4];
            for k in 0..LANES {
                for (c, ch) in lanes.iter_mut().enumerate() {
                    // Each channel a different value of the list, so channels are told apart.
                    ch[k] = values[(n * LANES + k + 97 * c) % values.len()];
                }
            }
            let mut out = [[0u8; 4]; LANES];
            // SAFETY: `cpu::simd` found AVX2 and FMA.
            unsafe {
                let c = [0, 1, 2, 3].map(|ch| _mm256_loadu_ps(lanes[ch].as_ptr()));
                store_rgba8_pairs(c, &mut out);
            }
            for k in 0..LANES {
                let want = to_unorm8x4(Vec4::new(
                    lanes[0][k],
                    lanes[1][k],
                    lanes[2][k],
                    lanes[3][k],
                ));
                assert_eq!(
                    out[PAIR_ORDER[k]],
                    want,
                    "lane {k} of {:?}",
                    lanes.map(|c| c[k])
                );
                checked += 1;
            }
        }
        assert!(checked > 1000);
    }
}
