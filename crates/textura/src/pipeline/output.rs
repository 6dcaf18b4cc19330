//! Per-fragment operations (GL 4.6 chapter 17) on a block's covered lanes, in GL's order:
//! alpha test, depth test, blending with the destination, then the colour writes (GL's unorm
//! conversion) and the depth writes.

use super::framebuffer::from_rgba8_lanes;
use super::interpolate::Block;
use super::raster::LANES;
use super::state::{BlendFactor, CompareFunc, DrawState};
use super::texenv::{Rgba, F8};
use crate::sampler::{Rgba8Pairs, PAIR_ORDER};

/// The lanes of a block whose depth passes `f` against the depth buffer (bit `i` for lane
/// `i`; lanes past the band's end read its last pixel and are never covered).
#[inline(always)]
pub(crate) fn depth_mask(f: CompareFunc, b: &Block, depth: &[f32]) -> u8 {
    let d = lanes_of(depth, b);
    // One loop per function (`CompareFunc::passes`' comparisons), so that each is one
    // vector compare and a mask.
    macro_rules! mask {
        ($op:tt) => {{
            let mut pass = 0u8;
            for i in 0..LANES {
                pass |= ((b.z[i] $op d[i]) as u8) << i;
            }
            pass
        }};
    }
    match f {
        CompareFunc::Never => 0,
        CompareFunc::Less => mask!(<),
        CompareFunc::Equal => mask!(==),
        CompareFunc::LEqual => mask!(<=),
        CompareFunc::Greater => mask!(>),
        CompareFunc::NotEqual => mask!(!=),
        CompareFunc::GEqual => mask!(>=),
        CompareFunc::Always => 0xff,
    }
}

/// A block's eight lanes of a band's plane `p` (its depths or pixels), in lane order; lanes
/// past the band's end read its last element. Two rows of four where the block is inside the
/// band (lane `i` is at `k[0]` plus its offset).
#[inline(always)]
pub(crate) fn lanes_of<T: Copy>(p: &[T], b: &Block) -> [T; LANES] {
    let [k0, k1] = b.rows;
    if b.rows_inside(p.len()) {
        let (t, u) = (&p[k0..k0 + 4], &p[k1..k1 + 4]);
        [t[0], t[1], u[0], u[1], t[2], t[3], u[2], u[3]]
    } else {
        let last = p.len() - 1;
        std::array::from_fn(|i| p[b.k(i).min(last)])
    }
}

/// The colour and depth writes of a block (section 17.4), as the rasteriser's form compiles
/// them: by default [`store_block`] (of [`Rgba8Pairs::from_lanes`] for float colours), or
/// [`Avx2Writes`] inside the AVX2 rasteriser (a trait's methods are inlined there with its
/// target features, where a closure's would not be).
pub(crate) trait Writes {
    /// Writes the lanes `bits` of block `b` with pixels `px` ([`store_block`]).
    #[inline(always)]
    fn store_pairs(
        state: &DrawState<'_>,
        b: &Block,
        bits: u8,
        px: &Rgba8Pairs,
        color: &mut [[u8; 4]],
        depth: &mut [f32],
    ) {
        store_block(state, b, bits, px, color, depth);
    }

    /// Writes the lanes `bits` of block `b` with colours `c` (eight lanes a channel), GL's
    /// unorm conversion of them.
    #[inline(always)]
    fn store(
        state: &DrawState<'_>,
        b: &Block,
        bits: u8,
        c: &[[f32; LANES]; 4],
        color: &mut [[u8; 4]],
        depth: &mut [f32],
    ) {
        Self::store_pairs(state, b, bits, &Rgba8Pairs::from_lanes(c), color, depth);
    }
}

/// [`Writes`] by [`store_block`] (the plain rasteriser's).
pub(crate) struct PlainWrites;

impl Writes for PlainWrites {}

/// The per-fragment operations of chapter 17 on a block's covered lanes, in GL's order: alpha
/// test, depth test (unless already made before shading), blending with the destination, then
/// the colour writes (GL's unorm conversion) and the depth writes.
#[inline(always)]
pub(crate) fn write_block<U: Writes>(
    state: &DrawState<'_>,
    b: &Block,
    bits: u8,
    c: Rgba<F8>,
    color: &mut [[u8; 4]],
    hdr: &mut [[f32; 4]],
    depth: &mut [f32],
    depth_tested: bool,
) {
    let mut bits = bits;
    if let Some((func, reference)) = state.alpha_test {
        let r = reference.clamp(0.0, 1.0);
        for i in 0..LANES {
            bits &= !((!func.passes(c.a.0[i], r) as u8) << i);
        }
    }
    if !depth_tested {
        if let Some(f) = state.depth_test {
            bits &= depth_mask(f, b, depth);
        }
    }
    let mut ch = [c.r.0, c.g.0, c.b.0, c.a.0];
    if let Some((sf, df)) = state.blend {
        // Eight lanes at once, covered or not (only the covered are stored). A float colour
        // buffer blends in f32, unclamped (17.3.6 with CLAMP_FRAGMENT_COLOR FIXED_ONLY).
        let d = if hdr.is_empty() {
            from_rgba8_lanes(&lanes_of(color, b))
        } else {
            let px = lanes_of(hdr, b);
            std::array::from_fn(|c| std::array::from_fn(|i| px[i][c]))
        };
        blend_lanes(sf, df, &mut ch, &d, hdr.is_empty());
    }
    if !hdr.is_empty() {
        // The float plane takes the colours as they are; the RGBA8 plane keeps the clamped
        // conversion.
        let mut m = bits;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            hdr[b.k(i)] = [ch[0][i], ch[1][i], ch[2][i], ch[3][i]];
        }
    }
    U::store(state, b, bits, &ch, color, depth);
}

/// Blending (17.3.6, FUNC_ADD) of eight lanes: source `s` becomes `s * sf + d * df`, clamped
/// to [0, 1] for a unorm buffer (`clamp`). The operations of [`BlendFactor::of`] lane by
/// lane, a channel at a time (one vector operation each): blending a lane at a time in
/// `Vec4`s was a fifth of a blended scene's frame.
#[inline(always)]
fn blend_lanes(
    sf: BlendFactor,
    df: BlendFactor,
    s: &mut [[f32; LANES]; 4],
    d: &[[f32; LANES]; 4],
    clamp: bool,
) {
    let mut out = [[0f32; LANES]; 4];
    for (c, o) in out.iter_mut().enumerate() {
        let (fs, fd) = (sf.lanes(c, s, d), df.lanes(c, s, d));
        for i in 0..LANES {
            let x = s[c][i] * fs[i] + d[c][i] * fd[i];
            o[i] = if clamp {
                // `Vec4::clamp`'s max then min (MAXPS, MINPS: NaN becomes 0).
                let x = if x > 0.0 { x } else { 0.0 };
                if x < 1.0 {
                    x
                } else {
                    1.0
                }
            } else {
                x
            };
        }
    }
    *s = out;
}

/// Writes the pixels `px` and depths of a block's lanes `bits` (colour and depth writes of
/// section 17.4). The pixels come in [`PAIR_ORDER`], which is the block's top row (lanes
/// 0, 1, 4, 5) then its bottom row (lanes 2, 3, 6, 7).
#[inline(always)]
pub(crate) fn store_block(
    state: &DrawState<'_>,
    b: &Block,
    bits: u8,
    px: &Rgba8Pairs,
    color: &mut [[u8; 4]],
    depth: &mut [f32],
) {
    let write_depth = state.depth_test.is_some() && state.depth_write;
    if bits == 0xff {
        // A whole block: two rows of four pixels.
        let [k0, k1] = b.rows;
        color[k0..k0 + 4].copy_from_slice(&px.0[..4]);
        color[k1..k1 + 4].copy_from_slice(&px.0[4..]);
        if write_depth {
            depth[k0..k0 + 4].copy_from_slice(&[b.z[0], b.z[1], b.z[4], b.z[5]]);
            depth[k1..k1 + 4].copy_from_slice(&[b.z[2], b.z[3], b.z[6], b.z[7]]);
        }
        return;
    }
    let mut m = bits;
    while m != 0 {
        let i = m.trailing_zeros() as usize;
        m &= m - 1;
        let k = b.k(i);
        color[k] = px.0[PAIR_ORDER[i]];
        if write_depth {
            depth[k] = b.z[i];
        }
    }
}

/// [`Writes`] by AVX2, from registers: float colours converted to RGBA8 all eight lanes of a
/// channel at once (`float8::rgba8_pairs`, where the SSE2 form of `from_lanes` takes four),
/// and the pixels written a row of four by one store, masked to the covered lanes in a partial
/// block (`vpmaskmovd`). `store_block` reads the pixels back from memory, a pixel at a time in
/// a partial block, each read waiting on the forwarding of the 32-byte store that wrote them:
/// a mesh of small triangles, whose blocks are mostly partial, was 11% slower with the
/// register conversion stored first than with the SSE2 one. Only used inside the AVX2
/// rasteriser (and by tests that have checked the CPU), which runs only where the CPU has
/// AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
pub(crate) struct Avx2Writes;

#[cfg(target_arch = "x86_64")]
impl Writes for Avx2Writes {
    #[inline(always)]
    fn store_pairs(
        state: &DrawState<'_>,
        b: &Block,
        bits: u8,
        px: &Rgba8Pairs,
        color: &mut [[u8; 4]],
        depth: &mut [f32],
    ) {
        use std::arch::x86_64::*;
        if !(b.rows_inside(color.len()) && b.rows_inside(depth.len())) {
            return store_block(state, b, bits, px, color, depth);
        }
        // SAFETY: AVX2 (the type's use); the load reads the 32 aligned bytes of `px` (whole,
        // as the sampler stored them, so forwarded); the rows are inside the slices.
        unsafe {
            let px = _mm256_load_si256(px.0.as_ptr() as *const __m256i);
            store_rows_avx2(state, b, bits, px, color, depth);
        }
    }

    #[inline(always)]
    fn store(
        state: &DrawState<'_>,
        b: &Block,
        bits: u8,
        c: &[[f32; LANES]; 4],
        color: &mut [[u8; 4]],
        depth: &mut [f32],
    ) {
        use std::arch::x86_64::*;
        if !(b.rows_inside(color.len()) && b.rows_inside(depth.len())) {
            let px = Rgba8Pairs::from_lanes(c);
            return store_block(state, b, bits, &px, color, depth);
        }
        // SAFETY: AVX2 (the type's use); the loads read the four channels' eight floats; the
        // rows are inside the slices.
        unsafe {
            let px = crate::sampler::rgba8_pairs([
                _mm256_loadu_ps(c[0].as_ptr()),
                _mm256_loadu_ps(c[1].as_ptr()),
                _mm256_loadu_ps(c[2].as_ptr()),
                _mm256_loadu_ps(c[3].as_ptr()),
            ]);
            store_rows_avx2(state, b, bits, px, color, depth);
        }
    }
}

/// The two rows of a block's pixels `px` (top row in the low half) and their depths, written
/// from registers: whole rows, or the covered lanes `bits` by masked stores.
///
/// # Safety
/// The CPU must have AVX2 and FMA, and the four pixels (and depths) from each of `b.rows`
/// must be inside `color` (and `depth`).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn store_rows_avx2(
    state: &DrawState<'_>,
    b: &Block,
    bits: u8,
    px: std::arch::x86_64::__m256i,
    color: &mut [[u8; 4]],
    depth: &mut [f32],
) {
    use std::arch::x86_64::*;
    let [k0, k1] = b.rows;
    let write_depth = state.depth_test.is_some() && state.depth_write;
    // SAFETY: AVX2 by the caller's guarantee; the load reads the block's eight depths; each
    // store writes the four pixels (or depths) from `k0` or `k1`, inside the slices by the
    // caller's guarantee, or only the covered ones of them.
    unsafe {
        // The block's depths in the pixels' order, top row then bottom row.
        let z = _mm256_permutevar8x32_ps(
            _mm256_loadu_ps(b.z.as_ptr()),
            _mm256_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7),
        );
        let (c0, c1) = (
            color.as_mut_ptr().add(k0) as *mut __m128i,
            color.as_mut_ptr().add(k1) as *mut __m128i,
        );
        let (d0, d1) = (depth.as_mut_ptr().add(k0), depth.as_mut_ptr().add(k1));
        if bits == 0xff {
            _mm_storeu_si128(c0, _mm256_castsi256_si128(px));
            _mm_storeu_si128(c1, _mm256_extracti128_si256::<1>(px));
            if write_depth {
                _mm_storeu_ps(d0, _mm256_castps256_ps128(z));
                _mm_storeu_ps(d1, _mm256_extractf128_ps::<1>(z));
            }
            return;
        }
        // Each pixel's lane bit, in the pixels' order: all ones where it is covered.
        let lane_bit = _mm256_setr_epi32(1, 2, 16, 32, 4, 8, 64, 128);
        let m = _mm256_cmpeq_epi32(
            _mm256_and_si256(_mm256_set1_epi32(bits as i32), lane_bit),
            lane_bit,
        );
        let (m0, m1) = (_mm256_castsi256_si128(m), _mm256_extracti128_si256::<1>(m));
        _mm_maskstore_epi32(c0 as *mut i32, m0, _mm256_castsi256_si128(px));
        _mm_maskstore_epi32(c1 as *mut i32, m1, _mm256_extracti128_si256::<1>(px));
        if write_depth {
            _mm_maskstore_ps(d0, m0, _mm256_castps256_ps128(z));
            _mm_maskstore_ps(d1, m1, _mm256_extractf128_ps::<1>(z));
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::names::Named;
    use crate::pipeline::raster::{LANE_DX, LANE_DY};
    use glam::Vec4;

    #[test]
    fn eight_lane_blending_is_each_lanes_vec4_formula() {
        // Every pair of factors, sources in and out of [0, 1] (a texenv can leave them there
        // only with float textures, but the blend must not care), NaN included, and
        // destinations of every unorm value: lane i is GL's formula on lane i's colours,
        // clamped, bit for bit (signed zeros too).
        let mut next = crate::sampler::xorshift(0x5eed_b1e4);
        let srcs = [0.0, 1.0, 0.5, -0.25, 1.5, f32::NAN, -0.0];
        for &sf in BlendFactor::ALL {
            for &df in BlendFactor::ALL {
                for _ in 0..40 {
                    let mut s = [[0f32; LANES]; 4];
                    let mut d = [[0f32; LANES]; 4];
                    for c in 0..4 {
                        for i in 0..LANES {
                            s[c][i] = if next().is_multiple_of(4) {
                                srcs[next() as usize % srcs.len()]
                            } else {
                                (next() % 1000) as f32 / 999.0
                            };
                            d[c][i] = (next() % 256) as f32 / 255.0;
                        }
                    }
                    let formula: [Vec4; LANES] = std::array::from_fn(|i| {
                        let si = Vec4::new(s[0][i], s[1][i], s[2][i], s[3][i]);
                        let di = Vec4::new(d[0][i], d[1][i], d[2][i], d[3][i]);
                        si * sf.of(si, di) + di * df.of(si, di)
                    });
                    // A unorm buffer's (clamped) and a float buffer's.
                    for clamp in [true, false] {
                        let mut got = s;
                        blend_lanes(sf, df, &mut got, &d, clamp);
                        for i in 0..LANES {
                            let want = if clamp {
                                formula[i].clamp(Vec4::ZERO, Vec4::ONE)
                            } else {
                                formula[i]
                            };
                            for c in 0..4 {
                                assert!(
                                    got[c][i].to_bits() == want[c].to_bits(),
                                    "{sf:?} {df:?} clamp {clamp} lane {i} channel {c}: {} != {}",
                                    got[c][i],
                                    want[c]
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    /// Depth tests of every function on depths that tie, differ, are NaN, infinite or signed
    /// zeros, for blocks inside a band and at its end (lanes past it read its last depth):
    /// `check(f, block, depths, want)` with `want` bit i `passes(z_i, d_i)`.
    pub(crate) fn depth_cases(mut check: impl FnMut(CompareFunc, &Block, &[f32], u8)) {
        let (w, rows) = (12usize, 4usize);
        let vals = [0.0, -0.0, 0.25, 0.5, 1.0, f32::NAN, f32::INFINITY];
        let mut next = crate::sampler::xorshift(0xdead_beef);
        for &f in CompareFunc::ALL {
            for _ in 0..300 {
                let depth: Vec<f32> = (0..w * rows)
                    .map(|_| vals[next() as usize % vals.len()])
                    .collect();
                // Two rows of four inside the band, and blocks past its end or its last row.
                for (qx, qy) in [(0, 0), (4, 1), (8, 2), (10, 2), (6, 3)] {
                    let mut b = Block {
                        rows: [qy * w + qx, (qy + 1) * w + qx],
                        ..Block::default()
                    };
                    for i in 0..LANES {
                        let (dx, dy) = (LANE_DX[i] as usize, LANE_DY[i] as usize);
                        assert_eq!(b.k(i), (qy + dy) * w + qx + dx);
                        b.z[i] = vals[next() as usize % vals.len()];
                    }
                    let last = depth.len() - 1;
                    let want = (0..LANES).fold(0u8, |m, i| {
                        m | u8::from(f.passes(b.z[i], depth[b.k(i).min(last)])) << i
                    });
                    check(f, &b, &depth, want);
                }
            }
        }
    }

    #[test]
    fn avx2_block_stores_write_what_the_plain_stores_write() {
        // Float colours (the general path) and RGBA8 pixels (the direct path), every coverage
        // of blocks inside a band of width 12, at its right edge (the rows running into the
        // next row) and over its last row (the pixel by pixel stores), with and without depth
        // writes: the same pixels and depths as `store_block`, and nothing outside the
        // covered lanes.
        #[cfg(target_arch = "x86_64")]
        if crate::cpu::simd() {
            let (w, rows) = (12usize, 4usize);
            let values = crate::texture::image::tests::unorm8_test_values();
            let mut next = crate::sampler::xorshift(0x57_0e);
            for write in [true, false] {
                let mut state = DrawState::new(w as u32, rows as u32);
                state.depth_write = write;
                for (qx, qy) in [(0, 0), (4, 1), (8, 2), (10, 0), (2, 3)] {
                    for bits in 0..=255u8 {
                        let mut b = Block::default();
                        let mut c = [[0f32; LANES]; 4];
                        b.rows = [qy * w + qx, (qy + 1) * w + qx];
                        for i in 0..LANES {
                            let (dx, dy) = (LANE_DX[i] as usize, LANE_DY[i] as usize);
                            assert_eq!(b.k(i), (qy + dy) * w + qx + dx);
                            b.z[i] = (next() % 1000) as f32 / 999.0;
                            for ch in c.iter_mut() {
                                ch[i] = values[next() as usize % values.len()];
                            }
                        }
                        // (The rasteriser covers no lane past the band.)
                        if (0..LANES).any(|i| bits >> i & 1 == 1 && b.k(i) >= w * rows) {
                            continue;
                        }
                        let bg: Vec<[u8; 4]> = (0..w * rows).map(|k| [k as u8; 4]).collect();
                        let (mut c1, mut d1) = (bg.clone(), vec![-1.0f32; w * rows]);
                        let (mut c2, mut d2) = (c1.clone(), d1.clone());
                        let (mut c3, mut d3) = (c1.clone(), d1.clone());
                        store_block(
                            &state,
                            &b,
                            bits,
                            &Rgba8Pairs::from_lanes(&c),
                            &mut c1,
                            &mut d1,
                        );
                        // (`cpu::simd` found AVX2 and FMA.)
                        Avx2Writes::store(&state, &b, bits, &c, &mut c2, &mut d2);
                        let px = Rgba8Pairs::from_lanes(&c);
                        Avx2Writes::store_pairs(&state, &b, bits, &px, &mut c3, &mut d3);
                        assert_eq!(
                            (&c1, &d1),
                            (&c3, &d3),
                            "pairs: block ({qx}, {qy}) {bits:08b}"
                        );
                        assert_eq!(c1, c2, "write {write} block ({qx}, {qy}) bits {bits:08b}");
                        assert_eq!(d1, d2, "write {write} block ({qx}, {qy}) bits {bits:08b}");
                    }
                }
            }
        }
    }

    #[test]
    fn depth_masks_are_each_lanes_comparison() {
        depth_cases(|f, b, depth, want| assert_eq!(depth_mask(f, b, depth), want, "{f:?}"));
    }
}
