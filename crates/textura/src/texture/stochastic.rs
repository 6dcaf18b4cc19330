//! Histogram-preserving blending: the data behind the `stochastic` tiling of a texture
//! ([`super::Tiling::Stochastic`]).
//!
//! Heitz and Neyret ("High-performance by-example noise using a histogram-preserving blending
//! operator", HPG 2018) tile a texture without visible repetition by covering texture space
//! with a triangle grid, giving each grid vertex a random offset into the texture and, at each
//! point, blending the three lookups of its triangle's vertices. A plain linear blend would
//! wash the texture out (the blend of independent values has less variance) and change its
//! histogram; instead the texture is first *Gaussianised* (each channel's values replaced by
//! the quantiles of a normal distribution with mean 1/2 and standard deviation 1/6, in the
//! same order), the blend is made variance-preserving, `(sum w_i G_i - 1/2) / sqrt(sum w_i^2) +
//! 1/2`, which keeps a Gaussian a Gaussian with the same variance, and the result is mapped
//! back through the inverse of the Gaussianisation, a look-up table per channel.
//!
//! Mipmaps: filtering a level averages texels, which narrows the Gaussian, and the inverse of
//! level 0 would then give a wrong (too contrasted) colour. So each level has its own table,
//! mapping that level's Gaussianised values to its own colours by rank (the `k`-th smallest
//! Gaussian value of the level to the `k`-th smallest colour of the exemplar's own level,
//! linearly between): the blended result has the histogram of the filtered exemplar at every
//! level, and at the last level (one texel) every value maps to the exemplar's mean. The
//! lookups themselves are ordinary GL lookups of the Gaussianised texture with the fragment's
//! derivatives (the offsets are constant over a triangle of the grid), so level of detail,
//! trilinear filtering and anisotropy are GL's.
//!
//! Not done here: the paper's colour-space decorrelation (a PCA of RGB before Gaussianising
//! each channel), which keeps colour correlations of strongly coloured exemplars better.

use glam::Vec4;

use super::image::Image;
use super::mipmap;
use super::Encoding;
use crate::error::Result;

/// Entries of each channel's table per level.
pub const LUT_SIZE: usize = 4096;
/// The Gaussian the texture is mapped to: mean 1/2, standard deviation 1/6 (the paper's).
pub const SIGMA: f32 = 1.0 / 6.0;
/// The tables cover the 8-bit range of the Gaussianised texture, 3 standard deviations either
/// side of the mean (a blend beyond takes the end entries).
const LUT_RANGE: (f32, f32) = (0.0, 1.0);
/// The triangle grid's scale: texture space is multiplied by 2 sqrt(3) before the grid's unit
/// triangles are laid (the paper's value: a triangle covers about a quarter of the texture).
pub const GRID_SCALE: f32 = 3.464_101_6;

/// The inverse histogram transformations of a Gaussianised texture, one table per level and
/// channel.
#[derive(Clone, Debug, PartialEq)]
pub struct Histograms {
    /// `tables[level][channel]`, [`LUT_SIZE`] entries over [`LUT_RANGE`].
    tables: Vec<[Vec<f32>; 4]>,
    /// The encoding of the exemplar (what the tables' colours are).
    encoding: Encoding,
}

impl Histograms {
    /// The number of levels with a table.
    #[must_use]
    pub fn levels(&self) -> usize {
        self.tables.len()
    }

    /// The exemplar's encoding: the colours a lookup returns are in its range.
    #[must_use]
    pub fn encoding(&self) -> Encoding {
        self.encoding
    }

    /// The colour of Gaussianised value `g` at `level` (clamped to the last table), channel by
    /// channel, linearly between table entries.
    #[inline]
    #[must_use]
    pub fn invert(&self, level: u32, g: Vec4) -> Vec4 {
        let t = &self.tables[(level as usize).min(self.tables.len() - 1)];
        let x = |c: usize, v: f32| {
            let u = ((v - LUT_RANGE.0) / (LUT_RANGE.1 - LUT_RANGE.0) * (LUT_SIZE - 1) as f32)
                .clamp(0.0, (LUT_SIZE - 1) as f32);
            // A NaN (a NaN coordinate's lookup) survives the clamp: it reads entry 0.
            let u = if u.is_nan() { 0.0 } else { u };
            let i = (u as usize).min(LUT_SIZE - 2);
            let f = u - i as f32;
            t[c][i] + (t[c][i + 1] - t[c][i]) * f
        };
        Vec4::new(x(0, g.x), x(1, g.y), x(2, g.z), x(3, g.w))
    }
}

/// The inverse of the standard normal distribution function (Acklam's rational
/// approximation, relative error below 1.2e-9; `p` in (0, 1)).
#[must_use]
pub fn normal_quantile(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969_683_028_665_376e1,
        2.209_460_984_245_205e2,
        -2.759_285_104_469_687e2,
        1.383_577_518_672_69e2,
        -3.066_479_806_614_716e1,
        2.506_628_277_459_239,
    ];
    const B: [f64; 5] = [
        -5.447_609_879_822_406e1,
        1.615_858_368_580_409e2,
        -1.556_989_798_598_866e2,
        6.680_131_188_771_972e1,
        -1.328_068_155_288_572e1,
    ];
    const C: [f64; 6] = [
        -7.784_894_002_430_293e-3,
        -3.223_964_580_411_365e-1,
        -2.400_758_277_161_838,
        -2.549_732_539_343_734,
        4.374_664_141_464_968,
        2.938_163_982_698_783,
    ];
    const D: [f64; 4] = [
        7.784_695_709_041_462e-3,
        3.224_671_290_700_398e-1,
        2.445_134_137_142_996,
        3.754_408_661_907_416,
    ];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// The Gaussianised exemplar: each channel's texels, in the order of their values (ties in
/// the order of their position), given the normal quantiles `1/2 + SIGMA x Phi^-1((k + 1/2) / n)`.
#[must_use]
pub fn gaussianise(img: &Image) -> Image {
    let t = img.texels();
    let n = t.len();
    let mut out = vec![Vec4::ZERO; n];
    let mut order: Vec<usize> = (0..n).collect();
    for c in 0..4 {
        order.sort_by(|&a, &b| t[a][c].total_cmp(&t[b][c]).then(a.cmp(&b)));
        for (k, &i) in order.iter().enumerate() {
            let q = normal_quantile((k as f64 + 0.5) / n as f64);
            out[i][c] = (0.5 + SIGMA as f64 * q) as f32;
        }
    }
    Image::from_texels_unchecked(img.width(), img.height(), out)
}

/// The levels of the Gaussianised texture (8-bit) and its tables, for an exemplar (level 0,
/// already in the texture's base format) stored in `encoding` (`mipmaps` false: level 0
/// alone).
pub fn prepare(
    exemplar: Image,
    encoding: Encoding,
    mipmaps: bool,
) -> Result<(Vec<Image>, Histograms)> {
    // The exemplar as stored, its levels filtered in float: the colours the tables give are
    // the true averages (an 8-bit chain drifts by a rounding per level).
    let exemplar = exemplar.encoded(encoding).encoded(Encoding::Float32);
    // The Gaussianised texture in 8 bits (GL_RGBA8, what the lookups' fast kernels read):
    // 42 steps per standard deviation, a step holding under 1% of the texels; the tails past
    // 3 sigma (0.3% of them) clamp to 0 and 1. The tables are made from these very levels.
    let g0 = gaussianise(&exemplar).encoded(Encoding::Unorm8);
    let (gauss, colours) = if mipmaps {
        (
            mipmap::generate(g0, Encoding::Unorm8),
            mipmap::generate(exemplar, Encoding::Float32),
        )
    } else {
        (vec![g0], vec![exemplar])
    };
    let tables = gauss
        .iter()
        .zip(&colours)
        .map(|(g, c)| level_tables(g, c))
        .collect();
    Ok((gauss, Histograms { tables, encoding }))
}

/// One level's tables: the piecewise-linear map through the points (k-th smallest Gaussian
/// value, k-th smallest colour), sampled at [`LUT_SIZE`] points (constant beyond the ends).
fn level_tables(gauss: &Image, colours: &Image) -> [Vec<f32>; 4] {
    let (g, c) = (gauss.texels(), colours.texels());
    std::array::from_fn(|ch| {
        let mut gs: Vec<f32> = g.iter().map(|v| v[ch]).collect();
        let mut cs: Vec<f32> = c.iter().map(|v| v[ch]).collect();
        gs.sort_by(f32::total_cmp);
        cs.sort_by(f32::total_cmp);
        (0..LUT_SIZE)
            .map(|k| {
                let x =
                    LUT_RANGE.0 + (LUT_RANGE.1 - LUT_RANGE.0) * k as f32 / (LUT_SIZE - 1) as f32;
                let i = gs.partition_point(|&v| v < x);
                if i == 0 {
                    cs[0]
                } else if i == gs.len() {
                    cs[cs.len() - 1]
                } else {
                    let (g0, g1) = (gs[i - 1], gs[i]);
                    let f = if g1 > g0 { (x - g0) / (g1 - g0) } else { 0.0 };
                    cs[i - 1] + (cs[i] - cs[i - 1]) * f
                }
            })
            .collect()
    })
}

/// The triangle of the grid around `(s, t)`: its three vertices (integer grid coordinates)
/// and the barycentric weights of the point (Heitz and Neyret's listing 1: a skewed grid of
/// equilateral triangles, [`GRID_SCALE`] per unit of texture space).
#[inline]
#[must_use]
pub fn triangle(s: f32, t: f32) -> ([(i32, i32); 3], [f32; 3]) {
    let (u, v) = (s * GRID_SCALE, t * GRID_SCALE);
    // The skew that makes the equilateral grid a square one: (x, y) -> (x - y / sqrt 3, 2 y / sqrt 3).
    let (a, b) = (u - 0.577_350_27 * v, 1.154_700_5 * v);
    let (fa, fb) = (a.floor(), b.floor());
    let (ia, ib) = (fa as i32, fb as i32);
    let (x, y) = (a - fa, b - fb);
    let z = 1.0 - x - y;
    if z > 0.0 {
        ([(ia, ib), (ia, ib + 1), (ia + 1, ib)], [z, y, x])
    } else {
        (
            [(ia + 1, ib + 1), (ia + 1, ib), (ia, ib + 1)],
            [-z, 1.0 - y, 1.0 - x],
        )
    }
}

/// The random offset into the texture of grid vertex `(i, j)` for `seed`: two numbers in
/// `[0, 1)` (an integer hash, so the same on every machine and thread).
#[inline]
#[must_use]
pub fn offset(i: i32, j: i32, seed: u32) -> (f32, f32) {
    let h = super::procedural::lowbias32(seed ^ 0xB5297A4D);
    let h = super::procedural::lowbias32(h ^ i as u32);
    let h = super::procedural::lowbias32(h ^ (j as u32).wrapping_mul(0x68E3_1DA4));
    let h2 = super::procedural::lowbias32(h ^ 0x1B56_C4E9);
    (
        (h >> 8) as f32 / 16_777_216.0,
        (h2 >> 8) as f32 / 16_777_216.0,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quantile_inverts_the_distribution_function() {
        // Phi by the error function's series (erf of f64 is not in std): check at a few points
        // against tabulated values.
        for (p, z) in [
            (0.5, 0.0),
            (0.841_344_746, 1.0),
            (0.977_249_868, 2.0),
            (0.998_650_102, 3.0),
            (0.001_349_898, -3.0),
            (0.158_655_254, -1.0),
        ] {
            assert!(
                (normal_quantile(p) - z).abs() < 1e-6,
                "{p}: {}",
                normal_quantile(p)
            );
        }
    }

    #[test]
    fn gaussianised_values_are_normal_and_in_the_same_order() {
        let img = Image::from_fn(64, 64, |i, j| {
            let v = ((i * 7 + j * 13) % 64) as f32 / 63.0;
            Vec4::new(v * v, 1.0 - v, 0.3, 1.0)
        })
        .unwrap();
        let g = gaussianise(&img);
        let (a, b) = (img.texels(), g.texels());
        for c in 0..3 {
            let n = b.len() as f64;
            let mean = b.iter().map(|v| v[c] as f64).sum::<f64>() / n;
            let var = b.iter().map(|v| (v[c] as f64 - mean).powi(2)).sum::<f64>() / n;
            assert!((mean - 0.5).abs() < 1e-4 && (var.sqrt() - SIGMA as f64).abs() < 2e-3);
            for k in 1..a.len() {
                if a[k][c] < a[k - 1][c] {
                    assert!(b[k][c] < b[k - 1][c]);
                }
            }
        }
    }

    #[test]
    fn level_zero_tables_map_each_gaussian_texel_back_to_its_colour() {
        // A photograph-like exemplar: 8-bit noise with many distinct values.
        let img = crate::texture::procedural::Procedural::Perlin {
            frequency: 5,
            octaves: 4,
            seed: 9,
        }
        .generate(64, 64)
        .unwrap()
        .encoded(Encoding::Unorm8);
        let (levels, h) = prepare(img.clone(), Encoding::Unorm8, true).unwrap();
        assert_eq!(h.levels(), levels.len());
        let mut tails = 0;
        for (o, g) in img.texels().iter().zip(levels[0].texels().iter()) {
            let back = h.invert(0, *g);
            for c in 0..3 {
                // The tails past 3 sigma clamp to 0 and 1 (and map to the ends' colours).
                if g[c] == 0.0 || g[c] == 1.0 {
                    tails += 1;
                    continue;
                }
                // Within the 8-bit Gaussian's resolution (42 steps per sigma, a step holding
                // under 1% of the texels): a few 8-bit steps of the exemplar.
                assert!(
                    (back[c] - o[c]).abs() <= 3.0 / 255.0,
                    "{o} -> {g} -> {back}"
                );
            }
        }
        assert!(
            tails as f64 <= 0.003 * 3.0 * 4096.0,
            "{tails} texel channels clamped"
        );
        // The last level: every value maps to the exemplar's mean.
        let last = levels.len() as u32 - 1;
        let mean = img.texels().iter().copied().sum::<Vec4>() / 4096.0;
        for x in [0.0, 0.3, 0.5, 0.9] {
            assert!((h.invert(last, Vec4::splat(x)) - mean).abs().max_element() < 1e-5);
        }
    }

    #[test]
    fn weights_sum_to_one_and_vertices_are_the_triangles() {
        for k in 0..500 {
            let (s, t) = (
                (k as f32 * 0.123).sin() * 3.0,
                (k as f32 * 0.071).cos() * 5.0,
            );
            let (v, w) = triangle(s, t);
            assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5);
            assert!(w.iter().all(|&x| (-1e-6..=1.0 + 1e-6).contains(&x)));
            // Vertices are distinct grid neighbours.
            assert!(v[0] != v[1] && v[1] != v[2] && v[0] != v[2]);
        }
        let (a, b) = (offset(3, -4, 1), offset(3, -4, 1));
        assert_eq!(a, b);
        assert_ne!(offset(3, -4, 1), offset(3, -4, 2));
    }
}
