//! Seamless tiling: how visible a texture's wrap seams are, and making it tileable.
//!
//! **Seam ratio** ([`seams`]): the mean colour step across the wrap (column `w - 1` to column 0,
//! row `h - 1` to row 0) divided by the mean step between the neighbouring texels on either
//! side of it (columns 0 to 1 and `w - 2` to `w - 1`): the steps a smooth wrap would continue.
//! 1 means the seam is as smooth as the image next to it; a photograph cut from a larger one is
//! typically 2 or more. **Repetition** ([`repetition`]): the image tiled 2 x 2, its
//! normalised autocorrelation at a shift of one period against the mean over shifts a few
//! texels off it: a REPEAT tiling correlates perfectly with itself one period on, a texture
//! without structure at that scale does not correlate with itself a few texels off, so the
//! ratio is large for textures whose repetition is easy to see.
//!
//! Making a texture tileable ([`make_tileable`]):
//! - `mirror`: the image and its mirror images in a 2w x 2h image, seamless by construction (with
//!   the mirror symmetry to see as the price);
//! - `blend`: the classic offset and cross-fade: the image shifted by half its size (its
//!   borders are now inner texels, which wrap smoothly) and, across the middle cross where the
//!   shift put the old seams, the unshifted image faded in over a quarter of each side, the
//!   fade itself falling to zero towards the borders (where the unshifted image has its seams):
//!   the wraps are seamless; the cross's ends near the borders and the ghosting of the fade are
//!   the price;
//! - `poisson`: a gradient-domain correction: the least-squares image whose steps are the
//!   input's inside and, across each wrap, the smooth continuation of the steps either side
//!   (solved exactly on the torus by the FFT). It evens out brightness and colour across the wraps;
//!   structure that does not line up (courses of bricks cut at different heights) stays;
//! - `quilt`: re-synthesis by image quilting ([`quilt`]) into an output that wraps.

use glam::Vec4;

use super::image::Image;
use crate::error::{Error, Result};

/// How visible an image's wrap seams are: each ratio is the mean colour step across the seam
/// over the mean step next to it, inside the image, along the same axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeamReport {
    /// Left/right seam (steps along s).
    pub horizontal: f64,
    /// Top/bottom seam (steps along t).
    pub vertical: f64,
}

impl SeamReport {
    /// The worse of the two.
    #[must_use]
    pub fn ratio(&self) -> f64 {
        self.horizontal.max(self.vertical)
    }
}

/// The step between two texels: the largest channel difference of their colours.
fn step(a: Vec4, b: Vec4) -> f64 {
    (a - b).truncate().abs().max_element() as f64
}

/// The seam ratios of `img` (see the module's introduction).
#[must_use]
pub fn seams(img: &Image) -> SeamReport {
    let (w, h) = (img.width(), img.height());
    let t = img.texels();
    let at = |i: u32, j: u32| t[(j * w + i) as usize];
    let axis = |n_along: u32, n_across: u32, get: &dyn Fn(u32, u32) -> Vec4| {
        if n_along < 2 {
            return 1.0;
        }
        // The steps next to the seam on either side, where a smooth wrap would continue them.
        let (mut inner, mut seam) = (0.0, 0.0);
        for k in 0..n_across {
            inner += step(get(0, k), get(1, k)) + step(get(n_along - 2, k), get(n_along - 1, k));
            seam += step(get(n_along - 1, k), get(0, k));
        }
        let inner = inner / (2 * n_across) as f64;
        let seam = seam / n_across as f64;
        if inner > 0.0 {
            seam / inner
        } else if seam > 0.0 {
            f64::INFINITY
        } else {
            1.0
        }
    };
    SeamReport {
        horizontal: axis(w, h, &|i, j| at(i, j)),
        vertical: axis(h, w, &|j, i| at(i, j)),
    }
}

/// The luminance (mean of RGB) of every texel, its mean and variance; None for a picture
/// without variance (nothing to correlate).
fn luminance(img: &Image) -> Option<(Vec<f64>, f64, f64)> {
    let lum: Vec<f64> = img
        .texels()
        .iter()
        .map(|c| ((c.x + c.y + c.z) / 3.0) as f64)
        .collect();
    let mean = lum.iter().sum::<f64>() / lum.len() as f64;
    let var = lum.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / lum.len() as f64;
    (var > 0.0).then_some((lum, mean, var))
}

/// How visible the repetition of `img` under REPEAT is (see the module's introduction): the
/// autocorrelation of the 2 x 2 tiling at one period, horizontally and vertically, over its
/// mean at shifts 2 to 4 texels off the period.
#[must_use]
pub fn repetition(img: &Image) -> f64 {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let Some((lum, mean, var)) = luminance(img) else {
        return 1.0;
    };
    // The correlation of the image with itself shifted by (dx, dy) within the tiling (a shift
    // of one period is the image against itself).
    let corr = |dx: i64, dy: i64| {
        let mut s = 0.0;
        for j in 0..h {
            for i in 0..w {
                let a = lum[(j * w + i) as usize] - mean;
                let (x, y) = ((i + dx).rem_euclid(w), (j + dy).rem_euclid(h));
                s += a * (lum[(y * w + x) as usize] - mean);
            }
        }
        s / (lum.len() as f64 * var)
    };
    let mut off = 0.0;
    let mut n = 0;
    for d in [2i64, 3, 4] {
        for (dx, dy) in [(d, 0), (-d, 0), (0, d), (0, -d)] {
            off += corr(dx, dy).abs();
            n += 1;
        }
    }
    let off = (off / n as f64).max(1e-3);
    corr(0, 0) / off
}

/// How strongly a picture (a render, not necessarily periodic) repeats with period
/// `(px, py)` texels: its normalised autocorrelation at a shift of one period (horizontally
/// and vertically, averaged) less its mean at shifts 8 to 16 texels off the period (where
/// the texture itself has mostly decorrelated), each over the part of the picture that
/// overlaps its shifted self. 0 where nothing repeats at that period: no peak stands out of
/// its neighbourhood; towards 1 for an exact repetition.
#[must_use]
pub fn periodicity(img: &Image, px: u32, py: u32) -> f64 {
    let (w, h) = (img.width() as i64, img.height() as i64);
    let Some((lum, mean, var)) = luminance(img) else {
        return 1.0;
    };
    let corr = |dx: i64, dy: i64| {
        let (mut s, mut n) = (0.0, 0usize);
        for j in 0.max(-dy)..h.min(h - dy) {
            for i in 0.max(-dx)..w.min(w - dx) {
                let a = lum[(j * w + i) as usize] - mean;
                s += a * (lum[((j + dy) * w + i + dx) as usize] - mean);
                n += 1;
            }
        }
        if n == 0 {
            0.0
        } else {
            s / (n as f64 * var)
        }
    };
    let (px, py) = (px as i64, py as i64);
    let mut off = 0.0;
    let mut k = 0;
    for d in [8i64, 12, 16] {
        for (dx, dy) in [(px + d, 0), (px - d, 0), (0, py + d), (0, py - d)] {
            off += corr(dx, dy);
            k += 1;
        }
    }
    (corr(px, 0) + corr(0, py)) / 2.0 - off / k as f64
}

/// How [`make_tileable`] works.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TileMethod {
    /// Offset by half and cross-fade the middle (default).
    #[default]
    Blend,
    /// The image and its mirror images, 2w x 2h.
    Mirror,
    /// Gradient-domain correction: the closest image (in least squares) whose gradients are
    /// the input's inside and, across the wraps, the smooth continuation of the steps either side.
    Poisson,
    /// Re-synthesis by image quilting (Efros and Freeman 2001) on a torus.
    Quilt,
}
crate::names::named!(TileMethod, "tiling method", {
    Blend => "blend",
    Mirror => "mirror",
    Poisson => "poisson",
    Quilt => "quilt",
});

/// A tileable version of `img` by `method` (the same size, or twice it for `mirror`).
pub fn make_tileable(img: &Image, method: TileMethod) -> Result<Image> {
    let (w, h) = (img.width(), img.height());
    if w < 4 || h < 4 || (method == TileMethod::Quilt && w.min(h) < 24) {
        return Err(Error::invalid(
            "image",
            format!("{w}x{h} is too small to tile (4x4 at least, 24x24 to quilt)"),
        ));
    }
    let t = img.texels();
    let at = |i: u32, j: u32| t[(j * w + i) as usize];
    match method {
        TileMethod::Mirror => Image::from_fn(2 * w, 2 * h, |i, j| {
            let x = if i < w { i } else { 2 * w - 1 - i };
            let y = if j < h { j } else { 2 * h - 1 - j };
            at(x, y)
        }),
        TileMethod::Poisson => poisson(img),
        TileMethod::Quilt => quilt(img, w.min(h), 1),
        TileMethod::Blend => {
            // The fade: 1 on the middle lines (where the shifted image has the old seams),
            // falling to 0 a quarter of the side away, smoothly.
            let fade = |i: u32, n: u32| {
                let d = ((i as f32 + 0.5) - n as f32 / 2.0).abs() / (n as f32 / 4.0);
                let x = (1.0 - d).clamp(0.0, 1.0);
                x * x * (3.0 - 2.0 * x)
            };
            // And 0 at the borders, where the unshifted image has its own seams: the cross is
            // feathered towards them (what is left there is the method's trade-off).
            let away = |i: u32, n: u32| {
                let d = (i as f32 + 0.5).min(n as f32 - i as f32 - 0.5) / (n as f32 / 8.0);
                let x = d.clamp(0.0, 1.0);
                x * x * (3.0 - 2.0 * x)
            };
            let faded = Image::from_fn(w, h, |i, j| {
                let shifted = at((i + w / 2) % w, (j + h / 2) % h);
                let m = (fade(i, w) * away(j, h)).max(fade(j, h) * away(i, w));
                shifted + (at(i, j) - shifted) * m
            })?;
            // The fade averages two images, which narrows the histogram where it acts.
            Ok(match_histogram(&faded, img))
        }
    }
}

/// Image quilting (Efros and Freeman, "Image quilting for texture synthesis and transfer",
/// SIGGRAPH 2001) into a `size x size` (rounded to the nearest whole number of patch steps) output that wraps:
/// patches of a third of the exemplar's shorter side (8 to 64 texels) overlapping by a sixth
/// of a patch, laid in raster order
/// on a torus, each chosen at random (seeded) among the candidates whose overlap with what is
/// already there errs at most 10% more than the best, and cut along the minimum-error path
/// through each overlap (dynamic programming), the last column and row also against the first
/// ones, so the output's own borders join; then the exemplar's histogram is given back
/// ([`match_histogram`]).
pub fn quilt(img: &Image, size: u32, seed: u32) -> Result<Image> {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let p = (w.min(h) / 3).clamp(8, 64);
    let o = (p / 6).max(2);
    let step = p - o;
    let k = ((size as usize).max(p) as f64 / step as f64)
        .round()
        .max(2.0) as usize;
    let n = k * step;
    let src = img.texels();
    let mut out = vec![Vec4::ZERO; n * n];
    let mut done = vec![false; n * n];
    let mut rng = super::procedural::lowbias32(seed ^ 0x51ED_2701) | 1;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 17;
        rng ^= rng << 5;
        rng
    };
    let d2 = |a: Vec4, b: Vec4| (a - b).truncate().length_squared();
    for gy in 0..k {
        for gx in 0..k {
            let (x0, y0) = (gx * step, gy * step);
            // The overlap error of the patch at (sx, sy) against what is already there.
            let err = |sx: usize, sy: usize| {
                let mut e = 0.0f32;
                for j in 0..p {
                    for i in 0..p {
                        let q = ((y0 + j) % n) * n + (x0 + i) % n;
                        if done[q] {
                            e += d2(src[(sy + j) * w + sx + i], out[q]);
                        }
                    }
                }
                e
            };
            let cands: Vec<(usize, usize)> = (0..160)
                .map(|_| (next() as usize % (w - p + 1), next() as usize % (h - p + 1)))
                .collect();
            let errs: Vec<f32> = cands.iter().map(|&(x, y)| err(x, y)).collect();
            let best = errs.iter().cloned().fold(f32::INFINITY, f32::min);
            let ok: Vec<usize> = (0..cands.len())
                .filter(|&c| errs[c] <= best * 1.1 + 1e-9)
                .collect();
            let (sx, sy) = cands[ok[next() as usize % ok.len()]];
            // Keep mask: true where the patch replaces nothing or wins the cut.
            let mut take = vec![true; p * p];
            let cut = |take: &mut [bool], vertical: bool, far_side: bool| {
                // The overlap band: columns 0..o (or p-o..p on the far side) for a vertical cut.
                let band = |a: usize| if far_side { p - o + a } else { a };
                let e = |along: usize, a: usize| {
                    let (i, j) = if vertical {
                        (band(a), along)
                    } else {
                        (along, band(a))
                    };
                    let q = ((y0 + j) % n) * n + (x0 + i) % n;
                    if done[q] {
                        d2(src[(sy + j) * w + sx + i], out[q])
                    } else {
                        0.0
                    }
                };
                let path = min_cut(p, o, e);
                for (along, &a) in path.iter().enumerate() {
                    // The old texels keep the side of the path away from the patch's body.
                    for b in 0..o {
                        let keep_old = if far_side { b > a } else { b < a };
                        if keep_old {
                            let (i, j) = if vertical {
                                (band(b), along)
                            } else {
                                (along, band(b))
                            };
                            take[j * p + i] = false;
                        }
                    }
                }
            };
            if gx > 0 {
                cut(&mut take, true, false);
            }
            if gy > 0 {
                cut(&mut take, false, false);
            }
            if gx == k - 1 {
                cut(&mut take, true, true);
            }
            if gy == k - 1 {
                cut(&mut take, false, true);
            }
            for j in 0..p {
                for i in 0..p {
                    let q = ((y0 + j) % n) * n + (x0 + i) % n;
                    if take[j * p + i] || !done[q] {
                        out[q] = src[(sy + j) * w + sx + i];
                        done[q] = true;
                    }
                }
            }
        }
    }
    // Patches are chosen by how well they fit, which leans towards the exemplar's smoother
    // parts: the histogram is given back.
    Ok(match_histogram(&Image::new(n as u32, n as u32, out)?, img))
}

/// `img` with each channel's histogram made `exemplar`'s (histogram matching by rank, as
/// Heeger and Bergen's pyramid synthesis does): the texel of rank `k` of `n` takes the
/// exemplar's value of the same quantile, `(k + 1/2) / n` (texels of equal value the quantile of
/// their middle rank, so they stay equal), so the mean and standard deviation of every channel
/// become the exemplar's (exactly, for the same size and distinct values) while the order of
/// the values, and so the structure, stays.
#[must_use]
pub fn match_histogram(img: &Image, exemplar: &Image) -> Image {
    let (t, e) = (img.texels(), exemplar.texels());
    let mut out = t.to_vec();
    let mut order: Vec<usize> = (0..t.len()).collect();
    for c in 0..4 {
        let mut values: Vec<f32> = e.iter().map(|v| v[c]).collect();
        values.sort_by(f32::total_cmp);
        order.sort_by(|&a, &b| t[a][c].total_cmp(&t[b][c]).then(a.cmp(&b)));
        let (n, m) = (t.len(), values.len());
        // A run of equal values (ranks a..b) takes the quantile of its middle rank: equal
        // texels stay equal.
        let mut a = 0;
        while a < n {
            let v = t[order[a]][c];
            let b = a + order[a..].iter().take_while(|&&i| t[i][c] == v).count();
            let q = ((a + b) * m / (2 * n)).min(m - 1);
            for &i in &order[a..b] {
                out[i][c] = values[q];
            }
            a = b;
        }
    }
    Image::from_texels_unchecked(img.width(), img.height(), out)
}

/// The minimum-error boundary cut (Efros and Freeman 2001, section 2.1) through an overlap
/// band `o` texels across and `len` long: the path, one position across the band per step
/// along it, moving at most one texel across per step, whose summed error `e(along, across)`
/// is least (dynamic programming, then the path traced back from its cheapest end).
pub(crate) fn min_cut(len: usize, o: usize, e: impl Fn(usize, usize) -> f32) -> Vec<usize> {
    let mut cost = vec![0.0f32; len * o];
    let near = |a: usize| a.saturating_sub(1)..=(a + 1).min(o - 1);
    for along in 0..len {
        for a in 0..o {
            let prev = if along == 0 {
                0.0
            } else {
                near(a)
                    .map(|b| cost[(along - 1) * o + b])
                    .fold(f32::INFINITY, f32::min)
            };
            cost[along * o + a] = e(along, a) + prev;
        }
    }
    let row = |along: usize| &cost[along * o..(along + 1) * o];
    let mut path = vec![0; len];
    let mut a = (0..o)
        .min_by(|&x, &y| row(len - 1)[x].total_cmp(&row(len - 1)[y]))
        .unwrap_or(0);
    for along in (0..len).rev() {
        if along < len - 1 {
            a = near(a)
                .min_by(|&x, &y| row(along)[x].total_cmp(&row(along)[y]))
                .unwrap_or(a);
        }
        path[along] = a;
    }
    path
}

/// The gradient-domain correction ([`TileMethod::Poisson`]). The output `I + c` keeps every
/// step of the input inside the image; across each wrap the target step is that of the
/// steps on either side continued smoothly (a cubic through two steps on each side). `c` minimises the
/// squared misfit over all steps on the torus: `L c = b`, with `L` the torus's 5-point
/// Laplacian and `b` the misfit of the wrap steps, solved exactly per channel by the 2D FFT
/// that diagonalises `L` (the constant `c` that `L` cannot see is fixed by a zero mean). An image already smooth
/// across its wraps has (nearly) no misfit and comes out (nearly) unchanged.
fn poisson(img: &Image) -> Result<Image> {
    let (w, h) = (img.width() as usize, img.height() as usize);
    let t = img.texels();
    let mut out: Vec<Vec4> = t.to_vec();
    for ch in 0..3 {
        let v: Vec<f64> = t.iter().map(|c| c[ch] as f64).collect();
        let at = |i: usize, j: usize| v[j * w + i];
        // b: the wrap steps' misfit, accumulated on both texels of each wrap step.
        let mut b = vec![0.0f64; w * h];
        // The smooth continuation of the steps either side (cubic through two on each side:
        // weights -1/6, 2/3, 2/3, -1/6), exact enough that a smooth periodic image is kept.
        let cont = |s1: f64, s2: f64, t1: f64, t2: f64| (7.0 / 12.0) * (s1 + t1) - (s2 + t2) / 12.0;
        for j in 0..h {
            let (a, z) = (at(0, j), at(w - 1, j));
            let target = cont(
                at(1, j) - a,
                at(2, j) - at(1, j),
                z - at(w - 2, j),
                at(w - 2, j) - at(w - 3, j),
            );
            let r = target - (a - z); // wanted a - z, has (a - z)
            b[j * w] += r;
            b[j * w + w - 1] -= r;
        }
        for i in 0..w {
            let (a, z) = (at(i, 0), at(i, h - 1));
            let target = cont(
                at(i, 1) - a,
                at(i, 2) - at(i, 1),
                z - at(i, h - 2),
                at(i, h - 2) - at(i, h - 3),
            );
            let r = target - (a - z);
            b[i] += r;
            b[(h - 1) * w + i] -= r;
        }
        let c = solve_torus(&b, w, h);
        for k in 0..w * h {
            out[k][ch] = (v[k] + c[k]) as f32;
        }
    }
    Image::new(img.width(), img.height(), out)
}

/// Solves `L c = b` on a `w x h` torus (`L` the graph Laplacian: 4 c - the four neighbours)
/// by the 2D FFT, for `b` summing to zero; the solution with zero mean.
fn solve_torus(b: &[f64], w: usize, h: usize) -> Vec<f64> {
    use rustfft::{num_complex::Complex, FftPlannerScalar};
    // The torus's 5-point operator `4 x - (the four neighbours)` is a circulant, diagonal in
    // the 2D Fourier basis with eigenvalues 4 - 2 cos(2 pi k / w) - 2 cos(2 pi l / h): the
    // solve is a forward transform, a division and an inverse transform, exact and
    // O(n log n) (2048 x 2048 in well under a second). The zero frequency, which the operator
    // cannot see, is set to 0: the zero-mean solution.
    // The scalar planner: the default one also compiles every SSE/AVX/NEON algorithm for
    // both float types (a third of this crate's code before optimisation, a minute of every
    // release build) for a transform that runs once per texture at load time.
    let mut planner = FftPlannerScalar::<f64>::new();
    let (fw, iw) = (planner.plan_fft_forward(w), planner.plan_fft_inverse(w));
    let (fh, ih) = (planner.plan_fft_forward(h), planner.plan_fft_inverse(h));
    let mut x: Vec<Complex<f64>> = b.iter().map(|&v| Complex::new(v, 0.0)).collect();
    // Rows, then columns (through a transposed copy).
    let columns = |x: &mut Vec<Complex<f64>>, f: &dyn rustfft::Fft<f64>| {
        let mut t = vec![Complex::new(0.0, 0.0); w * h];
        for j in 0..h {
            for i in 0..w {
                t[i * h + j] = x[j * w + i];
            }
        }
        t.chunks_exact_mut(h).for_each(|c| f.process(c));
        for j in 0..h {
            for i in 0..w {
                x[j * w + i] = t[i * h + j];
            }
        }
    };
    x.chunks_exact_mut(w).for_each(|r| fw.process(r));
    columns(&mut x, fh.as_ref());
    let tau = std::f64::consts::TAU;
    for l in 0..h {
        for k in 0..w {
            let lam = 4.0
                - 2.0 * (tau * k as f64 / w as f64).cos()
                - 2.0 * (tau * l as f64 / h as f64).cos();
            x[l * w + k] = if k == 0 && l == 0 {
                Complex::new(0.0, 0.0)
            } else {
                x[l * w + k] / lam
            };
        }
    }
    x.chunks_exact_mut(w).for_each(|r| iw.process(r));
    columns(&mut x, ih.as_ref());
    let n = (w * h) as f64;
    x.iter().map(|c| c.re / n).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A smooth periodic pattern (tileable) and the same cut off-period (seams).
    fn waves(w: u32, h: u32, period: f32) -> Image {
        Image::from_fn(w, h, |i, j| {
            let v = 0.5
                + 0.25 * (i as f32 * std::f32::consts::TAU / period).sin()
                + 0.2 * (j as f32 * std::f32::consts::TAU / period).cos();
            Vec4::new(v, v * 0.8, 1.0 - v, 1.0)
        })
        .unwrap()
    }

    #[test]
    fn seam_ratio_is_one_for_a_periodic_image_and_large_for_a_cut() {
        let tileable = waves(64, 64, 32.0);
        assert!(
            (seams(&tileable).ratio() - 1.0).abs() < 0.1,
            "{:?}",
            seams(&tileable)
        );
        let cut = waves(64, 64, 23.0);
        assert!(seams(&cut).ratio() > 2.0, "{:?}", seams(&cut));
        for m in [TileMethod::Blend, TileMethod::Mirror, TileMethod::Poisson] {
            let made = make_tileable(&cut, m).unwrap();
            assert!(seams(&made).ratio() <= 1.2, "{m:?}: {:?}", seams(&made));
        }
    }

    #[test]
    fn poisson_leaves_a_tileable_texture_unchanged() {
        // Tileable already: a periodic pattern and the mirror of a cut one.
        for img in [
            waves(64, 48, 16.0),
            make_tileable(&waves(32, 24, 13.0), TileMethod::Mirror).unwrap(),
        ] {
            let p = make_tileable(&img, TileMethod::Poisson).unwrap();
            for (a, b) in img.texels().iter().zip(p.texels().iter()) {
                assert!((*a - *b).abs().max_element() < 1.0 / 255.0, "{a} -> {b}");
            }
        }
    }

    #[test]
    fn the_torus_solve_satisfies_its_equation() {
        // A zero-sum right-hand side on a torus of odd and even sides: 4 c - neighbours = b.
        let (w, h) = (37usize, 24usize);
        let mut next = crate::sampler::xorshift(11);
        let mut b: Vec<f64> = (0..w * h)
            .map(|_| next() as f64 / u32::MAX as f64)
            .collect();
        let mean = b.iter().sum::<f64>() / b.len() as f64;
        b.iter_mut().for_each(|v| *v -= mean);
        let c = solve_torus(&b, w, h);
        for j in 0..h {
            for i in 0..w {
                let at = |di: usize, dj: usize| c[((j + dj) % h) * w + (i + di) % w];
                let lc = 4.0 * at(0, 0) - at(1, 0) - at(w - 1, 0) - at(0, 1) - at(0, h - 1);
                assert!(
                    (lc - b[j * w + i]).abs() < 1e-9,
                    "{i},{j}: {lc} vs {}",
                    b[j * w + i]
                );
            }
        }
        assert!(c.iter().sum::<f64>().abs() < 1e-9);
    }

    #[test]
    fn mirror_doubles_and_blend_keeps_the_size() {
        let img = waves(16, 8, 5.0);
        let m = make_tileable(&img, TileMethod::Mirror).unwrap();
        assert_eq!((m.width(), m.height()), (32, 16));
        assert_eq!(m.texel(31, 0), img.texel(0, 0));
        let b = make_tileable(&img, TileMethod::Blend).unwrap();
        assert_eq!((b.width(), b.height()), (16, 8));
        // At the borders the blend is the shifted image (its histogram given back moves the
        // values by a rounding).
        assert!((b.texel(0, 0) - img.texel(8, 4)).abs().max_element() < 1e-5);
        assert!(
            make_tileable(&Image::filled(2, 2, Vec4::ONE).unwrap(), TileMethod::Blend).is_err()
        );
    }

    #[test]
    fn repetition_is_high_for_a_structured_image_and_low_for_noise() {
        let noise = crate::texture::procedural::Procedural::Random { seed: 4 }
            .generate(64, 64)
            .unwrap();
        let r = repetition(&noise);
        assert!(r > 10.0, "white noise decorrelates a few texels off: {r}");
        // A smooth image correlates with its near shifts as much as with one period on.
        let smooth = waves(64, 64, 64.0);
        assert!(repetition(&smooth) < 2.0, "{}", repetition(&smooth));
    }
}
